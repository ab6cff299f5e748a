#!/bin/bash
# Run the sub-model cross-checks (validation/README.md) in OUT: our driver (build/bin/crosscheck_dem)
# and LIGGGHTS 3.8 (`liggghts` on the PATH, 1 process) on the same small cases, then print the
# comparison table (validation/compare_submodels.py OUT).  About a minute on one core.
#   validation/run_submodels.sh OUT [SEEDS]     (SEEDS: column-collapse seeds, default "1 2 3 4")
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
out=${1:?usage: validation/run_submodels.sh OUT [SEEDS]}
seeds=${2:-1 2 3 4}
driver=${CROSSCHECK_DEM:-$root/build/bin/crosscheck_dem}
if ! command -v liggghts > /dev/null; then
  echo "run_submodels.sh: LIGGGHTS (liggghts) is not installed; it is the peer these cases compare with (apt-get install liggghts)" >&2
  exit 2
fi
if [ ! -x "$driver" ]; then
  echo "run_submodels.sh: $driver not found; build it with: cmake --build build --target crosscheck_dem" >&2
  exit 2
fi
mkdir -p "$out"
cd "$out"
cp "$here"/liggghts/case_*.liggghts "$here"/liggghts/materials.liggghts .
"$driver" meshes .
lig() { liggghts -log "log.$1" "${@:2}" > /dev/null; }
# (a) turntable, (d) rolling on a wall: LIGGGHTS cdt / off / epsd3 against ours cdt / none / sds
for law in cdt sds none; do
  "$driver" turntable $law > ours_turntable_$law.csv
  "$driver" rolling $law > ours_rolling_$law.csv
done
for rf in cdt off epsd3; do
  lig turntable_$rf -in case_turntable.liggghts -var rf $rf
  lig rolling_$rf -in case_rolling.liggghts -var rf $rf
done
# (b) crossings: name y x0 v n (x0 = minus the start position in the plate frame)
while read -r name y x0 v n; do
  "$driver" crossing "$name" > "ours_crossing_$name.csv"
  lig "crossing_$name" -in case_crossing.liggghts -var y "$y" -var x0 "$x0" -var v "$v" -var n "$n" -var tag "$name"
done << 'PATHS'
vertex 0.0 0.012 0.05 4800
edge 0.006 0.012 0.05 4800
vertex_stick 0.0 6.05e-6 0.001 120
edge_stick 0.006 0.00600605 0.001 120
PATHS
# (c) corner
for tag in flush inset; do
  "$driver" corner $tag > ours_corner_$tag.csv
  lig corner_$tag -in case_corner.liggghts -var tag $tag
done
# (c2) the auger STL's own flight-shaft junction: 8 frozen spheres overlapping shaft and flight
"$driver" junction "$root/data/liggghts-drill/auger.stl" > ours_junction.csv
cp "$root/data/liggghts-drill/auger.stl" .
k=0
tail -n +2 ours_junction.csv | while IFS=, read -r phi cx cy cz rest; do
  lig "junction_p$k" -in case_junction.liggghts -var stl auger.stl -var cx "$cx" -var cy "$cy" -var cz "$cz" -var tag "p$k"
  k=$((k + 1))
done
# (e) column collapse, several start seeds
for s in $seeds; do
  "$driver" column-start "$s" column_start.liggghts
  for rf in cdt off epsd3; do
    lig "column_${rf}_$s" -in case_column.liggghts -var rf $rf
    mv "column_$rf.dump" "column_${rf}_$s.dump"
  done
  for law in cdt sds none; do "$driver" column $law "$s" > "ours_column_${law}_$s.csv"; done
done
python3 "$here/compare_submodels.py" . --seeds "$seeds"
