#!/usr/bin/env bash
# Scale study of the virtual cone penetrometer (dem/CONE.md): how much the cone index depends on
# the bin diameter, the particle radius and the push speed. Each case is one `auger run` of
# examples/cone.toml with one knob changed from the base case; a table of the mean cone index
# over base depths DMIN..DMAX and the wall time goes to $OUT/table.csv.
# Environment: AUGER (binary), OUT (folder), PARALLEL (runs at a time, one thread each),
# EXTRA (more --set arguments, e.g. "--set pairs.soil_soil.surface_energy_j_m2=0.0"), ONLY (a
# space-separated list of case names to run, e.g. "base bin0.06"; empty: all). Cost on the shared
# 2-core machine (one thread, loaded): base 11 min, bin0.06 6 min (dem/CONE.md); a case whose
# summary.json exists is not run again.
set -euo pipefail
AUGER=${AUGER:-build/bin/auger}
OUT=${OUT:-results/cone-study}
PARALLEL=${PARALLEL:-1}
ONLY=${ONLY:-}
DMIN=${DMIN:-0.01}
DMAX=${DMAX:-0.04}
EXTRA=${EXTRA:-}
mkdir -p "$OUT"
# Base: Ø80 mm bin, 2.5 mm single spheres of the paper's soil (JKR γ = 5.85 J/m²), 0.1 m/s, 40 mm push.
BASE=(--set cone.bin_diameter_m=0.08 --set soil.radius_m=0.0025 --set 'soil.clump_weights=[1.0,0.0,0.0,0.0]'
      --set cone.speed_m_s=0.1 --set cone.depth_m=0.04 --set soil.bed_depth_m=0.085 --set cone.settle_s=0.4)
run_case() {  # name, then --set overrides
  local name=$1
  shift
  if [ -n "$ONLY" ] && [[ " $ONLY " != *" $name "* ]]; then return 0; fi
  if [ -f "$OUT/$name/summary.json" ]; then return 0; fi
  # shellcheck disable=SC2086
  "$AUGER" run examples/cone.toml "${BASE[@]}" "$@" $EXTRA --threads 1 --quiet --out "$OUT/$name" \
    > "$OUT/$name.log" 2>&1 || echo "case $name failed (see $OUT/$name.log)"
}
cases=("base"
       "bin0.06 --set cone.bin_diameter_m=0.06"
       "bin0.10 --set cone.bin_diameter_m=0.10"
       "r0.0020 --set soil.radius_m=0.002"
       "r0.0030 --set soil.radius_m=0.003"
       "v0.05 --set cone.speed_m_s=0.05"
       "v0.025 --set cone.speed_m_s=0.025")
running=0
for c in "${cases[@]}"; do
  # shellcheck disable=SC2086
  run_case $c &
  running=$((running + 1))
  if [ "$running" -ge "$PARALLEL" ]; then wait -n; running=$((running - 1)); fi
done
wait
python3 - "$OUT" "$DMIN" "$DMAX" <<'PY'
import json, os, sys
out, dmin, dmax = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
rows = []
for name in sorted(os.listdir(out)):
    f = os.path.join(out, name, "summary.json")
    if not os.path.exists(f):
        continue
    s = json.load(open(f))
    q = [p["cone_index_kpa"] for p in s["cone_index_profile"] if dmin <= p["depth_m"] <= dmax]
    mean = sum(q) / len(q) if q else float("nan")
    rows.append((name, s["spheres"], mean, s["max_cone_index_kpa"], s["wall_s"]))
base = next((r[2] for r in rows if r[0] == "base"), float("nan"))
with open(os.path.join(out, "table.csv"), "w") as t:
    t.write("case,spheres,mean_cone_index_kpa,change_vs_base,max_cone_index_kpa,wall_s\n")
    for n, sp, m, mx, w in rows:
        t.write(f"{n},{sp},{m:.4g},{m / base - 1:+.3f},{mx:.4g},{w:.1f}\n")
print(open(os.path.join(out, "table.csv")).read())
PY
