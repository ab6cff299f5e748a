#!/usr/bin/env python3
"""Head-on impact of two equal spheres under the JKR normal law with viscoelastic damping,
integrated in one dimension (the overlap δ), independently of both DEM codes: the reference for
validation/jkr-impact (README.md). Prints the restitution for each speed and each break rule.

usage: ode.py [--gamma J/m2] [--radius m] [--dt-fraction f] SPEED [SPEED ...]
Material: the seed paper's soil (G 1 MPa, ν 0.35, ρ 1570 kg/m³), restitution 0.65 (EDEM/LIGGGHTS
damping c = 2 sqrt(5/6) (−β) sqrt(2 E* a m*))."""
import argparse
import math

ap = argparse.ArgumentParser()
ap.add_argument("speeds", type=float, nargs="+", help="relative approach speeds, m/s")
ap.add_argument("--gamma", type=float, default=5.85)
ap.add_argument("--radius", type=float, default=0.002)
ap.add_argument("--dt-fraction", type=float, default=0.002, help="of the Rayleigh step")
a = ap.parse_args()

G, NU, RHO, E_REST = 1e6, 0.35, 1570.0, 0.65
E = 2 * G * (1 + NU)
E_STAR = E / (2 * (1 - NU**2))
R_STAR = a.radius / 2
M_STAR = RHO * 4 / 3 * math.pi * a.radius**3 / 2
BETA = math.log(E_REST) / math.sqrt(math.log(E_REST) ** 2 + math.pi**2)
DAMP = -2 * math.sqrt(5 / 6) * BETA  # c = DAMP sqrt(2 E* a m*)
C = math.sqrt(math.pi * a.gamma / E_STAR)  # δ(a) = a²/R* − 2 C sqrt(a)
U3 = math.pi * a.gamma * R_STAR**2 / E_STAR  # a_c³ = u · U3
BREAKS = {"edem": 4.5 * (0.75 - 1 / math.sqrt(2)), "lammps": 2.25}


def overlap(r):
    return r * r / R_STAR - 2 * C * math.sqrt(r)


def radius(d, guess):
    """a(δ) on the stable branch by Newton in a, from above."""
    r = guess
    for _ in range(100):
        f = overlap(r) - d
        r_new = r - f / (2 * r / R_STAR - C / math.sqrt(r))
        if abs(r_new - r) < 1e-14 * r:
            return r_new
        r = r_new
    return r


def force(d, v, r):
    r = radius(d, r)
    f_el = 4 / 3 * E_STAR * r**3 / R_STAR - 4 * math.sqrt(math.pi * a.gamma * E_STAR) * r**1.5
    return f_el + DAMP * math.sqrt(2 * E_STAR * r * M_STAR) * v, r  # v = dδ/dt > 0 approaching


def restitution(speed, d_break, dt):
    d, v = 0.0, speed
    r = 2 * (9 * U3) ** (1 / 3)  # start Newton above the zero-load radius
    f, r = force(d, v, r)
    t = 0.0
    while t < 0.05:
        v -= 0.5 * dt * f / M_STAR
        d += dt * v
        if d < d_break:
            return -v / speed
        f, r = force(d, v, r)
        v -= 0.5 * dt * f / M_STAR
        t += dt
    return 0.0  # stuck


t_r = math.pi * a.radius * math.sqrt(RHO / G) / (0.1631 * NU + 0.8766)
print("speed_m_s," + ",".join(f"e_{b}" for b in BREAKS))
for s in a.speeds:
    es = [restitution(s, overlap((u * U3) ** (1 / 3)), a.dt_fraction * t_r) for u in BREAKS.values()]
    print(f"{s:g}," + ",".join(f"{e:.4f}" for e in es))
