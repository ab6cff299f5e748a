#!/usr/bin/env bash
# auger run: the impact scenario writes the CLI.md summary keys; a bad scenario.kind exits 2.
set -euo pipefail
auger=$1
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$auger" run --set 'scenario.kind="impact"' --quiet --json --out "$out/impact" > "$out/stdout.json"
python3 - "$out/stdout.json" "$out/impact/summary.json" <<'PY'
import json, sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
assert a == b, "stdout and summary.json differ"
for k in ("scenario", "particles", "steps", "wall_s", "particle_steps_per_s", "contact_time_s", "restitution", "max_force_n"):
    assert k in a, k
assert a["scenario"] == "impact" and a["max_force_n"] > 0
assert 0.1 < a["restitution"] < 0.3, a["restitution"]   # soil–steel e = 0.2
PY
set +e
"$auger" run --set 'scenario.kind="nonsense"' --quiet --out "$out/bad" 2> "$out/err.txt"
rc=$?
set -e
[[ $rc -eq 2 ]] || { echo "expected exit 2, got $rc"; exit 1; }
grep -q "scenario.kind" "$out/err.txt"
