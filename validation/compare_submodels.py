#!/usr/bin/env python3
"""Compare the sub-model cases of validation/run_submodels.sh: our driver's CSV against LIGGGHTS's
dumps and prints in the same folder, one number per piece (dem/VALIDATION.md "Sub-model
cross-checks"). Prints a Markdown table, and with --json FILE also writes the numbers.

Usage: validation/compare_submodels.py OUT [--seeds "1 2 3 4"] [--json FILE]
Python 3 standard library only.
"""
import argparse
import csv
import json
import math
import os
import statistics
import sys

MU_WALL = 0.5          # soil–steel sliding friction
MU_R_WALL = 0.05       # soil–steel rolling friction
G = 9.81
RADIUS = 0.004
MASS = 1570 * 4.0 / 3.0 * math.pi * RADIUS ** 3
E_STAR_WALL = 1.0 / ((1 - 0.35 ** 2) / 2.7e6 + (1 - 0.3 ** 2) / 2.06e11)


def hertz_n(overlap):
    return 4.0 / 3.0 * E_STAR_WALL * math.sqrt(RADIUS) * overlap ** 1.5


def ours(path):
    with open(path) as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def printed(path):
    """A LIGGGHTS `fix print` file: a '# title' line of names, then rows."""
    with open(path) as f:
        lines = [l.split() for l in f if l.strip()]
    names = lines[0][1:] if lines[0][0] == "#" else lines[0]
    return [dict(zip(names, map(float, l))) for l in lines[1:] if l[0] != "#"]


def dump_frames(path):
    """Frames (step, [atom dicts]) of a LIGGGHTS dump custom file."""
    with open(path) as f:
        lines = f.read().split("\n")
    frames, k = [], 0
    step = n = 0
    while k < len(lines):
        l = lines[k]
        if l.startswith("ITEM: TIMESTEP"):
            step = int(lines[k + 1])
        elif l.startswith("ITEM: NUMBER OF ATOMS"):
            n = int(lines[k + 1])
        elif l.startswith("ITEM: ATOMS"):
            cols = l.split()[2:]
            frames.append((step, [dict(zip(cols, map(float, lines[k + 1 + j].split()))) for j in range(n)]))
            k += n
        k += 1
    return frames


def lig_sphere(path):
    """The one sphere of a dump as rows with our column names."""
    rows = []
    for step, atoms in dump_frames(path)[1:]:  # frame 0 is the start
        a = atoms[0]
        r = {"t_s": step * 1e-4}
        for lk, ok in (("x", "x_m"), ("y", "y_m"), ("z", "z_m"), ("vx", "vx_m_s"), ("vy", "vy_m_s"), ("vz", "vz_m_s"),
                       ("omegax", "wx_rad_s"), ("omegay", "wy_rad_s"), ("omegaz", "wz_rad_s")):
            if lk in a:
                r[ok] = a[lk]
        rows.append(r)
    return rows


def turntable(out, law, rf):
    o = ours(os.path.join(out, f"ours_turntable_{law}.csv"))
    res = {"ours": turntable_numbers(o, o)}
    if rf:
        s = lig_sphere(os.path.join(out, f"turntable_{rf}.dump"))
        m = printed(os.path.join(out, f"turntable_{rf}_mesh.txt"))
        res["liggghts"] = turntable_numbers(s, m)
    return res


def turntable_numbers(sphere, mesh):
    ft = [(r["t_s"], math.hypot(r["fx_n"], r["fy_n"])) for r in mesh]
    slip = [f for t, f in ft if 2e-3 <= t <= 10e-3]
    t_end = next((t for t, f in ft if f < 0.5 * MU_WALL * MASS * G), float("nan"))
    last = sphere[-1]
    return {"slip_ft_over_mumg": statistics.mean(slip) / (MU_WALL * MASS * G), "slip_end_s": t_end,
            "r_end_mm": 1e3 * math.hypot(last["x_m"], last["y_m"]), "angle_end_rad": math.atan2(last["y_m"], last["x_m"]),
            "spin_end_rad_s": math.sqrt(last["wx_rad_s"] ** 2 + last["wy_rad_s"] ** 2 + last["wz_rad_s"] ** 2)}


