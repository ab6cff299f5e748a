#!/usr/bin/env bash
# Restitution of the JKR head-on impact (validation/jkr-impact/impact.toml) against the step:
# prints fraction-of-T_R, e at 2, 3 and 5 m/s (dem/VALIDATION.md "Time step of the JKR soils").
# usage: validation/jkr-step/impact_ladder.sh [AUGER]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
auger=${1:-$here/../../build/bin/auger}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "fraction,e_2,e_3,e_5"
for f in 0.25 0.125 0.0625 0.03 0.01 0.003; do
  line=$f
  for v in 2 3 5; do
    e=$("$auger" run "$here/../jkr-impact/impact.toml" --quiet --json --set impact.speed_m_s=$v \
        --set impact.time_step_fraction=$f --out "$tmp/a" | python3 -c 'import json,sys; print("%.4f" % json.load(sys.stdin)["restitution"])')
    line+=",$e"
  done
  echo "$line"
done
