#!/usr/bin/env bash
# auger optimize end to end on a tiny drilling case (DEM and FEM run as child `auger` processes):
# killed after its first stored evaluation, it resumes without redoing it; the summary has the
# CLI.md keys and the full-model re-run of the optimum; bad input exits 2 naming the key.
set -euo pipefail
AUGER=$1
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
SETS=(--set auger.outer_diameter_m=0.03 --set auger.shaft_diameter_m=0.01 --set auger.pitch_m=0.02
      --set auger.turns=1.5 --set auger.tip_length_m=0.01 --set auger.max_edge_m=0.004
      --set auger.blade_thickness_m=0.002 --set auger.shaft_extension_m=0.02 --set drill.bin_diameter_m=0.06
      --set drill.bin_height_m=0.06 --set soil.radius_m=0.003 --set 'soil.clump_weights=[1.0,0.0,0.0,0.0]'
      --set soil.bed_depth_m=0.03 --set drill.depth_m=0.018 --set drill.settle_s=0.25
      --set "drill.bed_cache_dir=\"$OUT/cache\"" --set fem.cells_per_turn=16 --set fem.cells_radial=2
      --set 'optimize.evaluation.set=[]' --set optimize.budget=4 --set optimize.initial_points=3
      --set optimize.hole_diameter_m=0.028 --set optimize.max_time_per_hole_s=1.0
      --set optimize.outer_diameter_m.lower=0.028 --set optimize.outer_diameter_m.upper=0.032
      --set optimize.outer_diameter_m.value=0.03 --set optimize.outer_diameter_m.fixed=true
      --set optimize.pitch_m.lower=0.018 --set optimize.pitch_m.upper=0.022 --set optimize.pitch_m.value=0.02
      --set optimize.pitch_m.fixed=true --set optimize.blade_thickness_m.value=0.002
      --set optimize.blade_thickness_m.fixed=true --set optimize.feed_m_s.value=0.07 --set optimize.feed_m_s.fixed=true)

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
