#!/usr/bin/env python3
"""Time-step convergence of a drilling run over several beds: the mean torque at two steps.

usage: drill_convergence.py --coarse DIR [DIR ...] --fine DIR [DIR ...] [--bins 0.02,0.04,0.06,0.08]

Each DIR is an `auger run` drill output folder (summary.json, drill_series.csv). The coarse and
fine lists are paired by position when they have the same length (the same bed at Δt and Δt/2).
Prints, per run, the summary's mean and maximum torque and the mean torque in depth bins; then the
ensemble means with their standard errors, the relative change of the ensemble mean and its
standard error, and the per-run scatter (sd / mean) at each step. A change smaller than twice its
standard error is not distinguishable from the run-to-run scatter."""
import argparse
import csv
import json
import math
import os
import statistics as st


def load(d):
    s = json.load(open(os.path.join(d, "summary.json")))
    rows = list(csv.DictReader(open(os.path.join(d, "drill_series.csv"))))
    return s, rows


def bin_means(rows, edges):
    out = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        v = [float(r["torque_nm"]) for r in rows if lo <= float(r["depth_m"]) < hi and r["phase"] != "approach"]
        out.append(st.mean(v) if v else float("nan"))
    return out


def stats(xs):
    m = st.mean(xs)
    sd = st.stdev(xs) if len(xs) > 1 else float("nan")
    return m, sd, sd / math.sqrt(len(xs)) if len(xs) > 1 else float("nan")


ap = argparse.ArgumentParser()
ap.add_argument("--coarse", nargs="+", required=True)
ap.add_argument("--fine", nargs="+", required=True)
ap.add_argument("--bins", default="0.02,0.04,0.06,0.08")
a = ap.parse_args()
edges = [float(x) for x in a.bins.split(",")]
bin_names = [f"{1e3 * lo:.0f}-{1e3 * hi:.0f} mm" for lo, hi in zip(edges[:-1], edges[1:])]
print("step,run,time_step_s,mean_torque_nm,max_torque_nm," + ",".join(bin_names))
means = {}
for label, dirs in (("coarse", a.coarse), ("fine", a.fine)):
    means[label] = []
    for d in dirs:
        s, rows = load(d)
        means[label].append(s["mean_torque_nm"])
        b = bin_means(rows, edges)
        print(f"{label},{d},{s['time_step_s']:.4g},{s['mean_torque_nm']:.3f},{s['max_torque_nm']:.3f},"
              + ",".join(f"{x:.2f}" for x in b))
mc, sdc, sec = stats(means["coarse"])
mf, sdf, sef = stats(means["fine"])
change = mf / mc - 1
se_change = math.hypot(sec / mc, sef / mf) * (1 + change)
print(f"\nensemble mean torque: coarse {mc:.3f} ± {sec:.3f} N·m (n = {len(means['coarse'])}, "
      f"per-run sd {100 * sdc / mc:.1f} %), fine {mf:.3f} ± {sef:.3f} N·m (n = {len(means['fine'])}, "
      f"per-run sd {100 * sdf / mf:.1f} %)")
print(f"change of the ensemble mean: {100 * change:+.1f} % ± {100 * se_change:.1f} % (standard error)")
if len(a.coarse) == len(a.fine) and len(a.coarse) > 1:
    d = [f / c - 1 for c, f in zip(means["coarse"], means["fine"])]
    md, sdd, sed = stats(d)
    print(f"paired (same bed): mean change {100 * md:+.1f} % ± {100 * sed:.1f} %, per-bed sd {100 * sdd:.1f} %")
