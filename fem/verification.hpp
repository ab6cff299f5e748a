#pragma once
// FEM verification cases for `auger verify` (PHYSICS.md "Helical blade structure"), and the
// mesh-convergence study behind them.
#include <string>
#include <vector>

#include "core/verify.hpp"
#include "fem/elasticity.hpp"
#include "fem/plate_theory.hpp"

namespace auger::fem {

/// The annular verification plate: the default blade's radii (12.5 / 40 mm), pitch 0, one
/// closed turn, t = 0.55 mm (t / width = 0.02, so transverse shear adds < 0.1 % to the
/// Kirchhoff deflection), steel, 1 kPa on the upper face.
AnnularPlate reference_annular_plate();
/// The solver set-up for it: `cells_radial` across the width, 4× as many around.
ElasticityParameters annular_plate_parameters(int cells_radial, int element_degree = 2);

/// The cantilever verification strip: 60 × 6 × 3 mm steel, 10 N tip load in −z.
Cantilever reference_cantilever();
ElasticityParameters cantilever_parameters(int cells_along, int element_degree = 2);

struct ConvergenceRow {
  int cells_radial = 0, cells_around = 0;
  long long dofs = 0;
  double deflection_m = 0, deflection_rel_error = 0;
  double radial_stress_pa = 0, radial_stress_rel_error = 0;
  double max_von_mises_pa = 0;  // at the clamp corner: grows under refinement (re-entrant corner)
  int iterations = 0;
  double solve_s = 0;
};
/// Annular plate at cells_radial = 2^k · cells_radial0, k = 0..levels−1.
std::vector<ConvergenceRow> annular_plate_convergence(int cells_radial0, int levels,
                                                      int element_degree = 2);
std::string format_convergence(const std::vector<ConvergenceRow>& rows);

/// Annular plate (12 × 48 cells, Q2) and cantilever (20 cells, Q2), each against its closed form.
VerifyCases verification_cases();

}  // namespace auger::fem
