#!/usr/bin/env bash
# Cohesive column collapse in auger and in LAMMPS (pair granular jkr): 392 spheres of 4 mm on the
# start lists of crosscheck_dem column-start, released on a steel floor, for each surface energy
# and seed; prints one CSV row per run with the column's settled state (compare.py reads it).
# usage: validation/jkr-column/run.sh OUT [CROSSCHECK_DEM] ["GAMMAS"] ["SEEDS"] [T_END] [DT]
#   defaults: build/bin/crosscheck_dem, "0 1 2 4 5.85 10", "1 2 3 4", 1.0 s, 5e-5 s
# Needs LAMMPS as `lmp` (Debian package `lammps`); without it only auger runs.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out=${1:?usage: run.sh OUT [CROSSCHECK_DEM] [GAMMAS] [SEEDS] [T_END] [DT]}
dem=${2:-$here/../../build/bin/crosscheck_dem}
gammas=${3:-0 1 2 4 5.85 10}
seeds=${4:-1 2 3 4}
t_end=${5:-1.0}
dt=${6:-5e-5}
[[ -x $dem ]] || { echo "run.sh: no crosscheck_dem at $dem (cmake --build build --target crosscheck_dem)" >&2; exit 2; }
have_lmp=1
command -v lmp >/dev/null || { have_lmp=0; echo "run.sh: no lmp (apt-get install lammps): LAMMPS runs skipped" >&2; }
mkdir -p "$out"
# The mapping of auger's contact to LAMMPS's (validation/jkr-column/README.md):
#  - normal damping: LAMMPS Tsuji c = α(e_L) sqrt(m* (4/3) E* a), ours sqrt(5)|β(e)| times the same
#    root, so e_L solves α(e_L) = sqrt(5)|β(e)| (as in jkr-impact/run.sh);
#  - tangential damping: LAMMPS xt·c_n, ours c_n sqrt(S_t/S_n) = c_n sqrt(4 G*/E*);
#  - floor: LAMMPS 2021's wall/gran granular uses E* = E_w / (2 (1 − ν_w)) (measured with a sphere
#    at rest: 1.9287e6 Pa for E_w 2.7e6, ν_w 0.3), so E_w = 2 (1 − ν_w) E*_ours.
read -r e_l e_lw xt e_w < <(PYTHONPATH="$here/.." python3 - <<'PY'
import math
from tsuji import lammps_restitution
g_s, nu_s, g_w, nu_w = 1.0e6, 0.35, 7.923e10, 0.30
e_s, e_w = 2 * g_s * (1 + nu_s), 2 * g_w * (1 + nu_w)
e_star_ss = 1 / (2 * (1 - nu_s**2) / e_s)
g_star_ss = 1 / (2 * (2 - nu_s) / g_s)
e_star_sw = 1 / ((1 - nu_s**2) / e_s + (1 - nu_w**2) / e_w)
xt = math.sqrt(4 * g_star_ss / e_star_ss)
print(f"{lammps_restitution(0.65):.12f} {lammps_restitution(0.2):.12f} {xt:.12f} {2 * (1 - nu_w) * e_star_sw:.8e}")
PY
)
metrics() {  # code gamma seed break file(x,y,z rows after a header line)
  python3 - "$@" <<'PY'
import sys
code, gamma, seed, brk, path = sys.argv[1:6]
skip = 9 if code == "lammps" else 1   # LAMMPS dump: 9 header lines, then id x y z
rows = [list(map(float, l.replace(",", " ").split())) for l in open(path).read().splitlines()[skip:] if l.strip()]
z = [r[-1] for r in rows]
R = 0.004
n = len(z)
foot = 0.035  # the column's half-width (7 × 8.1 mm / 2 ≈ 28 mm) plus a radius
inside = [r for r in rows if abs(r[-3]) < foot and abs(r[-2]) < foot]
top = max((r[-1] for r in inside), default=0.0) + R
print(f"{code},{gamma},{seed},{brk},{n},{sum(z) / n:.6g},{sum(1 for v in z if v > 1.5 * R) / n:.6g},{top:.6g},{len(inside) / n:.6g}")
PY
}
echo "code,gamma_j_m2,seed,break,spheres,z_cm_m,elevated_fraction,height_m,inside_fraction"
for s in $seeds; do
  "$dem" column-start "$s" "$out/start_$s.lammps"
  for g in $gammas; do
    for brk in lammps edem; do
      "$dem" jkr-column "$g" "$s" "$brk" "$t_end" "$dt" > "$out/ours_${g}_${s}_$brk.csv"
      metrics auger "$g" "$s" "$brk" "$out/ours_${g}_${s}_$brk.csv"
    done
    if ((have_lmp)); then
      lmp -in "$here/column.lammps" -log none -echo none -screen none -var start "$out/start_$s.lammps" -var gamma "$g" \
        -var eL "$e_l" -var eLw "$e_lw" -var xt "$xt" -var Ew "$e_w" -var nuw 0.30 -var dt "$dt" -var T "$t_end" \
        -var out "$out/lammps_${g}_$s.dump"
      metrics lammps "$g" "$s" lammps "$out/lammps_${g}_$s.dump"
    fi
  done
done
