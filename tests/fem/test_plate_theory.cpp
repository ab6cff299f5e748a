// Closed-form references of the FEM verification against published tables and their own
// differential equations.
#include <gtest/gtest.h>

#include <cmath>

#include "fem/plate_theory.hpp"

namespace {
using auger::fem::AnnularPlate;
using auger::fem::Cantilever;

AnnularPlate plate_with_ratio(double a_over_b) {
  // t = 1, E = 1 with ν = 0.3: the table coefficients come out directly.
  return AnnularPlate{1.0 / a_over_b, 1.0, 1.0, 1.0, 0.3, 1.0};
}

// Timoshenko & Woinowsky-Krieger, Theory of Plates and Shells (2nd ed.), §19 Table 3, case 6:
// inner edge built in, outer edge free, uniform load q, ν = 0.3:
//   σ_max = k q a² / h²,  w_max = k1 q a⁴ / (E h³).
struct TableRow {
  double a_over_b, k, k1;
};
constexpr TableRow kTimoshenkoCase6[] = {
    {1.25, 0.135, 0.00231}, {1.5, 0.410, 0.0183}, {2.0, 1.04, 0.0938},
    {3.0, 2.15, 0.293},     {4.0, 2.99, 0.448},   {5.0, 3.69, 0.564},
};

TEST(AnnularPlate, MatchesTimoshenkoTable3Case6) {
  for (const auto& row : kTimoshenkoCase6) {
    const auto p = plate_with_ratio(row.a_over_b);
    SCOPED_TRACE(row.a_over_b);
    // The table (after Wahl & Lobo, 1930) gives three digits; its entries scatter by up to
    // 1.4 % (a/b = 3, k1) about the exact Kirchhoff solution. A wrong sign or a missing ν
    // term moves these by tens of percent.
    EXPECT_NEAR(p.max_radial_stress_pa() / row.k, 1.0, 0.015);
    EXPECT_NEAR(p.max_deflection_m() / row.k1, 1.0, 0.015);
  }
}

TEST(AnnularPlate, SatisfiesItsBoundaryConditions) {
  const AnnularPlate p{0.0125, 0.040, 0.001, 206e9, 0.3, 1e4};
  const double w_scale = p.max_deflection_m();
  EXPECT_NEAR(p.deflection_m(p.r_inner_m) / w_scale, 0.0, 1e-12);
  EXPECT_NEAR(p.slope(p.r_inner_m) * (p.r_outer_m - p.r_inner_m) / w_scale, 0.0, 1e-12);
  EXPECT_NEAR(p.radial_moment_n(p.r_outer_m) / p.radial_moment_n(p.r_inner_m), 0.0, 1e-12);
  // Moment equilibrium of the plate between r and a: d(r M_r)/dr − M_θ = r Q_r, checked at the
  // clamp through the shear: −D d/dr(∇²w) = q (a² − r²)/(2r). Differentiate numerically.
  const double r = 0.02, h = 1e-6, D = p.flexural_rigidity();
  auto laplacian = [&](double x) {
    const double d1 = (p.deflection_m(x + h) - p.deflection_m(x - h)) / (2 * h);
    const double d2 =
        (p.deflection_m(x + h) - 2 * p.deflection_m(x) + p.deflection_m(x - h)) / (h * h);
    return d2 + d1 / x;
  };
  const double shear = -D * (laplacian(r + 1e-4) - laplacian(r - 1e-4)) / 2e-4;
  EXPECT_NEAR(shear / (p.pressure_pa * (p.r_outer_m * p.r_outer_m - r * r) / (2 * r)), 1.0, 1e-3);
  EXPECT_GT(p.max_deflection_m(), 0.0);  // deflects with the load
}

TEST(Cantilever, BeamFormulas) {
  const Cantilever c{0.1, 0.01, 0.002, 200e9, 0.3, 5.0};
  const double I = 0.01 * 0.002 * 0.002 * 0.002 / 12.0;
  EXPECT_DOUBLE_EQ(c.second_moment_m4(), I);
  EXPECT_NEAR(c.bending_deflection_m(), 5.0 * 1e-3 / (3 * 200e9 * I), 1e-15);
  EXPECT_NEAR(c.surface_stress_pa(0.0), 5.0 * 0.1 * 0.001 / I, 1e-3);
  EXPECT_NEAR(c.surface_stress_pa(0.1), 0.0, 1e-9);
  // Timoshenko: shear part / bending part = 3 E I / (κ G A L²).
  const double G = 200e9 / 2.6, A = 0.01 * 0.002;
  EXPECT_NEAR(c.shear_deflection_m() / c.bending_deflection_m(),
              3 * 200e9 * I / (5.0 / 6.0 * G * A * 0.01), 1e-12);
}
}  // namespace
