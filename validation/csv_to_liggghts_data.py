#!/usr/bin/env python3
"""Write an x,y,z,radius bed CSV (drill.bed_csv) as a LIGGGHTS 3.8 data file for atom_style granular
(atom type 1, density 1570 kg/m³, at rest), so that drill_bed.liggghts can start from the bed's
positions alone (-var fromdata 1 -var data FILE) when a law's contact history cannot be read from
the settle's restart (LIGGGHTS refuses a restart written with another rolling model).

Usage: validation/csv_to_liggghts_data.py BED.csv BED.data
Python 3 standard library only; written atomically.
"""
import csv
import os
import sys

DENSITY_KG_M3 = 1570.0
BOX_M = ((-0.105, 0.105), (-0.105, 0.105), (-0.002, 0.42))   # settle_bed.liggghts's domain


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        with open(argv[1]) as f:
            rows = [(float(r["x"]), float(r["y"]), float(r["z"]), float(r["radius"])) for r in csv.DictReader(f)]
    except (OSError, KeyError, ValueError) as e:
        print(f"error: {argv[1]}: {e} (expected an x,y,z,radius CSV)", file=sys.stderr)
        return 2
    tmp = argv[2] + ".tmp"
    with open(tmp, "w") as f:
        f.write(f"LIGGGHTS data file from {os.path.basename(argv[1])}\n\n{len(rows)} atoms\n2 atom types\n\n")
        for (lo, hi), name in zip(BOX_M, "xyz"):
            f.write(f"{lo} {hi} {name}lo {name}hi\n")
        f.write("\nAtoms\n\n")
        for k, (x, y, z, r) in enumerate(rows, start=1):
            f.write(f"{k} 1 {2 * r:.9g} {DENSITY_KG_M3} {x:.9g} {y:.9g} {z:.9g}\n")
    os.replace(tmp, argv[2])
    print(f"{argv[2]}: {len(rows)} spheres")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
