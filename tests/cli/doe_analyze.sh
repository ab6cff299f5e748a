#!/usr/bin/env bash
# auger doe: analyze the seed paper's Table 7 and check the summary against Table 8 and the
# paper's text; write designs; bad input exits 2 with one line on stderr.
# $1: the auger executable.
set -u
AUGER="$1"
HERE="$(cd "$(dirname "$0")" && pwd)"
SEED="$HERE/../../data/seed-paper"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# --- analyze Table 7 (quadratic, coded by the column ranges), --json: only JSON on stdout
"$AUGER" doe analyze "$SEED/table07_box_behnken.csv" --response repose_angle_deg --model quadratic \
  --out "$TMP/t7" --json --target 35.55 --starts 50 > "$TMP/t7.json" 2> "$TMP/t7.err" || fail "analyze exit $?: $(cat "$TMP/t7.err")"
python3 - "$TMP/t7.json" "$TMP/t7/summary.json" <<'PY' || fail "summary values"
import json, sys
out = json.load(open(sys.argv[1]))           # stdout must be exactly one JSON object
s = json.load(open(sys.argv[2]))
assert out["r2"] == s["r2"]
def near(a, b, tol, what):
    # tol: half a unit of the paper's last printed digit; 1e-12 more for round-off (the exact
    # 0.48325 of G^2 sits on the rounding boundary of its four printed decimals)
    assert abs(a - b) <= tol + 1e-12, f"{what}: {a} vs {b}"
near(s["r2"], 0.9369, 5e-5, "r2")
near(s["r2_adj"], 0.8558, 5e-5, "r2_adj")
near(s["cv_pct"], 0.81, 5e-3, "cv_pct")
near(s["adeq_precision"], 11.905, 5e-4, "adeq_precision")
near(s["lack_of_fit"]["p"], 0.1287, 5e-5, "lack of fit p")
assert s["lack_of_fit"]["df"] == 3 and s["pure_error"]["df"] == 4 and s["residual"]["df"] == 7
assert s["model"]["df"] == 9
near(s["r2_pred"], 0.2419, 5e-5, "r2_pred")
terms = {t["name"]: t for t in s["terms"]}
for k in ("name", "coef_coded", "coef_actual", "ss", "df", "f", "p"):
    assert all(k in t for t in s["terms"]), k
near(terms["G"]["coef_coded"], 0.76, 1e-9, "G")
near(terms["GA"]["coef_coded"], -0.2175, 1e-9, "GA")
near(terms["G^2"]["coef_coded"], 0.4833, 5e-5, "G^2")
near(terms["G"]["p"], 0.0001, 5e-5, "p(G)")
assert len(s["solutions"]) >= 5 and all(abs(x["predicted"] - 35.55) < 1e-6 for x in s["solutions"])
assert s["command"] == "doe analyze"
PY
[ -s "$TMP/t7/anova.txt" ] || fail "no anova.txt"
grep -q "Lack of Fit" "$TMP/t7/anova.txt" || fail "anova.txt lacks the lack-of-fit line"

# --- Table 11, two-way with Type II sums of squares: the paper's Table 12
"$AUGER" doe analyze "$SEED/table11_torque_runs.csv" --response max_torque_nm --factors speed_rpm,feed_m_s \
  --model twoway --ss-type 2 --out "$TMP/t11" --quiet > "$TMP/t11.txt" 2>&1 || fail "twoway exit $?"
python3 - "$TMP/t11/summary.json" <<'PY' || fail "twoway values"
import json, sys
s = json.load(open(sys.argv[1]))
t = {x["name"]: x for x in s["terms"]}
assert abs(t["speed_rpm"]["ss"] - 5894.95) < 5e-3, t["speed_rpm"]["ss"]
assert abs(t["feed_m_s"]["ss"] - 701.73) < 5e-3
assert t["speed_rpm*feed_m_s"]["df"] == 6 and abs(t["speed_rpm*feed_m_s"]["f"] - 28.10) < 5e-3
assert s["lack_of_fit"] is None and s["pure_error"]["df"] == 5 and s["r2_pred"] is None
PY

# Options before the positional CSV (lists are single arguments).
"$AUGER" doe analyze --factors G,A,E --low 3.5,0.35,0.5 --high 8.2,0.65,0.7 "$SEED/table07_box_behnken.csv" \
  --response repose_angle_deg --out "$TMP/t7b" --json > "$TMP/t7b.json" || fail "options before the CSV"
python3 -c "import json; s=json.load(open('$TMP/t7b.json')); assert abs(s['r2']-0.9369)<5e-5 and s['factors'][0]['low']==3.5, s['factors']" || fail "explicit coding"

