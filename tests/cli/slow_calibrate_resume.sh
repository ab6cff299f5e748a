#!/usr/bin/env bash
# `auger calibrate` on real (tiny) DEM repose runs, killed part-way and started again with the
# same --out: the second start reads every run the first one finished back from OUT/runs
# (files untouched) and runs only the rest; a third start runs nothing.
set -euo pipefail
auger="$1"
dir=$(mktemp -d)
trap 'kill -9 "${pid:-}" 2>/dev/null || true; rm -rf "$dir"' EXIT

# A cheap repose test: 80 single spheres in a 40 mm box, plate lifted at 0.3 m/s (about a second
# of CPU per run); 12 screening + 2 path + 13 Box–Behnken + 1 validation = 28 runs.
cat > "$dir/tiny.toml" <<'TOML'
[repose]
box_m = 0.04
plate_height_m = 0.04
fill_height_m = 0.08
bodies = 80
rate_per_s = 5000.0
clump_weights = [1.0, 0.0, 0.0, 0.0]
settle_s = 0.05
lift_speed_m_s = 0.3
lift_height_m = 0.04
after_lift_s = 0.1
runout_m = 0.08
lateral_margin_m = 0.0
[output]
paraview = false
hdf5 = false
[calibrate]
parallel_runs = 2
threads_per_run = 1
screen_paper_ranges = false
steepest_points = 2
centre_points = 1
validation_runs = 1
TOML
total=28
out="$dir/out"

"$auger" calibrate "$dir/tiny.toml" --out "$out" --quiet > /dev/null 2> "$dir/err1" &
pid=$!
# Kill it (SIGKILL: no clean-up) once at least 5 runs are stored.
for _ in $(seq 1 600); do
  n=$(find "$out/runs" -name '*.json' 2>/dev/null | wc -l || true)
  test "$n" -ge 5 && break
  kill -0 "$pid" 2>/dev/null || { echo "calibrate ended before it could be killed"; cat "$dir/err1"; exit 1; }
  sleep 0.1
done
kill -9 "$pid"
wait "$pid" 2>/dev/null || true
pid=
stored=$(find "$out/runs" -name '*.json' | wc -l)
test "$stored" -ge 5 || { echo "only $stored runs stored before the kill"; exit 1; }
test "$stored" -lt "$total" || { echo "the calibration finished before the kill ($stored runs)"; exit 1; }
(cd "$out/runs" && sha256sum -- *.json) > "$dir/before.sha"

"$auger" calibrate "$dir/tiny.toml" --out "$out" --quiet --json > "$dir/second.json" 2> "$dir/err2" ||
  { echo "second start failed"; cat "$dir/err2"; exit 1; }
(cd "$out/runs" && sha256sum -c --quiet "$dir/before.sha") || { echo "a stored run was rewritten"; exit 1; }
python3 - "$dir/second.json" "$stored" "$total" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
stored, total = int(sys.argv[2]), int(sys.argv[3])
assert j["runs_reused"] >= stored, (j["runs_reused"], stored)
assert j["runs_executed"] + j["runs_reused"] == total, (j["runs_executed"], j["runs_reused"], total)
assert j["runs_executed"] == total - j["runs_reused"]
assert len(j["validation_angles_deg"]) == 1
PY
test -f "$out/report.md"

"$auger" calibrate "$dir/tiny.toml" --out "$out" --quiet --json > "$dir/third.json" 2> "$dir/err3" ||
  { echo "third start failed"; cat "$dir/err3"; exit 1; }
python3 - "$dir/second.json" "$dir/third.json" "$total" <<'PY'
import json, sys
a, b = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert b["runs_executed"] == 0 and b["runs_reused"] == int(sys.argv[3]), (b["runs_executed"], b["runs_reused"])
assert b["validation_angles_deg"] == a["validation_angles_deg"]
PY
echo "killed after $stored of $total runs; resumed without repeating them"
