#!/usr/bin/env bash
# auger run with scenario.kind = "drill" on a tiny bin: exit 0, the CLI.md summary keys, the
# series and load files; its loads drive `auger fem --loads`; `auger bench drill` times it from the
# bed cache; a bad [soil] value exits 2 naming the key.
set -euo pipefail
AUGER=$1
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
SETS=(--set 'scenario.kind="drill"' --set auger.outer_diameter_m=0.03 --set auger.shaft_diameter_m=0.01
      --set auger.pitch_m=0.02 --set auger.turns=1.5 --set auger.tip_length_m=0.01 --set auger.max_edge_m=0.004
      --set auger.blade_thickness_m=0.002 --set auger.shaft_extension_m=0.02 --set drill.bin_diameter_m=0.06
      --set drill.bin_height_m=0.06 --set soil.radius_m=0.003 --set 'soil.clump_weights=[1.0,0.0,0.0,0.0]'
      --set soil.bed_depth_m=0.03 --set drill.depth_m=0.018 --set drill.feed_m_s=0.1 --set drill.settle_s=0.25
      --set output.paraview=false --set "drill.bed_cache_dir=\"$OUT/cache\"")
"$AUGER" run "${SETS[@]}" --threads 1 --json --out "$OUT/run" > "$OUT/stdout.json" 2> "$OUT/stderr.txt"
python3 - "$OUT/stdout.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
for k in ["scenario", "particles", "steps", "wall_s", "particle_steps_per_s", "max_torque_nm", "mean_torque_nm",
          "max_total_force_n", "mean_total_force_n", "max_fx_n", "max_fy_n", "max_fz_n", "power_w", "power_paper_kw"]:
    assert k in s, k
assert s["scenario"] == "drill"
assert s["max_torque_nm"] > 0 and s["mean_torque_nm"] > 0, s
assert abs(s["power_paper_kw"] - s["max_torque_nm"] * s["speed_rpm"] / 9550) < 1e-12
PY
test -s "$OUT/run/drill_series.csv"
test -s "$OUT/run/drill_loads.h5"
test -s "$OUT/run/forces_vs_depth.svg"
# The run's blade loads drive the FE model (auger fem --loads): sums kept, stress and wear life out.
if "$AUGER" info --json --out "$OUT/info" | grep -q '"fem"'; then
  "$AUGER" fem --loads "$OUT/run" --set fem.cells_per_turn=16 --set fem.cells_radial=2 --json --out "$OUT/fem" \
    > "$OUT/fem.json" 2> "$OUT/fem.txt"
  python3 - "$OUT/fem.json" "$OUT/stdout.json" <<'PY'
import json, sys
f = json.load(open(sys.argv[1]))
c = f["coupling"]
assert c["mapped_force_rel_error"] < 1e-10 and c["mapped_moment_rel_error"] < 1e-10, c
assert c["blade_triangles"] > 0 and c["dem_torque_nm"] > 0, c
assert c["max_projection_distance_m"] < 0.002, c   # DEM flight and FE blade in one frame
assert f["max_von_mises_pa"] > 0 and f["safety_factor"] > 0, f
PY
  set +e
  "$AUGER" fem --loads "$OUT/nothing-here" --quiet --out "$OUT/fem-bad" > /dev/null 2> "$OUT/fem-bad.txt"
  rc=$?
  set -e
  test "$rc" -eq 2
  grep -q "drill_loads.h5" "$OUT/fem-bad.txt"
fi
# auger bench drill: the same case from the bed cache, timed per phase, nothing but the summary.
"$AUGER" bench drill "${SETS[@]}" --threads 1 --json --quiet --out "$OUT/bench" > "$OUT/bench.json"
python3 - "$OUT/bench.json" <<'PY'
import json, sys
b = json.load(open(sys.argv[1]))
assert b["bed_from_cache"] is True and b["spheres"] > 0 and b["steps"] > 0, b
assert b["particle_steps_per_s"] > 0 and b["drill_wall_s"] > 0, b
assert set(b["phases"]) == {"approach", "cutting"}, b["phases"]
assert sum(p["steps"] for p in b["phases"].values()) == b["steps"], b
PY
test ! -e "$OUT/bench/drill_series.csv"
set +e
"$AUGER" run "${SETS[@]}" --set soil.stones.volume_fraction=0.1 --set soil.stones.diameter_m=0.004 --quiet \
  --out "$OUT/bad" > /dev/null 2> "$OUT/bad.txt"
rc=$?
set -e
test "$rc" -eq 2
grep -q "soil.stones.diameter_m" "$OUT/bad.txt"
echo "drill_small: ok"
