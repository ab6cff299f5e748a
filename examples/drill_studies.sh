#!/usr/bin/env bash
# The seed paper's two drilling studies with our DEM (auger run examples/drill.toml --set ...):
#   speed study: 100/200/300/400 rpm at 0.05 m/s;  feed study: 0.03/0.05/0.07 m/s at 200 rpm.
# The bed is made once (bed cache, drill.bed_cache_dir) by the first run, then the other runs
# reuse it, PARALLEL at a time with one thread each. Output: $OUT/<case>/ and $OUT/table.csv.
# Scale knobs (environment): DEPTH (m, default 0.08), BED_DEPTH (m, 0.12), EXTRA (more --set
# arguments, e.g. "--set soil.clump_weights=[1.0,0.0,0.0,0.0]"), ONLY (case names to run, e.g.
# "n100_v0.05 n200_v0.05"; empty: all six), TABLE11=1 (instead the 12 speed-feed pairs of the
# paper's Table 11: 100-400 rpm x 0.03/0.05/0.07 m/s). A case whose summary.json exists is not run
# again.
set -euo pipefail
AUGER=${AUGER:-build/bin/auger}
OUT=${OUT:-results/drill-studies}
PARALLEL=${PARALLEL:-2}
DEPTH=${DEPTH:-0.08}
BED_DEPTH=${BED_DEPTH:-0.12}
EXTRA=${EXTRA:-}
ONLY=${ONLY:-}
mkdir -p "$OUT"
run_case() {  # name speed feed
  local name=$1 n=$2 v=$3
  if [ -n "$ONLY" ] && [[ " $ONLY " != *" $name "* ]]; then return 0; fi
  if [ -f "$OUT/$name/summary.json" ]; then return 0; fi
  # shellcheck disable=SC2086
  "$AUGER" run examples/drill.toml --set drill.speed_rpm="$n" --set drill.feed_m_s="$v" \
    --set drill.depth_m="$DEPTH" --set soil.bed_depth_m="$BED_DEPTH" --set output.paraview=false \
    $EXTRA --threads 1 --quiet --out "$OUT/$name" > "$OUT/$name.log" 2>&1 || echo "case $name failed (see $OUT/$name.log)"
}
# Shortest first, the slow feed (most steps) last: a run cut short by time keeps the most cases.
cases=("n200_v0.05 200 0.05" "n100_v0.05 100 0.05" "n400_v0.05 400 0.05" "n200_v0.07 200 0.07"
       "n300_v0.05 300 0.05" "n200_v0.03 200 0.03")
if [ "${TABLE11:-0}" = 1 ]; then
  cases=("n200_v0.05 200 0.05")
  for v in 0.07 0.05 0.03; do
    for n in 100 200 300 400; do
      [ "$n $v" = "200 0.05" ] || cases+=("n${n}_v$v $n $v")
    done
  done
fi
# The first case makes (and caches) the bed; the rest reuse it.
run_case ${cases[0]}
running=0
for c in "${cases[@]:1}"; do
  run_case $c &
  running=$((running + 1))
  if [ "$running" -ge "$PARALLEL" ]; then wait -n; running=$((running - 1)); fi
done
wait
python3 - "$OUT" <<'PY'
import json, sys, os
out = sys.argv[1]
keys = ["speed_rpm", "feed_m_s", "max_torque_nm", "mean_torque_nm", "max_total_force_n", "mean_total_force_n",
        "max_fx_n", "max_fy_n", "max_fz_n", "mean_fx_n", "mean_fy_n", "mean_fz_n", "power_w", "power_paper_kw",
        "spheres", "steps", "drill_wall_s", "particle_steps_per_s"]
rows = []
for name in sorted(os.listdir(out)):
    p = os.path.join(out, name, "summary.json")
    if os.path.isfile(p):
        s = json.load(open(p))
        rows.append([name] + [s.get(k) for k in keys])
with open(os.path.join(out, "table.csv"), "w") as f:
    f.write("case," + ",".join(keys) + "\n")
    for r in rows:
        f.write(",".join(f"{x:.6g}" if isinstance(x, float) else str(x) for x in r) + "\n")
print(open(os.path.join(out, "table.csv")).read())
PY
