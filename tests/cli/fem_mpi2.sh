#!/usr/bin/env bash
# `auger fem` on 2 MPI ranks gives the 1-rank result (small blade mesh), prints only one JSON
# object, and writes one summary, the .pvd/.pvtu/.vtu and the stress/safety maps into one folder.
set -euo pipefail
AUGER=$1
command -v mpirun >/dev/null || { echo "mpirun not found"; exit 1; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
small=(--set fem.cells_per_turn=16 --set fem.cells_radial=3 --set auger.turns=1.5)
"$AUGER" fem "${small[@]}" --out "$tmp/one" --json > "$tmp/one.json"
mpirun -np 2 "$AUGER" fem "${small[@]}" --out "$tmp/two" --json > "$tmp/two.json"
python3 - "$tmp" <<'PY'
import json, sys, os
tmp = sys.argv[1]
one = json.load(open(f"{tmp}/one.json"))
two = json.load(open(f"{tmp}/two.json"))  # fails if both ranks printed
assert one["ranks"] == 1 and two["ranks"] == 2, (one["ranks"], two["ranks"])
assert one["dofs"] == two["dofs"], (one["dofs"], two["dofs"])
for key in ("max_von_mises_pa", "max_displacement_m", "safety_factor"):
    a, b = one[key], two[key]
    assert a > 0 and abs(a - b) <= 1e-6 * abs(a), (key, a, b)
# Weld reactions are sums over cells of both ranks (a DoF-owner sum would lose interface cells).
for a, b in zip(one["clamp_force_n"], two["clamp_force_n"]):
    assert abs(a - b) <= 1e-6 * max(abs(x) for x in one["clamp_force_n"]), (one["clamp_force_n"], two["clamp_force_n"])
s = json.load(open(f"{tmp}/two/summary.json"))
assert s["ranks"] == 2
files = sorted(os.listdir(f"{tmp}/two"))
assert "blade.pvd" in files and any(f.endswith(".pvtu") for f in files) and any(f.endswith(".vtu") for f in files), files
assert not any(f.startswith(".") for f in files), files  # no temporary left behind
# Maps: written once (by rank 0), their peak is the reported maximum, at the reported point.
assert "stress_map.svg" in files and "safety_map.svg" in files, files
for run in (one, two):
    m = run["maps"]
    assert abs(m["stress"]["value"] - run["max_von_mises_pa"]) <= 1e-9 * run["max_von_mises_pa"], m["stress"]
    assert abs(m["safety"]["value"] - run["safety_factor"]) <= 1e-9 * run["safety_factor"], m["safety"]
    assert m["stress"]["at_m"] == run["max_von_mises_at_m"], (m["stress"]["at_m"], run["max_von_mises_at_m"])
    assert abs(run["max_von_mises_at_helix"]["r_m"] - m["stress"]["r_m"]) < 1e-12
svg = open(f"{tmp}/two/stress_map.svg").read()
assert svg.count('id="peak"') == 1 and "max " in svg and "MPa" in svg
print("fem 1 vs 2 ranks:", {k: (one[k], two[k]) for k in ("dofs", "max_von_mises_pa", "max_displacement_m")})
PY
