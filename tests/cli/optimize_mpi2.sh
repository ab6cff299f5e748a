#!/usr/bin/env bash
# mpirun -np 2 auger optimize: rank 0 runs the study, rank 1 evaluates its points (each as child
# auger processes, outside the MPI job); one summary, every evaluation done, the optimum re-run.
set -euo pipefail
AUGER=$1
command -v mpirun >/dev/null || { echo "mpirun not found"; exit 1; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
source "$(dirname "$0")/optimize_tiny_case.bash"
timeout 600 mpirun -np 2 "$AUGER" optimize "${SETS[@]}" --threads 1 --json --out "$OUT/study" > "$OUT/summary.json" 2> "$OUT/stderr.txt" ||
  { tail -5 "$OUT/stderr.txt"; exit 1; }
python3 - "$OUT/summary.json" <<'PY'
import json, sys
text = open(sys.argv[1]).read()
s = json.loads(text)  # exactly one JSON document: only rank 0 prints and writes a summary
assert s["evaluations"] == 4 and s["evaluations_failed"] == 0 and s["evaluations_new"] == 4, s
assert s["verified"]["ok"], s["verified"]
assert 100 <= s["optimum"]["speed_rpm"] <= 400
PY
grep -q 'MPI rank 0 of 2' "$OUT/stderr.txt" && grep -q 'MPI rank 1 of 2' "$OUT/stderr.txt"
echo "optimize_mpi2: ok"
