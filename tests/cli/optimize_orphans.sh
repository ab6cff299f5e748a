#!/usr/bin/env bash
# A design study killed with SIGKILL while its evaluations run leaves no child process behind
# (the children die with it: PR_SET_PDEATHSIG, optimize/child_process.hpp), and its evaluation
# folders are complete or still named <point>.partial (never a half-written folder under its
# final name); the resumed study completes with every stored evaluation intact.
set -euo pipefail
AUGER=$1
OUT=$(mktemp -d)
pid=
cleanup() {
  # Only the test's own session (started below with setsid): whatever a failure left in it.
  if [ -n "$pid" ]; then kill -9 -- -"$pid" 2> /dev/null || true; fi
  rm -rf "$OUT"
}
trap cleanup EXIT
source "$(dirname "$0")/optimize_tiny_case.bash"

# The members of session $1 that are alive (zombies, awaiting a reaper, are not running).
alive() { ps -s "$1" -o stat=,pid=,args= 2> /dev/null | awk '$1 !~ /^Z/' || true; }

setsid "$AUGER" optimize "${SETS[@]}" --threads 2 --quiet --out "$OUT/study" > "$OUT/study.log" 2>&1 &
pid=$!
# Wait until the study runs its first child `auger run` (the first point makes the settled bed).
started=0
for _ in $(seq 1200); do
  if alive "$pid" | grep -q " run "; then started=1; break; fi
  if ! kill -0 "$pid" 2> /dev/null; then break; fi
  sleep 0.05
done
test "$started" -eq 1 || { echo "the study never started a child:"; cat "$OUT/study.log"; exit 1; }
echo "running before the kill:"; alive "$pid"
kill -9 "$pid"
wait "$pid" 2> /dev/null || true
left=
for _ in $(seq 200); do
  left=$(alive "$pid")
  [ -z "$left" ] && break
  sleep 0.05
done
if [ -n "$left" ]; then
  echo "processes of the killed study still running:"
  echo "$left"
  exit 1
fi

# Every evaluation folder under its final name is complete; the one in flight is <point>.partial.
python3 - "$OUT/study/evaluations" <<'PY'
import os, sys
root = sys.argv[1]
names = sorted(os.listdir(root)) if os.path.isdir(root) else []
partial = [n for n in names if n.endswith(".partial")]
final = [n for n in names if not n.endswith(".partial")]
assert partial, f"no .partial folder of the evaluation in flight: {names}"
for n in final:
    for f in ("dem/summary.json", "fem/summary.json"):
        assert os.path.isfile(os.path.join(root, n, f)), f"{n}: {f} missing in a folder under its final name"
print(f"after the kill: {len(final)} complete, {len(partial)} partial")
PY

# The resumed study ends with every evaluation stored and none failed.
"$AUGER" optimize "${SETS[@]}" --threads 2 --json --out "$OUT/study" > "$OUT/summary.json" 2> "$OUT/resume.txt" ||
  { echo "the resumed study failed:"; cat "$OUT/resume.txt"; exit 1; }
python3 - "$OUT/summary.json" "$OUT/study/evaluations" <<'PY'
import json, os, sys
s = json.load(open(sys.argv[1]))
assert s["evaluations_failed"] == 0, s
assert s["evaluations_new"] + s["evaluations_cached"] == s["evaluations"], s
for n in os.listdir(sys.argv[2]):
    if not n.endswith(".partial"):
        assert os.path.isfile(os.path.join(sys.argv[2], n, "fem", "summary.json")), n
PY
echo "optimize_orphans: ok"
