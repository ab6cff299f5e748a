// Converged refinements: the annular-plate mesh-convergence table (printed into the test log)
// and the default blade under refinement.
#include <gtest/gtest.h>

#include <cstdio>

#include "core/config.hpp"
#include "fem/elasticity.hpp"
#include "fem/verification.hpp"

namespace {
using namespace auger::fem;

TEST(AnnularPlateConvergence, ApproachesKirchhoff) {
  // n_r = 4, 8, 16, 32 cells across the width, 4× as many around (Q2, one cell through t).
  const auto rows = annular_plate_convergence(4, 4);
  std::printf("%s", format_convergence(rows).c_str());
  ASSERT_EQ(rows.size(), 4u);
  for (std::size_t k = 1; k < rows.size(); ++k) {
    // Each halving of the cell size shrinks the deflection error (monotone, from below).
    EXPECT_LT(rows[k].deflection_rel_error, rows[k - 1].deflection_rel_error);
    EXPECT_LT(rows[k].deflection_m, 1.005 * reference_annular_plate().max_deflection_m());
  }
  // Converged: PHYSICS.md asks for 2 %; the finest mesh is well inside it.
  EXPECT_LT(rows.back().deflection_rel_error, 0.005);
  EXPECT_LT(rows.back().radial_stress_rel_error, 0.005);
  EXPECT_LT(rows[2].deflection_rel_error, 0.02);
  EXPECT_LT(rows[2].radial_stress_rel_error, 0.02);
}

TEST(CantileverConvergence, TipDeflectionConverges) {
  const Cantilever beam = reference_cantilever();
  double previous = 0;
  for (int cells : {10, 20, 40}) {
    const auto r = solve_elasticity(cantilever_parameters(cells));
    const double tip = -r.probes.at(0).displacement_m.z();
    std::printf(
        "cantilever %2d cells: %lld dofs, tip %.6e m (beam %.6e, rel %.2e), sigma_mid %.6e Pa "
        "(beam %.6e)\n",
        cells, r.dofs, tip, beam.tip_deflection_m(), tip / beam.tip_deflection_m() - 1.0,
        r.probes.at(1).stress_pa(0, 0), beam.surface_stress_pa(0.5 * beam.length_m));
    // The 3-D built-in end also stops the Poisson contraction at the root: the converged
    // solid is 0.8 % stiffer than the Timoshenko beam; PHYSICS.md's 2 % covers it.
    EXPECT_NEAR(tip / beam.tip_deflection_m(), 1.0, 0.02);
    if (previous > 0) {
      EXPECT_NEAR(tip / previous, 1.0, 0.005);  // mesh-converged
    }
    previous = tip;
  }
}

TEST(BladeConvergence, DisplacementSettlesUnderRefinement) {
  auto p = read_parameters(auger::Config::defaults());
  double previous = 0;
  for (int level : {0, 1}) {
    p.mesh.refinement = level;
    const auto r = solve_elasticity(p);
    std::printf(
        "blade refinement %d: %lld dofs, max |u| %.6e m, max von Mises %.6e Pa at (%.4f, %.4f, "
        "%.4f), "
        "solve %.2f s\n",
        level, r.dofs, r.max_displacement_m, r.max_von_mises_pa, r.max_von_mises_at.x(),
        r.max_von_mises_at.y(), r.max_von_mises_at.z(), r.timings_s.at("solve"));
    if (previous > 0) {
      EXPECT_NEAR(r.max_displacement_m / previous, 1.0, 0.03);
    }
    previous = r.max_displacement_m;
  }
}
}  // namespace
