#include "dem/bonded_bed.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/config.hpp"
#include "core/error.hpp"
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
    cfg.fail("bonds.scenarios", "an array of strings, each \"cone\", \"drill\" or \"repose\"");
  for (const auto& e : *n->as_array()) {
    const auto* s = e.as_string();
    if (s == nullptr || (s->get() != "cone" && s->get() != "drill" && s->get() != "repose"))
      cfg.fail("bonds.scenarios",
               "an array of strings, each \"cone\", \"drill\" or \"repose\" (the repose heap is "
               "poured loose soil: it forms no bonds, only heals under [bonds.healing])");
    b.scenarios.push_back(s->get());
  }
  b.params.normal_stiffness_pa_m = cfg.positive("bonds.normal_stiffness_pa_m");
  b.params.shear_stiffness_pa_m = cfg.positive("bonds.shear_stiffness_pa_m");
  b.params.radius_multiplier = cfg.number("bonds.radius_multiplier", 0.0, 10.0);
  if (!(b.params.radius_multiplier > 0)) cfg.fail("bonds.radius_multiplier", "a number in (0, 10]");
  b.params.tensile_strength_pa = cfg.positive("bonds.tensile_strength_pa");
  b.params.shear_strength_pa = cfg.positive("bonds.shear_strength_pa");
  b.params.damping_ratio = cfg.number("bonds.damping_ratio", 0.0, 1.0);
  b.params.softening_ratio = cfg.number("bonds.softening_ratio", 1.0, 100.0);
  b.formation_gap_ratio = cfg.number("bonds.formation_gap_ratio", -0.5, 1.0);
  b.depth_band_m = cfg.positive("bonds.depth_band_m");
  b.steps_per_period = cfg.number("bonds.steps_per_period", 4.0, 1e4);
  b.step_bound = cfg.choice("bonds.step_bound", {"lanczos", "gershgorin"});
  b.healing.pressure_pa = cfg.number("bonds.healing.pressure_pa", 0.0, 1e12);
  b.healing.time_s = cfg.number("bonds.healing.time_s", 0.0, 1e3);
  b.healing.strength_ratio = cfg.number("bonds.healing.strength_ratio", 0.0, 10.0);
  if (!(b.healing.strength_ratio > 0))
    cfg.fail("bonds.healing.strength_ratio", "a number in (0, 10]");
  b.healing.check_interval_s = cfg.positive("bonds.healing.check_interval_s");
  b.healing_step_margin = cfg.number("bonds.healing.step_margin", 0.0, 1.0);
  if (!(b.healing_step_margin > 0)) cfg.fail("bonds.healing.step_margin", "a number in (0, 1]");
  return b;
}

BondStepEstimate estimate_bond_step(const Simulation& sim, const BondConfig& b) {
  BondStepEstimate e;
  const BondStepLimit limit = sim.bond_time_step_limit_s(b.steps_per_period);
  e.bonds_of_bounding_body = limit.bonds_of_body;
  e.omega_gershgorin_rad_s = limit.omega_bound_rad_s;
  e.omega_lanczos_rad_s = std::sqrt(sim.bond_max_eigenvalue_estimate());
  // The Lanczos estimate lies below the Gershgorin bound; a step from it keeps steps_per_period
  // steps on the estimated fastest mode itself rather than on a bound of it.
  const double omega = b.step_bound == "gershgorin" || !(e.omega_lanczos_rad_s > 0)
                           ? e.omega_gershgorin_rad_s
                           : std::min(e.omega_lanczos_rad_s, e.omega_gershgorin_rad_s);
  e.dt_s = omega > 0 ? 2.0 * std::numbers::pi / (omega * b.steps_per_period)
                     : std::numeric_limits<double>::infinity();
  if (b.step_bound == "lanczos" && e.omega_lanczos_rad_s > 0) {
    // Damping narrows Verlet's stability: a mode of frequency ω and damping ratio ζ is stable
    // for ω Δt < 2 (sqrt(1 + ζ²) − ζ). The fastest mode's ζ is at most the largest damping rate
    // over 2ω; the step keeps the undamped margin by the same factor.
    const double rate = sim.bond_max_eigenvalue_estimate(60, true);
    e.damping_ratio_bound = rate / (2.0 * e.omega_lanczos_rad_s);
    const double z = e.damping_ratio_bound;
    e.dt_s *= std::sqrt(1.0 + z * z) - z;
  }
  return e;
}