# --- designs
"$AUGER" doe design bbd3 --factors G,A,E --low 3.5,0.35,0.5 --high 8.2,0.65,0.7 --out "$TMP/bbd" --json > "$TMP/bbd.json" || fail "bbd3"
python3 -c "import json,sys; s=json.load(open('$TMP/bbd.json')); assert s['runs']==17, s" || fail "bbd3 runs"
[ "$(wc -l < "$TMP/bbd/design.csv")" -eq 18 ] || fail "bbd3 design.csv rows"
"$AUGER" doe design pb12 --out "$TMP/pb" --json --randomise --seed 5 > "$TMP/pb.json" || fail "pb12"
python3 -c "import json; s=json.load(open('$TMP/pb.json')); assert s['runs']==12 and len(s['factors'])==7, s" || fail "pb12 runs"
"$AUGER" doe design ccd --factors x,y --alpha face --centre 3 --out "$TMP/ccd" --json > "$TMP/ccd.json" || fail "ccd"
python3 -c "import json; s=json.load(open('$TMP/ccd.json')); assert s['runs']==11 and s['alpha']==1, s" || fail "ccd runs"
"$AUGER" doe design steepest --factors G,A,E --coef 4.14,0.94,1.06 --start 3.5,0.35,0.5 --step 2.3333,0.15,0.1 \
  --out "$TMP/sa" --json > "$TMP/sa.json" || fail "steepest"
python3 -c "import json; s=json.load(open('$TMP/sa.json')); assert s['runs']==4, s" || fail "steepest runs"
# A written design analyses back (round trip through design.csv with a made-up response).
python3 - "$TMP/bbd/design.csv" "$TMP/bbd_y.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
with open(sys.argv[2], "w") as f:
    f.write("run,G,A,E,y\n")
    for i, r in enumerate(rows):
        g, a, e = (float(r[k + "_coded"]) for k in "GAE")
        f.write(f"{r['run']},{r['G']},{r['A']},{r['E']},{10 + g + 2*a*a - 0.5*g*e + 0.01*((i*7)%5 - 2)}\n")
PY
"$AUGER" doe analyze "$TMP/bbd_y.csv" --response y --out "$TMP/rt" --json > "$TMP/rt.json" || fail "round trip"
python3 -c "
import json; s=json.load(open('$TMP/rt.json')); t={x['name']:x for x in s['terms']}
assert abs(t['G']['coef_coded']-1)<0.02 and abs(t['A^2']['coef_coded']-2)<0.03 and abs(t['GE']['coef_coded']+0.5)<0.02, t" || fail "round-trip coefficients"

# --- bad input: exit 2 and one line naming the file
expect_bad() {
  local what="$1"; shift
  "$AUGER" "$@" --out "$TMP/bad" --quiet > "$TMP/bad.out" 2> "$TMP/bad.err"
  local rc=$?
  [ $rc -eq 2 ] || fail "$what: exit $rc, expected 2 ($(cat "$TMP/bad.err"))"
  [ "$(wc -l < "$TMP/bad.err")" -eq 1 ] || fail "$what: expected one line on stderr, got: $(cat "$TMP/bad.err")"
}
expect_bad "missing column" doe analyze "$SEED/table07_box_behnken.csv" --response nope
grep -q "table07_box_behnken.csv" "$TMP/bad.err" || fail "missing column message lacks the file"
printf 'G,A,y\n1,2,3\n2,x,4\n3,1,5\n' > "$TMP/text.csv"
expect_bad "non-numeric cell" doe analyze "$TMP/text.csv" --response y --model linear
grep -q "text.csv" "$TMP/bad.err" || fail "non-numeric message lacks the file"
head -6 "$SEED/table07_box_behnken.csv" > "$TMP/few.csv"
expect_bad "too few runs" doe analyze "$TMP/few.csv" --response repose_angle_deg --factors G,A,E
grep -q "few.csv" "$TMP/bad.err" || fail "too-few message lacks the file"
printf 'a,b,y\n1,2,3\n2,4,4\n3,6,6\n4,8,5\n5,10,9\n' > "$TMP/sing.csv"
expect_bad "singular design" doe analyze "$TMP/sing.csv" --response y --model linear
grep -q "singular" "$TMP/bad.err" || fail "singular message: $(cat "$TMP/bad.err")"
expect_bad "bbd with 6 factors" doe design bbd --factors a,b,c,d,e,f
expect_bad "low/high count" doe design bbd3 --low 1,2 --high 3,4
expect_bad "non-numeric list" doe design bbd3 --low 1,x,3 --high 3,4,5
echo "doe_analyze: all checks passed"