def rolling_numbers(rows):
    t_stop = next((r["t_s"] for r in rows if r["vx_m_s"] < 1e-3), float("nan"))
    a = [r for r in rows if 0.05 <= r["t_s"] <= 0.2]
    decel = (a[0]["vx_m_s"] - a[-1]["vx_m_s"]) / (a[-1]["t_s"] - a[0]["t_s"])
    stop = next((r for r in rows if r["vx_m_s"] < 1e-3), rows[-1])
    return {"decel_over_closed_form": decel / (5.0 / 7.0 * MU_R_WALL * G), "stop_s": t_stop,
            "distance_mm": 1e3 * (stop["x_m"] - rows[0]["x_m"]), "omega_at_0.5_s": rows[-1]["wy_rad_s"]}


def crossing(out, name):
    # Our frozen sphere reaches its place after step 1 (submodel_cases.hpp add_frozen_sphere), so
    # our contact at step k is as old as LIGGGHTS's at step k - 1: compare those (the plate has
    # moved v Δt further, 5 µm sliding, 0.1 µm sticking, on a flat plate).
    o = ours(os.path.join(out, f"ours_crossing_{name}.csv"))[1:]
    l = printed(os.path.join(out, f"crossing_{name}.txt"))[:-1]
    fn = hertz_n(2e-5)
    res = {"onset_ft_over_mufn": {"ours": o[0]["fx_n"] / (MU_WALL * fn), "liggghts": l[0]["fx_n"] / (MU_WALL * fn)}}
    o, l = o[1:], l[1:]   # after the contact's first step
    for code, rows in (("ours", o), ("liggghts", l)):
        ftn = [r["fx_n"] / (MU_WALL * fn) for r in rows]
        fzn = [-r["fz_n"] / fn for r in rows]
        steps = [abs(b["fx_n"] - a["fx_n"]) / (MU_WALL * fn) for a, b in zip(rows, rows[1:])]
        res[code] = {"ft_over_mufn_min": min(ftn), "ft_over_mufn_max": max(ftn), "fn_over_hertz_min": min(fzn),
                     "fn_over_hertz_max": max(fzn), "largest_ft_step_over_mufn": max(steps)}
    # the step in which the contact moves to the next triangle (vertex at x = 0, edge at x = -y)
    x_cross = -0.006 if name.startswith("edge") else 0.0
    k = next(k for k, r in enumerate(o) if r["x_rel_m"] > x_cross)
    for code, rows in (("ours", o), ("liggghts", l)):
        before = rows[k - 1]["fx_n"] - rows[k - 2]["fx_n"]
        res[code]["ft_step_at_crossing_over_step_before"] = (rows[k]["fx_n"] - rows[k - 1]["fx_n"]) / before if before else float("nan")
    n = min(len(o), len(l))
    res["max_ft_difference_over_mufn"] = max(abs(o[k]["fx_n"] - l[k]["fx_n"]) for k in range(n)) / (MU_WALL * fn)
    return res


def corner(out, tag):
    o = ours(os.path.join(out, f"ours_corner_{tag}.csv"))   # every 10 steps: the first row is step 10
    l = printed(os.path.join(out, f"corner_{tag}.txt"))
    n = min(len(o), len(l))
    scale = max(abs(r["fx_n"]) for r in l)
    end = o[n - 1]
    closed = -(hertz_n(end["wall_overlap_m"]) + MU_WALL * hertz_n(2e-5))   # wall normal + floor friction, no damping
    return {"max_difference_over_peak": max(math.hypot(o[k]["fx_n"] - l[k]["fx_n"], o[k]["fz_n"] - l[k]["fz_n"])
                                           for k in range(n)) / scale,
            "fz_over_hertz_ours": [min(-r["fz_n"] for r in o) / hertz_n(2e-5), max(-r["fz_n"] for r in o) / hertz_n(2e-5)],
            "fz_over_hertz_liggghts": [min(-r["fz_n"] for r in l) / hertz_n(2e-5), max(-r["fz_n"] for r in l) / hertz_n(2e-5)],
            "end_fx_ours_n": end["fx_n"], "end_fx_liggghts_n": l[n - 1]["fx_n"], "end_fx_closed_form_n": closed}


def junction(out):
    """|F| / |ideal| per junction point, ideal = F_n(20 µm) along each of the two normals."""
    fn = hertz_n(2e-5)
    o = ours(os.path.join(out, "ours_junction.csv"))
    res = {"phi_rad": [], "ours": [], "liggghts": []}
    for k, r in enumerate(o):
        ideal = [-fn * (r["ns" + c] + r["nf" + c]) for c in "xyz"]
        size = math.sqrt(sum(x * x for x in ideal))
        lig = printed(os.path.join(out, f"junction_p{k}.txt"))[-1]
        res["phi_rad"].append(r["phi_rad"])
        res["ours"].append(math.sqrt(sum(r[f"f{c}_n"] ** 2 for c in "xyz")) / size)
        res["liggghts"].append(math.sqrt(sum(lig[f"f{c}_n"] ** 2 for c in "xyz")) / size)
    return res


