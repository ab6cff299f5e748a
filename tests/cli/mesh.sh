#!/usr/bin/env bash
# `auger mesh`: writes a watertight auger.stl with the fixed summary keys; --json prints only the
# summary; a bad [auger] value exits 2 naming the key; the STL can be fed back as auger.stl_file.
set -euo pipefail
auger="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

"$auger" mesh --out "$dir/a" --json > "$dir/a.json"
python3 - "$dir/a.json" "$dir/a/summary.json" <<'PY'
import json, sys
out = json.load(open(sys.argv[1]))
s = json.load(open(sys.argv[2]))
assert out["triangles"] == s["triangles"] > 1000, s
assert s["watertight"] is True, s
assert abs(s["outer_diameter_m"] - 0.080) < 1e-9, s
assert s["pitch_m"] == 0.06, s
assert 0 < s["volume_m3"] < s["exact_volume_m3"] * 1.0, s
assert (s["exact_volume_m3"] - s["volume_m3"]) / s["exact_volume_m3"] < 0.01, s
PY
test -s "$dir/a/auger.stl"
test "$(stat -c %s "$dir/a/auger.stl")" -eq $((84 + 50 * $(python3 -c "import json;print(json.load(open('$dir/a/summary.json'))['triangles'])")))

# Bad input: exit 2 and the key in the message.
set +e
"$auger" mesh --out "$dir/b" --set auger.shaft_diameter_m=0.1 --quiet 2> "$dir/b.err"
rc=$?
set -e
test "$rc" -eq 2
grep -q "auger.shaft_diameter_m" "$dir/b.err"

# The written STL read back (in mm, with stl_scale) as the auger.
python3 - "$dir/a/auger.stl" "$dir/mm.stl" <<'PY'
import struct, sys
data = bytearray(open(sys.argv[1], "rb").read())
n = struct.unpack_from("<I", data, 80)[0]
for f in range(n):
    base = 84 + 50 * f + 12
    xyz = struct.unpack_from("<9f", data, base)
    struct.pack_into("<9f", data, base, *[1000 * v for v in xyz])
open(sys.argv[2], "wb").write(data)
PY
"$auger" mesh --out "$dir/c" --set "auger.stl_file=\"$dir/mm.stl\"" --set auger.stl_scale=0.001 --json > "$dir/c.json"
python3 - "$dir/a/summary.json" "$dir/c.json" <<'PY'
import json, sys
a, c = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert c["watertight"] is True and c["triangles"] == a["triangles"], c
assert abs(c["volume_m3"] - a["volume_m3"]) < 1e-6 * a["volume_m3"], (a, c)
assert c["pitch_m"] is None
PY
echo "mesh: ok"