namespace {
/// Re-estimates the bond step after bonds heal (at most once per `every` heals) and stops the run
/// when the step in use has become too long for the bonded system.
void watch_healing(Simulation& sim, const BondConfig& b, std::shared_ptr<HealingWatch> w,
                   std::int64_t every, std::string hint) {
  sim.add_hook([b, w, every, hint](Simulation& s) {
    if (s.bonds_healed() - w->heals_at_estimate < every) return;
    const BondStepEstimate e = estimate_bond_step(s, b);
    ++w->estimates;
    w->heals_at_estimate = s.bonds_healed();
    w->omega_max_rad_s = std::max(w->omega_max_rad_s, e.omega_lanczos_rad_s);
    w->step_required_min_s = std::min(w->step_required_min_s, e.dt_s);
    if (e.dt_s < s.time_step_s() * (1 - 1e-12))
      throw RunError(fmt::format(
          "bonds: at t = {:.4g} s, after {} healed bonds, the fastest bonded mode is {:.4g} rad/s "
          "and allows Δt ≤ {:.4g} s, below the run's {:.4g} s: {}",
          s.time_s(), s.bonds_healed(), e.omega_lanczos_rad_s, e.dt_s, s.time_step_s(), hint));
  });
}
}  // namespace

std::shared_ptr<HealingWatch> heal_poured_soil(Simulation& sim, const BondConfig& b) {
  if (!b.applies("repose") || !(b.healing.pressure_pa > 0)) return nullptr;
  sim.set_bond_parameters(b.params);
  sim.set_bond_healing(b.healing);
  auto w = std::make_shared<HealingWatch>();
  w->step_required_min_s = std::numeric_limits<double>::infinity();
  // The heap runs at its contact step: a single healed bond is far stiffer than that step allows
  // for long, so the first heal is re-estimated at once.
  watch_healing(sim, b, w, 1,
                "the poured heap heals under [bonds.healing] (raise bonds.healing.pressure_pa or "
                "bonds.healing.time_s, or leave \"repose\" out of bonds.scenarios)");
  return w;
}

BondedBed bond_bed(Simulation& sim, const BondConfig& b, double surface_z_m,
                   std::string_view step_key, bool quiet, spdlog::logger& log) {
  BondedBed out;
  out.bonded = true;
  out.surface_z_m = surface_z_m;
  out.contact_time_step_s = sim.time_step_s();
  sim.set_bond_parameters(b.params);
  out.formed = sim.form_bonds(b.formation_gap_ratio);
  const BondStepEstimate e = estimate_bond_step(sim, b);
  out.bonds_of_bounding_body = e.bonds_of_bounding_body;
  out.omega_gershgorin_rad_s = e.omega_gershgorin_rad_s;
  out.omega_lanczos_rad_s = e.omega_lanczos_rad_s;
  out.step_bound = b.step_bound;
  out.damping_ratio_bound = e.damping_ratio_bound;
  out.bond_time_step_limit_s = e.dt_s;
  if (b.healing.pressure_pa > 0) {
    // Healed bonds raise the coordination: keep a margin, and re-estimate as they form.
    out.bond_time_step_limit_s *= b.healing_step_margin;
    sim.set_bond_healing(b.healing);
    out.healing = std::make_shared<HealingWatch>();
    out.healing->omega_max_rad_s = e.omega_lanczos_rad_s;
    out.healing->step_required_min_s = e.dt_s;
    watch_healing(sim, b, out.healing,
                  std::max<std::int64_t>(20, static_cast<std::int64_t>(out.formed / 100)),
                  fmt::format("lower bonds.healing.step_margin (now {}) or "
                              "bonds.healing.strength_ratio",
                              b.healing_step_margin));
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
  std::size_t formed = 0, healed_pairs = 0, new_pairs = 0;
  std::int64_t breaks = 0;
  for (const Bond& bond : sim.bonds()) {
    breaks += bond.breaks;
    healed_pairs += bond.heals > 0 ? 1 : 0;
    new_pairs += bond.bed ? 0 : 1;
    if (!bond.bed) continue;  // the depth bands and the broken fraction are of the bed's bonds
    ++formed;
    const double depth = std::max(0.0, bed.surface_z_m - bond.formed_z_m);
    const auto k = static_cast<std::size_t>(std::floor(depth / b.depth_band_m));
    if (k >= formed_in.size()) {
      formed_in.resize(k + 1, 0);
      broken_in.resize(k + 1, 0);
    }
    ++formed_in[k];
    if (bond.breaks > 0) {  // broken at least once (it may have healed since)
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
  nlohmann::json j = {{"bonds_formed", formed},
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
                      {"time_step_constraint", bed.constraint},
                      {"bonds_intact_now", sim.intact_bonds()},
                      {"bond_breaks", breaks}};
  if (bed.healing) {
    j["bonds_healed"] = sim.bonds_healed();
    j["bonds_healed_pairs"] = healed_pairs;
    j["bonds_healed_new_pairs"] = new_pairs;
    j["bond_healing_pressure_pa"] = b.healing.pressure_pa;
    j["bond_healing_time_s"] = b.healing.time_s;
    j["bond_healing_strength_ratio"] = b.healing.strength_ratio;
    j["bond_healing_step_margin"] = b.healing_step_margin;
    j["bond_healing_estimates"] = bed.healing->estimates;
    j["bond_healing_omega_max_rad_s"] = bed.healing->omega_max_rad_s;
    j["bond_healing_step_required_min_s"] = bed.healing->step_required_min_s;
  }
  return j;
}

}  // namespace auger::dem
