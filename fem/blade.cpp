// Blade geometry ([auger], read by meshes/auger.hpp) and solver parameters ([fem]), range-checked.
#include <fmt/format.h>

#include <cmath>

#include "core/config.hpp"
#include "core/error.hpp"
#include "fem/elasticity.hpp"
#include "meshes/auger.hpp"

namespace auger::fem {

BladeGeometry blade_geometry(const meshes::HelicoidParam& h) {
  if (h.pitch_end_m > 0 && h.pitch_end_m != h.pitch_m)
    throw InputError(
        fmt::format("auger.pitch_end_m = {}: expected 0 for the FE blade (it has one pitch, "
                    "auger.pitch_m = {}) in the run's config",
                    h.pitch_end_m, h.pitch_m));
  BladeGeometry g;
  g.r_inner_m = h.r_inner_m;
  g.r_outer_m = h.r_outer_m;
  g.pitch_m = h.pitch_m;
  g.thickness_m = h.thickness_m;
  g.turns = h.turns;
  return g;
}

BladeGeometry read_blade(const Config& cfg) {
  const meshes::AugerGeometry g = meshes::read_auger(cfg);
  if (g.pitch_end_m > 0 && g.pitch_end_m != g.pitch_m)
    cfg.fail("auger.pitch_end_m",
             fmt::format("0 for the FE blade (it has one pitch, auger.pitch_m = {})", g.pitch_m));
  return blade_geometry(g.helicoid());
}

ElasticityParameters read_parameters(const Config& cfg) {
  ElasticityParameters p;
  p.shape = read_blade(cfg);
  // E = 2 G (1 + ν) (PHYSICS.md, materials).
  const double shear_modulus_pa = cfg.number("fem.shear_modulus_pa", 1e9, 1e12);
  p.steel.poisson_ratio = cfg.number("fem.poisson_ratio", 0.0, 0.49);
  p.steel.youngs_modulus_pa = 2.0 * shear_modulus_pa * (1.0 + p.steel.poisson_ratio);
  p.steel.yield_strength_pa = cfg.number("fem.yield_strength_pa", 1e6, 1e10);
  p.required_safety_factor = cfg.number("fem.required_safety_factor", 1.0, 100.0);
  p.pressure_pa = cfg.number("fem.pressure_pa", -1e9, 1e9);
  p.pressure_face =
      cfg.choice("fem.loaded_face", {"upper", "lower"}) == "upper" ? Face::upper : Face::lower;
  p.element_degree = int(cfg.integer("fem.element_degree", 1, 4));
  p.mesh.cells_radial = int(cfg.integer("fem.cells_radial", 1, 256));
  p.mesh.cells_per_turn = int(cfg.integer("fem.cells_per_turn", 4, 4096));
  p.mesh.cells_thickness = int(cfg.integer("fem.cells_thickness", 1, 16));
  p.mesh.refinement = int(cfg.integer("fem.refinement", 0, 6));
  p.preconditioner = cfg.choice("fem.preconditioner", {"boomeramg", "gamg", "mumps"});
  p.solver_relative_tolerance = cfg.number("fem.solver_tolerance", 1e-14, 1e-2);
  p.solver_max_iterations = int(cfg.integer("fem.max_iterations", 1, 1000000));
  return p;
}

void ElasticityParameters::check() const {
  auto bad = [](const std::string& what, double value, const std::string& expected) {
    throw InputError(fmt::format("fem parameters: {} = {}: expected {}", what, value, expected));
  };
  if (const auto* b = std::get_if<BladeGeometry>(&shape)) {
    if (!(b->r_inner_m > 0)) bad("r_inner_m", b->r_inner_m, "> 0");
    if (!(b->r_outer_m > b->r_inner_m)) bad("r_outer_m", b->r_outer_m, "> r_inner_m");
    if (!(b->thickness_m > 0 && b->thickness_m < b->r_outer_m - b->r_inner_m))
      bad("thickness_m", b->thickness_m, "in (0, blade width)");
    if (!(b->pitch_m >= 0)) bad("pitch_m", b->pitch_m, ">= 0");
    if (!(b->turns > 0)) bad("turns", b->turns, "> 0");
    if (b->pitch_m == 0 && b->turns > 1) bad("turns", b->turns, "<= 1 for a flat plate (pitch 0)");
  } else {
    const auto& s = std::get<StripGeometry>(shape);
    if (!(s.length_m > 0 && s.width_m > 0 && s.thickness_m > 0))
      bad("strip length/width/thickness", s.length_m, "all > 0");
  }
  if (!(steel.youngs_modulus_pa > 0)) bad("youngs_modulus_pa", steel.youngs_modulus_pa, "> 0");
  if (!(steel.poisson_ratio >= 0 && steel.poisson_ratio < 0.5))
    bad("poisson_ratio", steel.poisson_ratio, "in [0, 0.5)");
  if (!(steel.yield_strength_pa > 0)) bad("yield_strength_pa", steel.yield_strength_pa, "> 0");
  if (element_degree < 1 || element_degree > 4) bad("element_degree", element_degree, "1..4");
  if (mesh.cells_radial < 1) bad("cells_radial", mesh.cells_radial, ">= 1");
  if (mesh.cells_per_turn < 1) bad("cells_per_turn", mesh.cells_per_turn, ">= 1");
  if (mesh.cells_thickness < 1) bad("cells_thickness", mesh.cells_thickness, ">= 1");
  if (mesh.refinement < 0 || mesh.refinement > 8) bad("refinement", mesh.refinement, "0..8");
  if (!std::isfinite(pressure_pa)) bad("pressure_pa", pressure_pa, "a finite number");
  if (!edge_force_n.allFinite()) bad("edge_force_n", edge_force_n.norm(), "finite components");
  if (preconditioner != "boomeramg" && preconditioner != "gamg" && preconditioner != "mumps")
    throw InputError(fmt::format(
        "fem parameters: preconditioner = {}: expected \"boomeramg\", \"gamg\" or \"mumps\"",
        preconditioner));
  if (!(solver_relative_tolerance > 0 && solver_relative_tolerance < 1))
    bad("solver_relative_tolerance", solver_relative_tolerance, "in (0, 1)");
  if (solver_max_iterations < 1) bad("solver_max_iterations", solver_max_iterations, ">= 1");
  for (const auto& f : extra_pvd_files)
    if (f.empty() || f.find_first_of("\"<>&/") != std::string::npos)
      throw InputError(fmt::format(
          "fem parameters: extra_pvd_files entry '{}': expected a plain file name in output_dir",
          f));
}

}  // namespace auger::fem
