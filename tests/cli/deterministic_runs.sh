#!/usr/bin/env bash
# Deterministic by construction: every scenario kind (bed, impact, repose, drill, cone), run twice
# with the same seed and the same thread count (2), gives a bit-identical summary.json except the
# wall-clock keys; a different seed changes it (so the comparison can fail). Small cases.
set -euo pipefail
AUGER=$1
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT

declare -A CASE
CASE[bed]="--set bed.fill_hi_m=[0.0975,0.0975,0.012] --set bed.settle_steps=300 --set bed.timed_steps=100"
CASE[impact]=""
CASE[repose]="--set repose.bodies=40 --set repose.seeds=1 --set repose.rate_per_s=4000 --set repose.settle_s=0.05
  --set repose.lift_speed_m_s=0.3 --set repose.after_lift_s=0.05"
CASE[drill]="--set auger.outer_diameter_m=0.03 --set auger.shaft_diameter_m=0.01 --set auger.pitch_m=0.02
  --set auger.turns=1.5 --set auger.tip_length_m=0.01 --set auger.max_edge_m=0.004 --set auger.blade_thickness_m=0.002
  --set auger.shaft_extension_m=0.02 --set drill.bin_diameter_m=0.06 --set drill.bin_height_m=0.06
  --set soil.radius_m=0.003 --set soil.clump_weights=[1.0,0.0,0.0,0.0] --set soil.bed_depth_m=0.03
  --set drill.depth_m=0.012 --set drill.feed_m_s=0.1 --set drill.settle_s=0.15"
CASE[cone]="--set cone.bin_diameter_m=0.06 --set cone.bin_height_m=0.1 --set soil.radius_m=0.003
  --set soil.clump_weights=[1.0,0.0,0.0,0.0] --set soil.bed_depth_m=0.055 --set pairs.soil_soil.surface_energy_j_m2=0.0
  --set cone.depth_m=0.012 --set cone.speed_m_s=0.1 --set cone.start_clearance_m=0.01 --set cone.settle_s=0.15
  --set cone.shaft_length_m=0.05"

run() {  # kind seed folder
  # Each run makes its settled bed in a cache of its own (inside its folder).
  # shellcheck disable=SC2086
  "$AUGER" run --set "scenario.kind=\"$1\"" ${CASE[$1]} --set "drill.bed_cache_dir=\"$3/bed-cache\"" \
    --set output.paraview=false --set output.hdf5=false \
    --seed "$2" --threads 2 --quiet --out "$3" > /dev/null 2> "$3.stderr" ||
    { echo "$1 (seed $2) failed:"; cat "$3.stderr"; exit 1; }
}

for kind in bed impact repose drill cone; do
  run "$kind" 7 "$OUT/$kind-a"
  run "$kind" 7 "$OUT/$kind-b"
  run "$kind" 8 "$OUT/$kind-c"
  python3 - "$kind" "$OUT/$kind-a" "$OUT/$kind-b" "$OUT/$kind-c" <<'PY'
import json, sys
kind, a, b, c = sys.argv[1:]
def clock(key):  # wall-clock keys: wall_s, dem_wall_s, wall_s_per_run, particle_steps_per_s, ...
    return "wall_s" in key or key.endswith("steps_per_s") or key.endswith("elapsed_s")
def load(folder):
    s = json.load(open(folder + "/summary.json"))
    def strip(v):
        if isinstance(v, dict):
            return {k: strip(x) for k, x in v.items() if not clock(k)}
        if isinstance(v, list):
            return [strip(x) for x in v]
        if isinstance(v, str):  # the output folder appears in paths
            return v.replace(folder, "OUT")
        return v
    return strip(s)
sa, sb, sc = load(a), load(b), load(c)
if sa != sb:
    diff = [k for k in sa if sa.get(k) != sb.get(k)]
    sys.exit(f"{kind}: the same seed and threads gave different summaries: {diff}")
if kind != "impact" and sa == sc:  # the impact has no random step
    sys.exit(f"{kind}: another seed gave the same summary (the comparison cannot fail)")
print(f"{kind}: {len(sa)} summary keys bit-identical")
PY
done
echo "deterministic_runs: ok"
