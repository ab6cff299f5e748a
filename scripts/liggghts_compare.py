#!/usr/bin/env python3
"""Compare an `auger run examples/liggghts_drill.toml` result with the LIGGGHTS identical case.

Usage: scripts/liggghts_compare.py RUN_DIR [--run nc100|nc400|nc400dt] [--ref data/liggghts-drill]

Bins our drilling torque (drill_series.csv, feed phase "cutting") in the 10 mm depth bins of
data/liggghts-drill/torque_vs_depth.csv at the same absolute tip height z (LIGGGHTS depth is
0.150 m − z; ours is measured from our own surface, summary.json surface_z_m, so z = surface − depth),
and prints per bin our torque, LIGGGHTS's, their ratio, the mean ratio over the bins, and our
mean torque over depth ≥ 40 mm (LIGGGHTS results.csv mean_torque_nm) and in the dwell.
Python 3 standard library only.
"""
import argparse
import csv
import json
import os
import sys

LIGGGHTS_SURFACE_Z_M = 0.150


def main(argv):
    ap = argparse.ArgumentParser(description="Our drilling run against the LIGGGHTS identical case.")
    ap.add_argument("run_dir", help="an `auger run examples/liggghts_drill.toml` output folder")
    ap.add_argument("--run", default="nc100", help="LIGGGHTS run: nc100, nc400 or nc400dt")
    ap.add_argument("--ref", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data",
                                                  "liggghts-drill"), help="reference folder")
    a = ap.parse_args(argv[1:])
    out, run, ref = a.run_dir, a.run, a.ref
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    surface = float(summary["surface_z_m"])
    rows = []
    with open(os.path.join(out, "drill_series.csv")) as f:
        for r in csv.DictReader(f):
            rows.append((float(r["t_s"]), float(r["depth_m"]), float(r["torque_nm"]), float(r["auger_fy_n"]), r["phase"]))
    bins = []
    with open(os.path.join(ref, "torque_vs_depth.csv")) as f:
        for r in csv.DictReader(f):
            bins.append((float(r["depth_from_m"]), float(r["depth_to_m"]), float(r["torque_Nm_" + run]),
                         float(r["Fz_N_" + run])))
    print(f"run {out} against LIGGGHTS {run}; our surface z = {surface:.4f} m, LIGGGHTS {LIGGGHTS_SURFACE_Z_M} m")
    print("depth bin (LIGGGHTS, mm) | ours N·m | LIGGGHTS N·m | ratio | ours Fz N | LIGGGHTS Fz N")
    ratios = []
    for lo, hi, t_ref, fz_ref in bins:
        # tip height z of the bin: LIGGGHTS depth d ↔ z = 0.150 − d ↔ our depth = surface − z
        d_lo = surface - (LIGGGHTS_SURFACE_Z_M - lo)
        d_hi = surface - (LIGGGHTS_SURFACE_Z_M - hi)
        sel = [(t, fy) for (_, d, t, fy, ph) in rows if ph == "cutting" and d_lo <= d < d_hi]
        if not sel:
            print(f"{lo*1e3:4.0f}-{hi*1e3:3.0f} | no samples")
            continue
        t = sum(s[0] for s in sel) / len(sel)
        fy = sum(s[1] for s in sel) / len(sel)
        ratio = t / t_ref
        ratios.append(ratio)
        print(f"{lo*1e3:4.0f}-{hi*1e3:3.0f} | {t:8.4f} | {t_ref:12.4f} | {ratio:5.2f} | {fy:9.3f} | {fz_ref:8.3f}")
    if ratios:
        print(f"mean per-bin ratio {sum(ratios)/len(ratios):.3f} (min {min(ratios):.2f}, max {max(ratios):.2f}, {len(ratios)} bins)")
    deep = [t for (_, d, t, _, ph) in rows if ph == "cutting" and surface - d <= LIGGGHTS_SURFACE_Z_M - 0.040]
    dwell = [t for (_, d, t, _, ph) in rows if ph == "dwell"]
    if deep:
        print(f"mean torque, LIGGGHTS depth >= 40 mm: {sum(deep)/len(deep):.4f} N·m")
    if dwell:
        print(f"mean dwell torque: {sum(dwell)/len(dwell):.4f} N·m")
    print(f"summary mean_torque_nm {summary.get('mean_torque_nm')}, wall_s {summary.get('wall_s')}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
