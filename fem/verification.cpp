#include "fem/verification.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

namespace auger::fem {
namespace {
constexpr double kPlateOuterRadius_m = 0.040;   // default blade: Ø80 mm flight
constexpr double kPlateInnerRadius_m = 0.0125;  // Ø25 mm shaft
constexpr double kPlateThickness_m = 0.00055;   // t / (a − b) = 0.02: a thin (Kirchhoff) plate
constexpr double kPlatePressure_pa = 1e3;
constexpr double kStripLength_m = 0.060, kStripWidth_m = 0.006, kStripThickness_m = 0.003;
constexpr double kStripTipForce_n = 10.0;
constexpr double kVerifyTolerance = 0.02;  // PHYSICS.md: within 2 % at converged refinement

Steel steel() { return Steel{}; }

double relative_error(double got, double expected) {
  return std::abs(got - expected) / std::abs(expected);
}
}  // namespace

AnnularPlate reference_annular_plate() {
  const Steel s = steel();
  return {kPlateInnerRadius_m, kPlateOuterRadius_m, kPlateThickness_m,
          s.youngs_modulus_pa, s.poisson_ratio,     kPlatePressure_pa};
}

ElasticityParameters annular_plate_parameters(int cells_radial, int element_degree) {
  ElasticityParameters p;
  p.shape = BladeGeometry{kPlateInnerRadius_m, kPlateOuterRadius_m, 0.0, kPlateThickness_m, 1.0};
  p.steel = steel();
  p.mesh = {cells_radial, 4 * cells_radial, 1, 0};
  p.element_degree = element_degree;
  p.pressure_pa = kPlatePressure_pa;
  p.pressure_face = Face::upper;
  // Probe the mid-surface of the free rim: the Kirchhoff w(a).
  p.probes = {Eigen::Vector3d(kPlateOuterRadius_m, 0.0, 0.0)};
  return p;
}

Cantilever reference_cantilever() {
  const Steel s = steel();
  return {kStripLength_m,      kStripWidth_m,   kStripThickness_m,
          s.youngs_modulus_pa, s.poisson_ratio, kStripTipForce_n};
}

ElasticityParameters cantilever_parameters(int cells_along, int element_degree) {
  ElasticityParameters p;
  p.shape = StripGeometry{kStripLength_m, kStripWidth_m, kStripThickness_m};
  p.steel = steel();
  p.mesh = {cells_along, 2, 1, 0};
  p.element_degree = element_degree;
  p.edge_force_n = Eigen::Vector3d(0.0, 0.0, -kStripTipForce_n);
  // Tip mid-surface (deflection) and the top surface at mid-span (bending stress, away from
  // the 3-D clamp's corner singularity and the tip load's Saint-Venant zone).
  p.probes = {Eigen::Vector3d(kStripLength_m, 0.0, 0.0),
              Eigen::Vector3d(0.5 * kStripLength_m, 0.0, 0.5 * kStripThickness_m)};
  return p;
}

std::vector<ConvergenceRow> annular_plate_convergence(int cells_radial0, int levels,
                                                      int element_degree) {
  const AnnularPlate plate = reference_annular_plate();
  std::vector<ConvergenceRow> rows;
  for (int k = 0; k < levels; ++k) {
    const auto p = annular_plate_parameters(cells_radial0 << k, element_degree);
    const auto r = solve_elasticity(p);
    ConvergenceRow row;
    row.cells_radial = p.mesh.cells_radial;
    row.cells_around = p.mesh.cells_per_turn;
    row.dofs = r.dofs;
    // Pressure on the upper face pushes down: the rim deflects in −z.
    row.deflection_m = -r.probes.at(0).displacement_m.z();
    row.deflection_rel_error = relative_error(row.deflection_m, plate.max_deflection_m());
    // Root moment of the reactions over the clamped circumference 2π b gives M_r(b).
    row.radial_stress_pa =
        6.0 * std::abs(r.clamp_bending_moment_nm) /
        (2.0 * std::numbers::pi * plate.r_inner_m * plate.thickness_m * plate.thickness_m);
    row.radial_stress_rel_error =
        relative_error(row.radial_stress_pa, plate.max_radial_stress_pa());
    row.max_von_mises_pa = r.max_von_mises_pa;
    row.iterations = r.solver_iterations;
    row.solve_s = r.timings_s.count("solve") ? r.timings_s.at("solve") : 0.0;
    rows.push_back(row);
  }
  return rows;
}

std::string format_convergence(const std::vector<ConvergenceRow>& rows) {
  const AnnularPlate plate = reference_annular_plate();
  std::string s = fmt::format(
      "annular plate a={} mm b={} mm t={} mm, Kirchhoff: w(a) = {:.6e} m, sigma_r(b) = {:.6e} Pa\n",
      plate.r_outer_m * 1e3, plate.r_inner_m * 1e3, plate.thickness_m * 1e3,
      plate.max_deflection_m(), plate.max_radial_stress_pa());
  s += fmt::format("{:>6} {:>7} {:>9} {:>13} {:>9} {:>13} {:>9} {:>13} {:>6} {:>8}\n", "n_r",
                   "n_theta", "dofs", "w_max_m", "err_w", "sigma_r_pa", "err_s", "max_vm_pa",
                   "cg_it", "solve_s");
  for (const auto& r : rows)
    s += fmt::format(
        "{:>6} {:>7} {:>9} {:>13.6e} {:>9.2e} {:>13.6e} {:>9.2e} {:>13.6e} {:>6} {:>8.2f}\n",
        r.cells_radial, r.cells_around, r.dofs, r.deflection_m, r.deflection_rel_error,
        r.radial_stress_pa, r.radial_stress_rel_error, r.max_von_mises_pa, r.iterations, r.solve_s);
  return s;
}

VerifyCases verification_cases() {
  VerifyCases cases;
  {
    const AnnularPlate plate = reference_annular_plate();
    const auto row = annular_plate_convergence(12, 1).at(0);
    cases.push_back({"fem_annular_plate_max_deflection", plate.max_deflection_m(), row.deflection_m,
                     kVerifyTolerance, "m"});
    cases.push_back({"fem_annular_plate_max_radial_stress", plate.max_radial_stress_pa(),
                     row.radial_stress_pa, kVerifyTolerance, "Pa"});
  }
  {
    const Cantilever beam = reference_cantilever();
    const auto r = solve_elasticity(cantilever_parameters(20));
    cases.push_back({"fem_cantilever_tip_deflection", beam.tip_deflection_m(),
                     -r.probes.at(0).displacement_m.z(), kVerifyTolerance, "m"});
    cases.push_back({"fem_cantilever_midspan_surface_stress",
                     beam.surface_stress_pa(0.5 * beam.length_m), r.probes.at(1).stress_pa(0, 0),
                     kVerifyTolerance, "Pa"});
    // Root stress from the reaction moment at the weld: M = P L by statics, σ = 6 M / (b t²).
    cases.push_back({"fem_cantilever_root_stress", beam.surface_stress_pa(0.0),
                     6.0 * std::abs(r.clamp_bending_moment_nm) /
                         (beam.width_m * beam.thickness_m * beam.thickness_m),
                     kVerifyTolerance, "Pa"});
  }
  return cases;
}

}  // namespace auger::fem
