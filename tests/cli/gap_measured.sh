#!/usr/bin/env bash
# auger gap --measured on the DEM (examples/gap.toml's reduced case, drilled to 15 mm so the test
# stays short; post-processing candidates only, which need one DEM run per case): a generated
# time-series folder and the seed paper's Table 11 as scalars.csv give exit 0, the CLI.md summary
# keys and report.md; a rerun reads every DEM run from OUT/dem-runs; bad input exits 2 with one line.
set -euo pipefail
AUGER=$1
SRC=$(cd "$(dirname "$0")/../.." && pwd)
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
SETS=(--set drill.depth_m=0.015 --set soil.bed_depth_m=0.025 --set drill.settle_s=0.2 --set gap.min_phase_samples=3
      --set "drill.bed_cache_dir=\"$OUT/beds\"" --set gap.stones.consider=false --set gap.layers.consider=false
      --set gap.psd.consider=false --set gap.adhesion.consider=false)

# A generated folder: three cases, torque rising with depth in the soil plus 0.5 N m of rig friction.
mkdir -p "$OUT/meas"
python3 - "$OUT/meas" <<'PY'
import sys, os
d = sys.argv[1]
cases = [("a", 200.0, 0.05), ("b", 300.0, 0.1), ("c", 400.0, 0.07)]
with open(os.path.join(d, "conditions.csv"), "w") as f:
    f.write("case,speed_rpm,feed_m_s\n")
    for n, s, v in cases: f.write(f"{n},{s},{v}\n")
for n, s, v in cases:
    with open(os.path.join(d, n + ".csv"), "w") as f:
        f.write("t_s,depth_m,torque_nm,fx_n,fy_n,fz_n\n")
        t = 0.0
        while True:
            depth = -0.005 + v * t
            if depth > 0.015: break
            soil = max(depth, 0.0)
            f.write(f"{t:.4f},{depth:.6f},{0.5 + 40.0 * soil:.6f},{400 * soil:.5f},{900 * soil:.5f},{100 * soil:.5f}\n")
            t += 0.005
PY
"$AUGER" gap --measured "$OUT/meas" "$SRC/examples/gap.toml" "${SETS[@]}" --threads 1 --json --out "$OUT/g1" \
  > "$OUT/g1.json" 2> "$OUT/g1.err"
python3 - "$OUT/g1.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
for k in ["where", "ranking", "effect", "gap_before_pct", "gap_after_pct", "held_out_gap_before_pct",
          "held_out_gap_after_pct", "dem_runs"]:
    assert k in s, k
assert s["dem_runs"] == 3, s["dem_runs"]
PY
test -s "$OUT/g1/report.md"
test -s "$OUT/g1/summary.json"
# Resume: the same --out reads the three runs from the cache.
"$AUGER" gap --measured "$OUT/meas" "$SRC/examples/gap.toml" "${SETS[@]}" --threads 1 --json --out "$OUT/g1" \
  > "$OUT/g1b.json" 2> /dev/null
python3 -c "import json,sys; s=json.load(open(sys.argv[1])); assert s['dem_runs']==0 and s['dem_cache_hits']>=3, s" "$OUT/g1b.json"

# The seed paper's Table 11 (peak torque) as scalars.csv: its first six runs (five operating
# points), so that the test stays near a minute; the whole table's diagnosis is in the report.
mkdir -p "$OUT/t11"
head -n 7 "$SRC/data/seed-paper/table11_torque_runs.csv" > "$OUT/t11/scalars.csv"
"$AUGER" gap --measured "$OUT/t11" "$SRC/examples/gap.toml" "${SETS[@]}" --threads 1 --json --out "$OUT/g2" \
  > "$OUT/g2.json" 2> "$OUT/g2.err"
python3 - "$OUT/g2.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
assert "effect" in s and "where" in s and s["gap_before_pct"] > 0, s
PY
test -s "$OUT/g2/report.md"

# Bad input: exit 2 and one line naming what was wrong.
expect2() {
  set +e
  "$@" > /dev/null 2> "$OUT/bad.txt"
  local rc=$?
  set -e
  test "$rc" -eq 2 || { echo "expected exit 2, got $rc: $*"; cat "$OUT/bad.txt"; exit 1; }
}
expect2 "$AUGER" gap --quiet --out "$OUT/b1"
grep -q -- "--measured" "$OUT/bad.txt"
expect2 "$AUGER" gap --measured "$OUT/nonexistent" --quiet --out "$OUT/b2"
grep -q "nonexistent" "$OUT/bad.txt"
mkdir -p "$OUT/badcsv"
printf 'case,speed_rpm,feed_m_s,max_torque_nm\nr1,200,0.05,abc\n' > "$OUT/badcsv/scalars.csv"
expect2 "$AUGER" gap --measured "$OUT/badcsv" --quiet --out "$OUT/b3"
grep -q "scalars.csv" "$OUT/bad.txt"
expect2 "$AUGER" gap selftest --cases 1 --quiet --out "$OUT/b4"

# The run cache per model (gap.run_cache_dir): a second diagnosis of the same rig in another
# --out makes no DEM run and says so in its cost.
for o in g3 g4; do
  "$AUGER" gap --measured "$OUT/meas" "$SRC/examples/gap.toml" "${SETS[@]}" --set "gap.run_cache_dir=\"$OUT/cache\"" \
    --threads 1 --json --out "$OUT/$o" > "$OUT/$o.json" 2> /dev/null
done
python3 - "$OUT/g3.json" "$OUT/g4.json" <<'PY'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
assert a["cost"]["dem_runs"] == 3 and b["cost"]["dem_runs"] == 0 and b["cost"]["dem_cache_hits"] >= 3, (a["cost"], b["cost"])
assert b["cost"]["wall_s"] > 0 and b["verdict"] in ("effect", "model_error", "none"), b
PY
echo "gap_measured: ok"
