#!/usr/bin/env python3
"""Turn a drill_bed.liggghts block file (ts_<tag>.txt: step, Fx Fy Fz, Mx My Mz, z of the lowest
point, each the mean over a 0.002 s block) into the CSV of data/liggghts-drill/ts_*_0p002.csv and
print the 10 mm depth bins of the feed phase (the method of torque_vs_depth.csv).

Usage: validation/liggghts_series.py ts_TAG.txt OUT.csv [--zsurf 0.150] [--dt 1e-4] [--start-step 20000]
       [--gap 0.010] [--vfeed 0.05] [--depth 0.080]

Phases: approach while the lowest point is above the surface, feed until the end of the feed run
((gap + depth)/vfeed), dwell after. Torque = Mz (positive resists the clockwise rotation).
Python 3 standard library only; OUT.csv is written atomically.
"""
import os
import sys

COLUMNS = "t_end_s,t_mid_s,phase,depth_m,Fx_N,Fy_N,Fz_N,Mx_Nm,My_Nm,Mz_Nm,torque_Nm"


def options(args, defaults):
    out = dict(defaults)
    rest = []
    k = 0
    while k < len(args):
        a = args[k]
        if a.startswith("--") and a[2:].replace("-", "_") in out:
            if k + 1 >= len(args):
                raise ValueError(f"{a} needs a value")
            out[a[2:].replace("-", "_")] = float(args[k + 1])
            k += 2
        else:
            rest.append(a)
            k += 1
    return out, rest


def read_blocks(path, o):
    """Rows (t_end, t_mid, phase, depth, Fx, Fy, Fz, Mx, My, Mz) of a LIGGGHTS ave/time file."""
    rows = []
    t_feed_end = (o["gap"] + o["depth"]) / o["vfeed"]
    with open(path) as f:
        lines = [l.split() for l in f if l.strip() and not l.startswith("#")]
    if not lines:
        raise ValueError(f"{path}: no blocks (expected a drill_bed.liggghts ts_<tag>.txt)")
    block_steps = None
    for k, v in enumerate(lines):
        if len(v) != 8:
            raise ValueError(f"{path}: line {k + 3} has {len(v)} values, expected 8 (step, 6 loads, z)")
        step = int(v[0])
        if block_steps is None:
            block_steps = step - int(o["start_step"])
        t_end = (step - o["start_step"]) * o["dt"]
        t_mid = t_end - 0.5 * (block_steps - 1) * o["dt"]
        depth = o["zsurf"] - float(v[7])
        phase = "approach" if depth < 0 else ("feed" if t_end <= t_feed_end + 1e-9 else "dwell")
        rows.append([t_end, t_mid, phase, depth] + [float(x) for x in v[1:7]])
    return rows


def depth_bins(rows, width=0.010, n=8):
    """Mean torque and Fz of the feed blocks in each depth bin [k w, (k+1) w)."""
    out = []
    for k in range(n):
        sel = [r for r in rows if r[2] == "feed" and k * width <= r[3] < (k + 1) * width]
        if sel:
            out.append((k * width, (k + 1) * width, sum(r[9] for r in sel) / len(sel), sum(r[6] for r in sel) / len(sel)))
    return out


def main(argv):
    try:
        o, rest = options(argv[1:], {"zsurf": 0.150, "dt": 1e-4, "start_step": 20000, "gap": 0.010, "vfeed": 0.05,
                                     "depth": 0.080})
        if len(rest) != 2:
            print(__doc__, file=sys.stderr)
            return 2
        rows = read_blocks(rest[0], o)
    except (OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    tmp = rest[1] + ".tmp"
    with open(tmp, "w") as f:
        f.write(COLUMNS + "\n")
        for r in rows:
            f.write(",".join([f"{r[0]:.6g}", f"{r[1]:.6g}", r[2], f"{r[3]:.6g}"] + [f"{x:.6g}" for x in r[4:]] + [f"{r[9]:.6g}"]) + "\n")
    os.replace(tmp, rest[1])
    print("depth_from_m,depth_to_m,torque_Nm,Fz_N")
    for lo, hi, t, fz in depth_bins(rows):
        print(f"{lo:.3f},{hi:.3f},{t:.5g},{fz:.5g}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
