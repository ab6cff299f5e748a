#pragma once
// Rigid multi-sphere clumps: mass properties of the union of spheres and the rotation
// integrator (PHYSICS.md "Multi-sphere clumps").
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

/// sin x and cos x for the clump rotation: Taylor polynomials for |x| ≤ 0.1 (within an ulp or
/// two of std::sin and std::cos, no library call), libm beyond.
void small_angle_sincos(double x, double& s, double& c);

/// Free rigid rotation over `dt` with the symplectic splitting of Dullweber, Leimkuhler and
/// McLachlan (J. Chem. Phys. 107, 1997): exact rotations about the principal axes in the order
/// x(dt/2) y(dt/2) z(dt) y(dt/2) x(dt/2). The world angular momentum is unchanged (it is
/// conserved in free rotation) and the energy error stays bounded, O(dt²), over long runs.
/// `q` is body → world; `inertia` the principal moments.
void rotate_free(Eigen::Quaterniond& q, const Vector3& angular_momentum_world,
                 const Vector3& inertia, double dt);

}  // namespace auger::dem
