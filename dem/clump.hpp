#pragma once
// Rigid multi-sphere clumps: mass properties of the union of spheres and the rotation
// integrator (PHYSICS.md "Multi-sphere clumps").
#include <cmath>
#include <vector>

#include "dem/particles.hpp"

namespace auger::dem {

/// Volume, centre of mass and principal inertia (per unit density) of the union of the
/// template's spheres. Overlapping regions are counted once by integrating the indicator of the
/// union on a midpoint grid of `cells_per_axis`³ cells over the bounding box (a single sphere,
/// and spheres that do not overlap, use the exact closed forms). Principal axes from the
/// symmetric eigen-decomposition; the body frame is the principal frame about the COM.
ClumpMassProperties clump_mass_properties(const ClumpTemplate& t, int cells_per_axis = 160);

/// The default templates of the seed paper (§2.4.2: single, double, triple and quadruple
/// spheres of one radius). The paper does not give their arrangement; assumed here: centres one
/// radius apart (each pair overlaps by one radius), in a line (2), an equilateral triangle (3)
/// and a regular tetrahedron (4), all with edge `radius_m`.
std::vector<ClumpTemplate> seed_paper_templates(double radius_m);

/// sin x and cos x. For |x| ≤ 0.1 (a clump's half rotation angle per step is far smaller) by
/// their Taylor series in Horner form, to x⁷ and x⁸ for |x| ≤ 0.02 (truncation error below
/// x⁹/9! < 2e-21) and to x¹¹ and x¹² up to 0.1 (below x¹³/13! < 2e-23): well under an ulp, so
/// the result is within an ulp or two of libm's and costs a few multiplications instead of a
/// library call (the five rotations of a step are a chain: their latency is the cost);
/// larger |x| goes to libm.
/// The Taylor polynomials of small_angle_sincos (x2 = x²): for |x| ≤ 0.02 ...
[[gnu::always_inline]] inline void sincos_taylor_small(double x, double x2, double& s, double& c) {
  s = x * (1.0 + x2 * (-1.0 / 6 + x2 * (1.0 / 120 + x2 * (-1.0 / 5040))));
  c = 1.0 + x2 * (-0.5 + x2 * (1.0 / 24 + x2 * (-1.0 / 720 + x2 * (1.0 / 40320))));
}
/// ... and for |x| ≤ 0.1 (also used by the clump rotation in lanes, dem/pair_lanes.cpp).
[[gnu::always_inline]] inline void sincos_taylor_mid(double x, double x2, double& s, double& c) {
  s = x * (1.0 + x2 * (-1.0 / 6 +
                       x2 * (1.0 / 120 +
                             x2 * (-1.0 / 5040 + x2 * (1.0 / 362880 + x2 * (-1.0 / 39916800))))));
  c = 1.0 +
      x2 * (-0.5 + x2 * (1.0 / 24 +
                         x2 * (-1.0 / 720 + x2 * (1.0 / 40320 + x2 * (-1.0 / 3628800 +
                                                                      x2 * (1.0 / 479001600))))));
}

inline void small_angle_sincos(double x, double& s, double& c) {
  const double ax = std::abs(x);
  const double x2 = x * x;
  if (ax <= 0.02) {
    sincos_taylor_small(x, x2, s, c);
    return;
  }
  if (!(ax <= 0.1)) {
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  sincos_taylor_mid(x, x2, s, c);
}

/// Free rigid rotation over `dt` with the symplectic splitting of Dullweber, Leimkuhler and
/// McLachlan (J. Chem. Phys. 107, 1997): exact rotations about the principal axes in the order
/// x(dt/2) y(dt/2) z(dt) y(dt/2) x(dt/2). The world angular momentum is unchanged (it is
/// conserved in free rotation) and the energy error stays bounded, O(dt²), over long runs.
/// `q` is body → world; `inertia` the principal moments.
void rotate_free(Eigen::Quaterniond& q, const Vector3& angular_momentum_world,
                 const Vector3& inertia, double dt);

}  // namespace auger::dem
