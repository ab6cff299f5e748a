#!/usr/bin/env bash
# JKR head-on impact in auger and in LAMMPS (pair granular jkr), both break rules, and the
# independent 1-D integration (ode.py): prints a CSV table of restitution against speed.
# usage: validation/jkr-impact/run.sh [AUGER_BINARY] [SPEED ...]     (defaults build/bin/auger, 1 2 3 5 8)
# Needs LAMMPS as `lmp` (Debian package `lammps`); without it the LAMMPS columns are skipped.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
auger=${1:-$here/../../build/bin/auger}
shift || true
speeds=("$@")
((${#speeds[@]})) || speeds=(1 2 3 5 8)
[[ -x $auger ]] || { echo "run.sh: no auger binary at $auger (build first)" >&2; exit 2; }
have_lmp=1
command -v lmp >/dev/null || { have_lmp=0; echo "run.sh: no lmp (apt-get install lammps): LAMMPS columns skipped" >&2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# The paper soil: G 1 MPa, ν 0.35 (E 2.7 MPa), ρ 1570 kg/m³, R 2 mm, γ 5.85 J/m², e 0.65.
# LAMMPS's Tsuji damping is c = α(e_L) sqrt(m* (4/3) E* a); ours is c = sqrt(5) |β(e)| times the
# same root (2 sqrt(5/6) |β| sqrt(2 E* a m*)). e_L solves α(e_L) = sqrt(5) |β(0.65)| (α is the
# polynomial in LAMMPS's pair_coeff, decreasing on [0, 1]).
read -r e_l dt < <(PYTHONPATH="$here/.." python3 - <<'PY'
import math
from tsuji import lammps_restitution
t_r = math.pi * 0.002 * math.sqrt(1570 / 1e6) / (0.1631 * 0.35 + 0.8766)
print(f"{lammps_restitution(0.65):.12f} {0.01 * t_r:.12e}")
PY
)
ours() {  # speed break
  "$auger" run "$here/impact.toml" --quiet --json --set impact.speed_m_s="$1" \
    --set "pairs.soil_soil.jkr_break=\"$2\"" --out "$tmp/a" 2>/dev/null |
    python3 -c 'import json,sys; print("%.4f" % json.load(sys.stdin)["restitution"])' 2>/dev/null || echo stuck
}
lammps() {  # speed: the LAMMPS 2022 break rule is its own
  ((have_lmp)) || { echo -; return; }
  lmp -in "$here/impact.lammps" -log none -echo none -var R 0.002 -var v "$1" -var gamma 5.85 \
    -var E 2.7e6 -var nu 0.35 -var rho 1570 -var eL "$e_l" -var dt "$dt" -var T 0.004 2>&1 |
    awk -v v="$1" '/^result/ {for (i = 1; i <= NF; ++i) {split($i, kv, "="); x[kv[1]] = kv[2]}
                   if (x["gap"] < 0) print "stuck"; else printf "%.4f\n", x["vrel_after"] / v}'
}
python3 "$here/ode.py" "${speeds[@]}" > "$tmp/ode.csv"
echo "speed_m_s,auger_edem,auger_lammps,lammps,ode_edem,ode_lammps"
for s in "${speeds[@]}"; do
  ode=$(awk -F, -v s="$s" 'NR > 1 && $1 + 0 == s + 0 {print $2 "," $3}' "$tmp/ode.csv")
  echo "$s,$(ours "$s" edem),$(ours "$s" lammps),$(lammps "$s"),$ode"
done
