#!/usr/bin/env python3
"""Seed scatter of the identical drilling case: several beds, each drilled in LIGGGHTS and in ours.

Usage: validation/seed_scatter.py LABEL=OUR_RUN_DIR:LIGGGHTS_TS_CSV [LABEL=...]...

OUR_RUN_DIR is an `auger run examples/liggghts_drill.toml --set drill.bed_csv=...` result,
LIGGGHTS_TS_CSV the 0.002 s block series of the same bed in LIGGGHTS (data/liggghts-drill/
ts_nc100_0p002.csv for the reference bed; validation/peer/ts_<bed>_<rpm>_0p002.csv, written by
validation/liggghts_series.py, for the others). Both are binned in the 10 mm depth bins of
torque_vs_depth.csv at the same absolute tip height (LIGGGHTS depth = 0.150 m − z, every bed is
trimmed at z = 0.150 m; ours from its own surface_z_m, as scripts/liggghts_compare.py).
Prints per bed the per-bin torque ratio ours/LIGGGHTS, its mean, the mean torque and axial force
over depth ≥ 40 mm of each code, then the bed-to-bed mean and standard deviation of each.
Python 3 standard library only.
"""
import csv
import json
import os
import statistics
import sys

SURFACE_Z_M = 0.150
BINS = [(0.01 * k, 0.01 * (k + 1)) for k in range(8)]
DEEP_M = 0.040


def ours_blocks(run_dir):
    """(LIGGGHTS-frame depth, torque, axial force) of our feed-phase samples."""
    with open(os.path.join(run_dir, "summary.json")) as f:
        surface = float(json.load(f)["surface_z_m"])
    out = []
    with open(os.path.join(run_dir, "drill_series.csv")) as f:
        for r in csv.DictReader(f):
            if r["phase"] == "cutting":
                z = surface - float(r["depth_m"])       # absolute tip height
                out.append((SURFACE_Z_M - z, float(r["torque_nm"]), float(r["auger_fy_n"])))
    return out


def liggghts_blocks(ts_csv):
    out = []
    with open(ts_csv) as f:
        for r in csv.DictReader(f):
            if r["phase"] == "feed":
                out.append((float(r["depth_m"]), float(r["torque_Nm"]), float(r["Fz_N"])))
    return out


def binned(blocks):
    res = []
    for lo, hi in BINS:
        sel = [b for b in blocks if lo <= b[0] < hi]
        res.append((statistics.mean(b[1] for b in sel), statistics.mean(b[2] for b in sel)) if sel else (float("nan"),) * 2)
    return res


def deep_means(blocks):
    sel = [b for b in blocks if b[0] >= DEEP_M]
    return statistics.mean(b[1] for b in sel), statistics.mean(b[2] for b in sel)


def mean_sd(v):
    return f"{statistics.mean(v):.4f} ± {statistics.stdev(v):.4f}" if len(v) > 1 else f"{v[0]:.4f}"


def main(argv):
    beds = []
    for a in argv[1:]:
        if "=" not in a or ":" not in a.split("=", 1)[1]:
            print(__doc__, file=sys.stderr)
            return 2
        label, rest = a.split("=", 1)
        run_dir, ts = rest.rsplit(":", 1)
        beds.append((label, run_dir, ts))
    if not beds:
        print(__doc__, file=sys.stderr)
        return 2
    rows = []
    try:
        for label, run_dir, ts in beds:
            o, l = ours_blocks(run_dir), liggghts_blocks(ts)
            ratios = [a[0] / b[0] for a, b in zip(binned(o), binned(l))]
            fz_ratios = [a[1] / b[1] for a, b in zip(binned(o), binned(l))]
            rows.append((label, ratios, fz_ratios, deep_means(o), deep_means(l)))
    except (OSError, KeyError, ValueError, statistics.StatisticsError) as e:
        print(f"seed_scatter.py: {e}", file=sys.stderr)
        return 2
    head = " | ".join(f"{1e3 * lo:.0f}–{1e3 * hi:.0f}" for lo, hi in BINS)
    print(f"| bed | {head} | mean ratio | Fz mean ratio | ours M ≥ 40 mm (N·m) | LIGGGHTS M ≥ 40 mm | ours Fz ≥ 40 mm (N) | LIGGGHTS Fz ≥ 40 mm |")
    print("|---|" + "---|" * (len(BINS) + 6))
    for label, ratios, fz, od, ld in rows:
        print(f"| {label} | " + " | ".join(f"{r:.2f}" for r in ratios) +
              f" | {statistics.mean(ratios):.3f} | {statistics.mean(fz):.2f} | {od[0]:.4f} | {ld[0]:.4f} | {od[1]:.2f} | {ld[1]:.2f} |")
    if len(rows) > 1:
        print()
        print("bed to bed (mean ± standard deviation over", len(rows), "beds):")
        print(f"  mean per-bin torque ratio ours/LIGGGHTS: {mean_sd([statistics.mean(r[1]) for r in rows])}")
        print(f"  mean per-bin Fz ratio ours/LIGGGHTS:     {mean_sd([statistics.mean(r[2]) for r in rows])}")
        for name, k, j in (("torque ≥ 40 mm, ours", 3, 0), ("torque ≥ 40 mm, LIGGGHTS", 4, 0),
                           ("Fz ≥ 40 mm, ours", 3, 1), ("Fz ≥ 40 mm, LIGGGHTS", 4, 1)):
            v = [r[k][j] for r in rows]
            cv = statistics.stdev(v) / statistics.mean(v) if len(v) > 1 else 0.0
            print(f"  {name:26s} {mean_sd(v)}  (cv {100 * cv:.1f} %)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
