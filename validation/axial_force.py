#!/usr/bin/env python3
"""Axial force (Fz, positive resists the feed) per 10 mm depth bin and in the dwell, for several
identical-case runs of either code side by side (issue 14 point 3: why `sds` reads more Fz).

Usage: validation/axial_force.py LABEL=RUN [LABEL=RUN]...
RUN is our `auger run` folder (drill_series.csv, summary.json) or a LIGGGHTS series CSV
(data/liggghts-drill/ts_*_0p002.csv, validation/peer/ts_*_0p002.csv). Bins at the same
absolute tip height as validation/seed_scatter.py. Python 3 standard library only.
"""
import csv
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from seed_scatter import BINS, binned, liggghts_blocks, ours_blocks, SURFACE_Z_M  # noqa: E402


def dwell_fz(run):
    if os.path.isdir(run):
        with open(os.path.join(run, "drill_series.csv")) as f:
            v = [(float(r["auger_fy_n"]), float(r["torque_nm"])) for r in csv.DictReader(f) if r["phase"] == "dwell"]
    else:
        with open(run) as f:
            v = [(float(r["Fz_N"]), float(r["torque_Nm"])) for r in csv.DictReader(f) if r["phase"] == "dwell"]
    return statistics.mean(x[0] for x in v), statistics.mean(x[1] for x in v)


def main(argv):
    runs = [a.split("=", 1) for a in argv[1:]]
    if not runs or any(len(r) != 2 for r in runs):
        print(__doc__, file=sys.stderr)
        return 2
    head = " | ".join(f"{1e3 * lo:.0f}–{1e3 * hi:.0f}" for lo, hi in BINS)
    print(f"| run | Fz (N) {head} | mean | dwell Fz (N) | dwell torque (N·m) |")
    print("|---|" + "---|" * (len(BINS) + 3))
    try:
        for label, run in runs:
            blocks = ours_blocks(run) if os.path.isdir(run) else liggghts_blocks(run)
            fz = [b[1] for b in binned(blocks)]
            dfz, dm = dwell_fz(run)
            print(f"| {label} | " + " | ".join(f"{x:.2f}" for x in fz) + f" | {statistics.mean(fz):.2f} | {dfz:.2f} | {dm:.4f} |")
    except (OSError, KeyError, ValueError, statistics.StatisticsError) as e:
        print(f"axial_force.py: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
