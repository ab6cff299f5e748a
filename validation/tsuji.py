"""The restitution to hand LAMMPS's Tsuji damping so that its damping coefficient equals ours
(validation/jkr-impact/README.md "Mapping the parameters"): LAMMPS Tsuji c = α(e_L) sqrt(m* (4/3)
E* a) with α the polynomial of LAMMPS's pair granular, ours (EDEM's / LIGGGHTS's) c = sqrt(5)
|β(e)| times the same root, β = ln e / sqrt(ln²e + π²). e_L solves α(e_L) = sqrt(5) |β(e)|
(α decreases on [0, 1]). Used by jkr-impact/run.sh and jkr-column/run.sh."""
import math


def tsuji_alpha(e_l: float) -> float:
    c = e_l
    return 1.2728 - 4.2783*c + 11.087*c**2 - 22.348*c**3 + 27.467*c**4 - 18.022*c**5 + 4.8218*c**6


def lammps_restitution(e: float) -> float:
    beta = math.log(e) / math.sqrt(math.log(e) ** 2 + math.pi ** 2)
    target = math.sqrt(5) * abs(beta)
    lo, hi = 0.0, 1.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if tsuji_alpha(mid) > target else (lo, mid)
    return 0.5 * (lo + hi)
