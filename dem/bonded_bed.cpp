#include "dem/bonded_bed.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/config.hpp"
#include "dem/simulation.hpp"

namespace auger::dem {

bool BondConfig::applies(std::string_view scenario) const {
  return enabled && std::find(scenarios.begin(), scenarios.end(), scenario) != scenarios.end();
}

BondConfig read_bonds(const Config& cfg) {
  BondConfig b;
  b.enabled = cfg.boolean("bonds.enabled");
  const toml::node* n = cfg.table().at_path("bonds.scenarios").node();
  if (n == nullptr || !n->is_array())
    cfg.fail("bonds.scenarios", "an array of strings, each \"cone\" or \"drill\"");
  for (const auto& e : *n->as_array()) {
    const auto* s = e.as_string();
    if (s == nullptr || (s->get() != "cone" && s->get() != "drill"))
      cfg.fail("bonds.scenarios",
               "an array of strings, each \"cone\" or \"drill\" (the repose heap is poured loose "
               "soil: never bonded)");
    b.scenarios.push_back(s->get());
  }
  b.params.normal_stiffness_pa_m = cfg.positive("bonds.normal_stiffness_pa_m");
  b.params.shear_stiffness_pa_m = cfg.positive("bonds.shear_stiffness_pa_m");
  b.params.radius_multiplier = cfg.number("bonds.radius_multiplier", 0.0, 10.0);
  if (!(b.params.radius_multiplier > 0)) cfg.fail("bonds.radius_multiplier", "a number in (0, 10]");
  b.params.tensile_strength_pa = cfg.positive("bonds.tensile_strength_pa");
  b.params.shear_strength_pa = cfg.positive("bonds.shear_strength_pa");
  b.params.damping_ratio = cfg.number("bonds.damping_ratio", 0.0, 1.0);
  b.formation_gap_ratio = cfg.number("bonds.formation_gap_ratio", -0.5, 1.0);
  b.depth_band_m = cfg.positive("bonds.depth_band_m");
  b.steps_per_period = cfg.number("bonds.steps_per_period", 4.0, 1e4);
  b.step_bound = cfg.choice("bonds.step_bound", {"lanczos", "gershgorin"});
  return b;
}

BondedBed bond_bed(Simulation& sim, const BondConfig& b, double surface_z_m,
                   std::string_view step_key, bool quiet, spdlog::logger& log) {
  BondedBed out;
  out.bonded = true;
  out.surface_z_m = surface_z_m;
  out.contact_time_step_s = sim.time_step_s();
  sim.set_bond_parameters(b.params);
  out.formed = sim.form_bonds(b.formation_gap_ratio);
  const BondStepLimit limit = sim.bond_time_step_limit_s(b.steps_per_period);
  out.bonds_of_bounding_body = limit.bonds_of_body;
  out.omega_gershgorin_rad_s = limit.omega_bound_rad_s;
  out.omega_lanczos_rad_s = std::sqrt(sim.bond_max_eigenvalue_estimate());
  out.step_bound = b.step_bound;
  // The Lanczos estimate lies below the Gershgorin bound; a step from it keeps steps_per_period
  // steps on the estimated fastest mode itself rather than on a bound of it.
  const double omega = b.step_bound == "gershgorin" || !(out.omega_lanczos_rad_s > 0)
                           ? out.omega_gershgorin_rad_s
                           : std::min(out.omega_lanczos_rad_s, out.omega_gershgorin_rad_s);
  out.bond_time_step_limit_s = omega > 0 ? 2.0 * std::numbers::pi / (omega * b.steps_per_period)
                                         : std::numeric_limits<double>::infinity();
  if (b.step_bound == "lanczos" && out.omega_lanczos_rad_s > 0) {
    // Damping narrows Verlet's stability: a mode of frequency ω and damping ratio ζ is stable
    // for ω Δt < 2 (sqrt(1 + ζ²) − ζ). The fastest mode's ζ is at most the largest damping rate
    // over 2ω; the step keeps the undamped margin by the same factor.
    const double rate = sim.bond_max_eigenvalue_estimate(60, true);
    out.damping_ratio_bound = rate / (2.0 * out.omega_lanczos_rad_s);
    const double z = out.damping_ratio_bound;
    out.bond_time_step_limit_s *= std::sqrt(1.0 + z * z) - z;
  }
  out.constraint = std::string(step_key);
  if (out.bond_time_step_limit_s < sim.time_step_s()) {
    sim.set_time_step(out.bond_time_step_limit_s);
    out.constraint = "bonds";
  }
  if (!quiet)
    log.info(
        "bonds: {} formed among {} spheres (mean {:.2f} per sphere); fastest bonded mode {:.4g} "
        "rad/s (Lanczos; Gershgorin bound {:.4g}), bond step limit {:.4g} s ({}), contact step "
        "{:.4g} s: Δt = {:.4g} s set by {}",
        out.formed, sim.spheres().size(),
        sim.spheres().size()
            ? 2.0 * static_cast<double>(out.formed) / static_cast<double>(sim.spheres().size())
            : 0.0,
        out.omega_lanczos_rad_s, out.omega_gershgorin_rad_s, out.bond_time_step_limit_s,
        out.step_bound, out.contact_time_step_s, sim.time_step_s(), out.constraint);
  return out;
}

nlohmann::json bonds_summary(const Simulation& sim, const BondConfig& b, const BondedBed& bed,
                             std::string_view step_key) {
  if (!bed.bonded) return {{"bonds_formed", 0}, {"time_step_constraint", std::string(step_key)}};
  std::size_t broken = 0;
  std::vector<std::size_t> formed_in, broken_in;
  for (const Bond& bond : sim.bonds()) {
    const double depth = std::max(0.0, bed.surface_z_m - bond.formed_z_m);
    const auto k = static_cast<std::size_t>(std::floor(depth / b.depth_band_m));
    if (k >= formed_in.size()) {
      formed_in.resize(k + 1, 0);
      broken_in.resize(k + 1, 0);
    }
    ++formed_in[k];
    if (!bond.state.intact) {
      ++broken;
      ++broken_in[k];
    }
  }
  nlohmann::json bands = nlohmann::json::array();
  for (std::size_t k = 0; k < formed_in.size(); ++k) {
    if (formed_in[k] == 0) continue;
    bands.push_back({{"top_depth_m", static_cast<double>(k) * b.depth_band_m},
                     {"bottom_depth_m", static_cast<double>(k + 1) * b.depth_band_m},
                     {"formed", formed_in[k]},
                     {"broken", broken_in[k]},
                     {"broken_fraction",
                      static_cast<double>(broken_in[k]) / static_cast<double>(formed_in[k])}});
  }
  const std::size_t formed = sim.bonds().size();
  return {{"bonds_formed", formed},
          {"bonds_broken", broken},
          {"bonds_intact", formed - broken},
          {"bonds_broken_fraction",
           formed ? static_cast<double>(broken) / static_cast<double>(formed) : 0.0},
          {"bonds_by_depth", bands},
          {"bond_time_step_limit_s", bed.bond_time_step_limit_s},
          {"contact_time_step_s", bed.contact_time_step_s},
          {"bonds_of_bounding_body", bed.bonds_of_bounding_body},
          {"bond_omega_gershgorin_rad_s", bed.omega_gershgorin_rad_s},
          {"bond_omega_lanczos_rad_s", bed.omega_lanczos_rad_s},
          {"bond_step_bound", bed.step_bound},
          {"bond_damping_ratio_bound", bed.damping_ratio_bound},
          {"time_step_constraint", bed.constraint}};
}

}  // namespace auger::dem
