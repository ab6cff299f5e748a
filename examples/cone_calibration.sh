#!/usr/bin/env bash
# Strength scaling study of the DEM soil on the virtual cone penetrometer (dem/CONE.md, "Strength
# calibration"): the paper's soil, a piston-compacted bed, and two stronger soils with the surface
# energy γ and the shear modulus G raised together (constant γ/G keeps the JKR contact radius
# a0/R* of the paper's soil), all on the same Ø60 mm bed of 2.5 mm single spheres (seed 1), pushed
# 25 mm at 0.1 m/s. Writes $OUT/table.csv (mean cone index over base depths DMIN..DMAX, time step,
# solid fraction, wall time) and $OUT/cone_index_vs_table1.svg (profiles beside Table 1, log axis).
# Environment: AUGER (binary), OUT (folder), ONLY (case names to run; empty: all), TABLE1 (csv).
# A case whose summary.json exists is not run again. Cost here (one thread, loaded 2-core machine):
# s0/s1 4-6 min, s0 at half speed 5 min, s4 7 min, s5 ~15 min.
set -euo pipefail
AUGER=${AUGER:-build/bin/auger}
OUT=${OUT:-results/cone-calib}
ONLY=${ONLY:-}
DMIN=${DMIN:-0.0}
DMAX=${DMAX:-0.015}  # the range all cases reach (s5 stops at 15 mm)
TABLE1=${TABLE1:-data/seed-paper/table01_cone_index.csv}
mkdir -p "$OUT"
BED=(--set cone.bin_diameter_m=0.06 --set cone.bin_height_m=0.12 --set soil.radius_m=0.0025
     --set 'soil.clump_weights=[1.0,0.0,0.0,0.0]' --set soil.bed_depth_m=0.07 --set cone.depth_m=0.025
     --set cone.speed_m_s=0.1 --set cone.start_clearance_m=0.015 --set cone.settle_s=0.3
     --set cone.shaft_length_m=0.06 --set "cone.reference_csv=\"$TABLE1\"")
run_case() {  # name, then --set overrides
  local name=$1
  shift
  if [ -n "$ONLY" ] && [[ " $ONLY " != *" $name "* ]]; then return 0; fi
  if [ -f "$OUT/$name/summary.json" ]; then return 0; fi
  "$AUGER" run examples/cone.toml "${BED[@]}" "$@" --threads 1 --quiet --out "$OUT/$name" \
    > "$OUT/$name.log" 2>&1 || echo "case $name failed (see $OUT/$name.log)"
}
G=pairs.soil_soil.surface_energy_j_m2
S=materials.soil.shear_modulus_pa
run_case s0_paper
run_case s0_paper_v0.05 --set cone.speed_m_s=0.05  # the speed check of the scale study
# The compacted surface is ~11 mm lower: the push stops at 20 mm (the tip stays above the floor).
run_case s1_paper_p20k --set cone.compaction_pressure_pa=20000 --set cone.depth_m=0.02
run_case s4_g50_G10 --set $G=50 --set $S=1e7
# γ = 200 J/m² at 34 MPa: 14 μs steps; pushed only 15 mm to keep it under 15 min here.
run_case s5_g200_G34 --set $G=200 --set $S=3.42e7 --set cone.depth_m=0.015
# The strength-calibration bracket around the extrapolated Table 1 level (same constant γ/G):
# Δt 4.5 μs and 2.8 μs; each ~15-30 min of one core here.
run_case s6_g2000_G342 --set $G=2000 --set $S=3.42e8 --set cone.depth_m=0.015
run_case s7_g5000_G855 --set $G=5000 --set $S=8.55e8 --set cone.depth_m=0.015
# The calibrated set at half the time step (the drilling torque is not converged at 25 % T_R:
# dem/DRILL.md): is the cone index?
run_case s6_g2000_G342_dt0.125 --set $G=2000 --set $S=3.42e8 --set cone.depth_m=0.015 --set dem.time_step_fraction=0.125
run_case s6_g2000_G342_dt0.0625 --set $G=2000 --set $S=3.42e8 --set cone.depth_m=0.015 --set dem.time_step_fraction=0.0625
python3 - "$OUT" "$DMIN" "$DMAX" "$TABLE1" <<'PY'
import csv, json, math, os, sys
out, dmin, dmax, table = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
runs = []
for name in sorted(os.listdir(out)):
    f = os.path.join(out, name, "summary.json")
    if os.path.exists(f):
        runs.append((name, json.load(open(f))))
