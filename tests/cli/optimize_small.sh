#!/usr/bin/env bash
# auger optimize end to end on a tiny drilling case (DEM and FEM run as child `auger` processes):
# killed after its first stored evaluation, it resumes without redoing it; the summary has the
# CLI.md keys and the full-model re-run of the optimum; bad input exits 2 naming the key.
set -euo pipefail
AUGER=$1
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
source "$(dirname "$0")/optimize_tiny_case.bash"

# Bad input: exit 2 with the key named, nothing run.
set +e
"$AUGER" optimize "${SETS[@]}" --set optimize.objective=fastest --out "$OUT/bad" 2> "$OUT/bad.txt"
rc=$?
set -e
test "$rc" -eq 2 || { echo "bad objective: exit $rc, expected 2"; exit 1; }
grep -q 'optimize.objective' "$OUT/bad.txt"

# Kill the study once its first evaluation is stored, then resume it.
setsid "$AUGER" optimize "${SETS[@]}" --threads 1 --quiet --out "$OUT/study" > /dev/null 2>&1 &
pid=$!
for _ in $(seq 600); do
  if [ -f "$OUT/study/evaluations.json" ] &&
     python3 -c "import json,sys; sys.exit(0 if len(json.load(open('$OUT/study/evaluations.json'))['evaluations']) >= 1 else 1)" 2>/dev/null; then
    break
  fi
  sleep 0.1
done
kill -9 -- -"$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
test ! -f "$OUT/study/summary.json" || { echo "the study finished before it could be killed"; exit 1; }
"$AUGER" optimize "${SETS[@]}" --threads 2 --json --out "$OUT/study" > "$OUT/summary.json" 2> "$OUT/stderr.txt"
python3 - "$OUT/summary.json" "$OUT/study" <<'PY'
import json, os, sys
s = json.load(open(sys.argv[1]))
for k in ["optimum", "power_w", "constraints", "evaluations", "ipopt_status", "verified", "stop_reason"]:
    assert k in s, k
for k in ["speed_rpm", "feed_m_s", "pitch_m", "blade_thickness_m", "outer_diameter_m"]:
    assert k in s["optimum"], k
assert 100 <= s["optimum"]["speed_rpm"] <= 400, s["optimum"]
assert s["optimum"]["feed_m_s"] == 0.07
assert s["evaluations_cached"] >= 1, s            # the killed run's evaluation was kept
assert s["evaluations_new"] + s["evaluations_cached"] == s["evaluations"], s
assert s["evaluations"] <= 4 and s["evaluations_failed"] == 0, s
assert s["power_w"] > 0
for name in ["stress_pa", "wear_depth_per_hole_m", "time_per_hole_s"]:
    c = s["constraints"][name]
    assert c["value"] is not None and c["limit"] > 0, (name, c)
assert abs(s["constraints"]["time_per_hole_s"]["value"] - 0.018 / 0.07) < 1e-9
v = s["verified"]
assert v["ok"] and v["all_satisfied"] in (True, False) and "stress_pa" in v["constraints"], v
study = sys.argv[2]
for f in ["report.md", "convergence.svg", "constraints.svg", "power_vs_speed_rpm.svg", "study_config.toml"]:
    assert os.path.getsize(os.path.join(study, f)) > 0, f
opt = [d for d in os.listdir(os.path.join(study, "optimum")) if os.path.isdir(os.path.join(study, "optimum", d))]
assert len(opt) == 1 and os.path.exists(os.path.join(study, "optimum", opt[0], "dem", "particles.pvd")), opt
PY
# The same folder with another config is refused (its stored evaluations would not fit).
set +e
"$AUGER" optimize "${SETS[@]}" --set optimize.penalty=20 --out "$OUT/study" 2> "$OUT/other.txt"
rc=$?
set -e
test "$rc" -eq 2 || { echo "other config in the same folder: exit $rc, expected 2"; exit 1; }
grep -q 'study_config.toml differs' "$OUT/other.txt"
echo "optimize_small: ok"
