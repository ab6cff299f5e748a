#!/usr/bin/env python3
"""The cohesive column's table: per surface energy, each code's mean and seed scatter of the
settled state, from the CSV that run.sh prints (validation/jkr-column/README.md)."""
import argparse
import csv
import statistics
import sys
from collections import defaultdict

QUANTITIES = ("z_cm_m", "elevated_fraction", "height_m")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("csv", help="run.sh's output")
    args = ap.parse_args()
    groups = defaultdict(list)
    with open(args.csv) as f:
        for row in csv.DictReader(f):
            groups[(float(row["gamma_j_m2"]), f"{row['code']}/{row['break']}")].append(row)
    if not groups:
        print(f"compare.py: {args.csv}: no runs", file=sys.stderr)
        return 2
    codes = ["auger/lammps", "auger/edem", "lammps/lammps"]
    head = ["gamma_j_m2"] + [f"{c} {q}" for q in QUANTITIES for c in codes] + [f"{q} auger−LAMMPS in sd" for q in QUANTITIES]
    print(",".join(head))
    for gamma in sorted({g for g, _ in groups}):
        cells = [f"{gamma:g}"]
        stats = {}
        for q in QUANTITIES:
            for c in codes:
                vals = [float(r[q]) for r in groups.get((gamma, c), [])]
                if not vals:
                    cells.append("-")
                    continue
                m = statistics.mean(vals)
                s = statistics.stdev(vals) if len(vals) > 1 else 0.0
                stats[(q, c)] = (m, s, len(vals))
                cells.append(f"{m:.4g} ± {s:.2g}")
        for q in QUANTITIES:
            a, b = stats.get((q, "auger/lammps")), stats.get((q, "lammps/lammps"))
            if not a or not b:
                cells.append("-")
                continue
            # difference of the means in units of the pooled seed scatter of one run
            pooled = ((a[1] ** 2 + b[1] ** 2) / 2) ** 0.5
            cells.append(f"{(a[0] - b[0]) / pooled:+.2f}" if pooled > 0 else ("0" if a[0] == b[0] else "inf"))
        print(",".join(cells))
    return 0


if __name__ == "__main__":
    sys.exit(main())