with open(os.path.join(out, "table.csv.tmp"), "w") as t:
    t.write("case,spheres,time_step_s,steps,solid_fraction,mean_cone_index_kpa,max_cone_index_kpa,wall_s\n")
    for n, s in runs:
        q = [p["cone_index_kpa"] for p in s["cone_index_profile"] if dmin <= p["depth_m"] <= dmax]
        m = sum(q) / len(q) if q else float("nan")
        t.write(f"{n},{s['spheres']},{s['time_step_s']:.4g},{s['steps']},{s.get('solid_fraction', float('nan')):.3f},"
                f"{m:.4g},{s['max_cone_index_kpa']:.4g},{s['wall_s']:.0f}\n")
os.replace(os.path.join(out, "table.csv.tmp"), os.path.join(out, "table.csv"))
print(open(os.path.join(out, "table.csv")).read())
# Plot: Table 1 mean with its min-max band, and each run's profile (base depth ≥ -0.5 cm).
W, H, L, R, T, B = 760, 480, 70, 210, 40, 50
xmax, ylo, yhi = 45.0, 0.1, 3000.0
X = lambda d: L + (W - L - R) * d / xmax
Y = lambda q: T + (H - T - B) * (1 - (math.log10(max(q, ylo)) - math.log10(ylo)) / (math.log10(yhi) - math.log10(ylo)))
s = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
     f'<rect width="{W}" height="{H}" fill="white"/>',
     f'<text x="{L}" y="22" font-size="14">Cone index against depth: DEM (Ø60 mm bed) beside Table 1 (field)</text>']
for e in range(-1, 4):
    for k in (1, 2, 5):
        q = k * 10 ** e
        if ylo <= q <= yhi:
            s.append(f'<line x1="{L}" x2="{W-R}" y1="{Y(q):.1f}" y2="{Y(q):.1f}" stroke="#ddd"/>')
            if k == 1:
                s.append(f'<text x="{L-8}" y="{Y(q)+4:.1f}" text-anchor="end">{q:g}</text>')
for d in range(0, 46, 5):
    s.append(f'<text x="{X(d):.1f}" y="{H-B+16}" text-anchor="middle">{d}</text>')
s.append(f'<rect x="{L}" y="{T}" width="{W-L-R}" height="{H-T-B}" fill="none" stroke="black"/>')
s.append(f'<text x="{(W-R+L)/2}" y="{H-12}" text-anchor="middle">depth of the cone base (cm)</text>')
s.append(f'<text x="16" y="{H/2}" transform="rotate(-90 16 {H/2})" text-anchor="middle">cone index (kPa, log scale)</text>')
rows = list(csv.DictReader(open(table)))
depth = [float(r["depth_cm"]) for r in rows]
vals = [[float(v) for k, v in r.items() if k != "depth_cm"] for r in rows]
band = [(X(d), Y(max(v))) for d, v in zip(depth, vals)] + [(X(d), Y(min(v))) for d, v in reversed(list(zip(depth, vals)))]
s.append('<polygon points="' + " ".join(f"{x:.1f},{y:.1f}" for x, y in band) + '" fill="#bbb" fill-opacity="0.5"/>')
mean = [sum(v) / len(v) for v in vals]
s.append('<polyline points="' + " ".join(f"{X(d):.1f},{Y(q):.1f}" for d, q in zip(depth, mean)) + '" fill="none" stroke="black" stroke-width="2"/>')
legend = [("Table 1 (mean; band: min-max)", "black")]
colors = ["#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#7f7f7f", "#bcbd22"]
for k, (n, r) in enumerate(runs):
    pts = [(p["depth_m"] * 100, p["cone_index_kpa"]) for p in r["cone_index_profile"] if p["depth_m"] >= -0.005 and p["cone_index_kpa"] > 0]
    c = colors[k % len(colors)]
    s.append('<polyline points="' + " ".join(f"{X(x):.1f},{Y(y):.1f}" for x, y in pts) + f'" fill="none" stroke="{c}" stroke-width="2"/>')
    legend.append((n, c))
for k, (label, c) in enumerate(legend):
    y = T + 14 + 28 * k
    s.append(f'<line x1="{W-R+10}" x2="{W-R+30}" y1="{y}" y2="{y}" stroke="{c}" stroke-width="2"/>')
    s.append(f'<text x="{W-R+34}" y="{y+4}" font-size="10">{label}</text>')
s.append("</svg>")
svg = os.path.join(out, "cone_index_vs_table1.svg")
open(svg + ".tmp", "w").write("\n".join(s) + "\n")
os.replace(svg + ".tmp", svg)
print("plot:", svg)
PY
