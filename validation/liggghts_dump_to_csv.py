#!/usr/bin/env python3
"""Turn the last frame of a LIGGGHTS `dump custom ... id type x y z radius ...` file into the
x,y,z,radius CSV (m) that `drill.bed_csv` reads.

Usage: validation/liggghts_dump_to_csv.py BED.dump BED.csv
Python 3 standard library only; the CSV is written to a temporary file and renamed (atomic).
"""
import os
import sys


def last_frame(path):
    with open(path) as f:
        lines = f.read().split("\n")
    starts = [k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS")]
    if not starts:
        raise ValueError(f"{path}: no 'ITEM: ATOMS' section (expected a LIGGGHTS dump custom file)")
    k = starts[-1]
    cols = lines[k].split()[2:]
    for need in ("x", "y", "z", "radius"):
        if need not in cols:
            raise ValueError(f"{path}: the dump has no column '{need}' (columns: {' '.join(cols)})")
    # the frame's header: ITEM: NUMBER OF ATOMS, its count, then 4 lines of box bounds
    n = int(lines[k - 5]) if k >= 6 and lines[k - 6].startswith("ITEM: NUMBER OF ATOMS") else None
    rows = []
    for l in lines[k + 1:]:
        if not l.strip() or l.startswith("ITEM:"):
            break
        v = l.split()
        rows.append([v[cols.index(c)] for c in ("x", "y", "z", "radius")])
    if n is not None and n != len(rows):
        raise ValueError(f"{path}: the frame announces {n} atoms but holds {len(rows)}")
    return rows


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        rows = last_frame(argv[1])
    except (OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    tmp = argv[2] + ".tmp"
    with open(tmp, "w") as f:
        f.write("x,y,z,radius\n")
        for r in rows:
            f.write(",".join(r) + "\n")
    os.replace(tmp, argv[2])
    print(f"{argv[2]}: {len(rows)} spheres")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