def column_numbers(points):
    r = sorted(math.hypot(p[0], p[1]) for p in points)
    z = [p[2] for p in points]
    n = len(r)
    return {"median_r_mm": 1e3 * r[n // 2], "r90_mm": 1e3 * r[int(0.9 * n)], "z_max_mm": 1e3 * max(z),
            "mean_z_mm": 1e3 * statistics.mean(z)}


def column(out, seeds):
    res = {}
    for law, rf in (("cdt", "cdt"), ("sds", "epsd3"), ("none", "off")):
        per = {"ours": [], "liggghts": []}
        for s in seeds:
            o = ours(os.path.join(out, f"ours_column_{law}_{s}.csv"))
            per["ours"].append(column_numbers([(r["x_m"], r["y_m"], r["z_m"]) for r in o]))
            if rf:
                atoms = dump_frames(os.path.join(out, f"column_{rf}_{s}.dump"))[-1][1]
                per["liggghts"].append(column_numbers([(a["x"], a["y"], a["z"]) for a in atoms]))
        res[law] = {code: {k: [v[k] for v in vals] for k in vals[0]} for code, vals in per.items() if vals}
    return res


def mean_sd(v):
    return f"{statistics.mean(v):.1f} ± {statistics.stdev(v):.1f}" if len(v) > 1 else f"{v[0]:.1f}"


def main(argv):
    ap = argparse.ArgumentParser(description="The sub-model table from a validation/run_submodels.sh folder.")
    ap.add_argument("out", help="the folder validation/run_submodels.sh wrote")
    ap.add_argument("--seeds", default="1 2 3 4", help="column-collapse seeds, space-separated")
    ap.add_argument("--json", dest="json_path", default=None, help="also write the numbers to this file")
    a = ap.parse_args(argv[1:])
    out, seeds, json_path = a.out, a.seeds.split(), a.json_path
    try:
        res = {"turntable": {law: turntable(out, law, rf) for law, rf in (("cdt", "cdt"), ("sds", "epsd3"), ("none", "off"))},
               "rolling": {}, "crossing": {}, "corner": {}, "column": column(out, seeds)}
        for law, rf in (("cdt", "cdt"), ("sds", "epsd3"), ("none", "off")):
            res["rolling"][law] = {"ours": rolling_numbers(ours(os.path.join(out, f"ours_rolling_{law}.csv")))}
            if rf:
                res["rolling"][law]["liggghts"] = rolling_numbers(lig_sphere(os.path.join(out, f"rolling_{rf}.dump")))
        for name in ("vertex", "edge", "vertex_stick", "edge_stick"):
            res["crossing"][name] = crossing(out, name)
        for tag in ("flush", "inset"):
            res["corner"][tag] = corner(out, tag)
        res["junction"] = junction(out)
    except (OSError, ValueError, KeyError, IndexError) as e:
        print(f"compare_submodels.py: {out}: {e} (run validation/run_submodels.sh {out} first)", file=sys.stderr)
        return 2

    print("| piece | number | ours | LIGGGHTS | ours / LIGGGHTS |")
    print("|---|---|---|---|---|")
    def row(piece, what, a, b, fmt="{:.4g}"):
        ratio = a / b if b not in (0, None) and not math.isnan(b) else float("nan")
        print(f"| {piece} | {what} | {fmt.format(a)} | {fmt.format(b) if b is not None else '—'} | "
              f"{'—' if math.isnan(ratio) else f'{ratio:.4f}'} |")
    for law in ("cdt", "none", "sds"):
        t = res["turntable"][law]
        lg = t.get("liggghts", {})
        for k, what in (("slip_ft_over_mumg", "sliding |F_t| / μ m g (2–10 ms)"), ("slip_end_s", "end of sliding (s)"),
                        ("r_end_mm", "radius at 0.5 s (mm)"), ("angle_end_rad", "angle at 0.5 s (rad)"),
                        ("spin_end_rad_s", "|ω| at 0.5 s (rad/s)")):
            row(f"(a) turntable, {law}" + (" (LIGGGHTS epsd3)" if law == "sds" else ""), what, t["ours"][k], lg.get(k))
    for name, c in res["crossing"].items():
        row(f"(b) crossing, {name}", "F_t / μ F_n in the contact's first step", c["onset_ft_over_mufn"]["ours"],
            c["onset_ft_over_mufn"]["liggghts"])
        for k, what in (("ft_over_mufn_min", "min F_t / μ F_n, later steps"), ("ft_over_mufn_max", "max F_t / μ F_n, later steps"),
                        ("fn_over_hertz_max", "max F_n / Hertz"), ("largest_ft_step_over_mufn", "largest step-to-step ΔF_t / μ F_n"),
                        ("ft_step_at_crossing_over_step_before", "ΔF_t in the crossing step / ΔF_t the step before")):
            row(f"(b) crossing, {name}", what, c["ours"][k], c["liggghts"][k])
        print(f"| (b) crossing, {name} | max \\|F_t ours − F_t LIGGGHTS\\| / μ F_n | {c['max_ft_difference_over_mufn']:.3g} | | |")
    for tag, c in res["corner"].items():
        print(f"| (c) corner, {tag} | max \\|F ours − F LIGGGHTS\\| / peak | {c['max_difference_over_peak']:.3g} | | |")
        row(f"(c) corner, {tag}", "max F_n floor / Hertz", c["fz_over_hertz_ours"][1], c["fz_over_hertz_liggghts"][1])
        row(f"(c) corner, {tag}", "F_x at 40 µm into the wall (N)", c["end_fx_ours_n"], c["end_fx_liggghts_n"])
        print(f"| (c) corner, {tag} | closed form (wall Hertz + floor μ F_n, no damping) | {c['end_fx_closed_form_n']:.4g} | | |")
    j = res["junction"]
    for code in ("ours", "liggghts"):
        over = [f"{p:.1f} rad: {v:.3f}" for p, v in zip(j["phi_rad"], j[code]) if abs(v - 1) > 0.01]
        print(f"| (c2) auger junction, 8 points | {code}: \\|F\\| / two Hertz contacts, min–max | {min(j[code]):.4f}–{max(j[code]):.4f} | "
              f"{'off by > 1 %: ' + ', '.join(over) if over else 'all within 1 %'} | |")
    for law in ("cdt", "none", "sds"):
        r = res["rolling"][law]
        lg = r.get("liggghts", {})
        if law == "sds":
            late = {"ours": r["ours"]["omega_at_0.5_s"], "liggghts": lg.get("omega_at_0.5_s")}
            row("(d) rolling on a wall, sds (LIGGGHTS epsd3)", "ω_y at 0.5 s, the rolling spring's rocking (rad/s)", late["ours"], late["liggghts"])
        row(f"(d) rolling on a wall, {law}", "rolling deceleration / (5/7) μr g (0.05–0.2 s)", r["ours"]["decel_over_closed_form"],
            lg.get("decel_over_closed_form"))
        row(f"(d) rolling on a wall, {law}", "stop time, v < 1 mm/s (s)", r["ours"]["stop_s"], lg.get("stop_s"))
        row(f"(d) rolling on a wall, {law}", "distance to stop (mm)", r["ours"]["distance_mm"], lg.get("distance_mm"))
    for law, c in res["column"].items():
        for k, what in (("median_r_mm", "median radial position (mm)"), ("r90_mm", "90 % radial position (mm)"),
                        ("z_max_mm", "heap height, highest centre (mm)")):
            a = c["ours"][k]
            b = c.get("liggghts", {}).get(k)
            ratio = f"{statistics.mean(a) / statistics.mean(b):.3f}" if b else "—"
            print(f"| (e) column collapse, {law}{' (LIGGGHTS epsd3)' if law == 'sds' else ''}, {len(seeds)} seeds | {what} | {mean_sd(a)} | {mean_sd(b) if b else '—'} | {ratio} |")
    if json_path:
        def finite(x):  # JSON has no NaN: an undefined number (no stop without rolling friction) is null
            if isinstance(x, dict):
                return {k: finite(v) for k, v in x.items()}
            if isinstance(x, list):
                return [finite(v) for v in x]
            return None if isinstance(x, float) and math.isnan(x) else x
        tmp = json_path + ".tmp"
        with open(tmp, "w") as f:
            json.dump(finite(res), f, indent=1)
        os.replace(tmp, json_path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
