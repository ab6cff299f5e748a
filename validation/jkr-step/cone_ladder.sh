#!/usr/bin/env bash
# The cone index of the JKR soils on one bed at several time steps (dem/VALIDATION.md "Time step
# of the JKR soils"). For each soil: run A makes the bed at 25 % T_R (the seed paper's step, the
# adhesion limit off) and pushes; then pushes into A's bed.csv at each step of the ladder and at
# the default rule (dem.jkr_adhesion_steps = 3) and its half (6), each from two or three start
# heights (the run-to-run scatter of one bed). Prints one CSV line per run.
# usage: validation/jkr-step/cone_ladder.sh [AUGER] [OUT]   (one thread per run; ~1 h in all on one core)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$here/../..
auger=${1:-$root/build/bin/auger}
out=${2:-$root/results/jkr-step}
[[ -x $auger ]] || { echo "cone_ladder.sh: no auger binary at $auger" >&2; exit 2; }
mkdir -p "$out"
# the calibration bed of dem/CONE.md: Ø60 mm bin, single 2.5 mm spheres, push 15 mm at 0.1 m/s
bed=(--set cone.bin_diameter_m=0.06 --set cone.bin_height_m=0.12 --set soil.radius_m=0.0025
     --set 'soil.clump_weights=[1.0,0.0,0.0,0.0]' --set soil.bed_depth_m=0.07 --set cone.depth_m=0.015
     --set cone.speed_m_s=0.1 --set cone.settle_s=0.3 --set cone.shaft_length_m=0.06)
qc() {  # mean cone index over base depths >= 0
  python3 -c 'import json,sys
d=json.load(open(sys.argv[1])); p=[e for e in d["cone_index_profile"] if e["depth_m"] >= -1e-9]
print("%.2f,%.4g" % (sum(e["cone_index_kpa"] for e in p) / len(p), d["time_step_s"]))' "$1"
}
run() {  # tag, extra args...
  local tag=$1; shift
  [[ -f $out/$tag.json ]] || "$auger" run "$root/examples/cone.toml" "${bed[@]}" "$@" --threads 1 --quiet --json \
    --out "$out/$tag" > "$out/$tag.json.tmp" && mv "$out/$tag.json.tmp" "$out/$tag.json"
  echo "$tag,$(qc "$out/$tag.json")"
}
echo "run,cone_index_kpa,time_step_s"
for soil in paper recal; do
  case $soil in
    paper) s=() ;;
    recal) s=(--set pairs.soil_soil.surface_energy_j_m2=380 --set materials.soil.shear_modulus_pa=6.5e7) ;;
  esac
  run "${soil}_A" "${s[@]}" --set dem.jkr_adhesion_steps=0 --set cone.start_clearance_m=0.015
  b=(--set "cone.bed_csv=\"$out/${soil}_A/bed.csv\"")
  for f in 0.25 0.125 0.0625 0.03125; do
    for z in 0.015 0.01501; do
      [[ $z == 0.01501 && $f != 0.25 && $f != 0.03125 ]] && continue
      run "${soil}_f${f}_z${z}" "${s[@]}" "${b[@]}" --set dem.jkr_adhesion_steps=0 --set dem.time_step_fraction=$f \
        --set cone.start_clearance_m=$z
    done
  done
  for n in 3 6; do
    for z in 0.015 0.01501 0.01502; do
      run "${soil}_N${n}_z${z}" "${s[@]}" "${b[@]}" --set dem.jkr_adhesion_steps=$n --set cone.start_clearance_m=$z
    done
  done
done
