#pragma once
// The intact (bonded) state of a soil bed ([bonds], dem/BONDS.md): after bed preparation (after
// the lifts and the compaction piston where the scenario has them) the cone and drill scenarios
// bond every pair of bed spheres within the formation gap by a parallel bond (dem/bond.hpp), the
// time step is shortened when the bonds need it, and the summary reports the bonds formed and
// broken by depth. The repose heap is never bonded: it is poured loose soil.
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "dem/bond.hpp"
#include "dem/simulation.hpp"

namespace spdlog {
class logger;
}

namespace auger {
class Config;
}

namespace auger::dem {
class Simulation;

struct BondConfig {
  bool enabled = false;
  std::vector<std::string> scenarios;  // of "cone", "drill", "repose" (healing only)
  BondParameters params;
  double formation_gap_ratio = 0;  // bond_forms: surface gap ≤ ratio · min(R_i, R_j)
  double depth_band_m = 0.01;      // width of the summary's depth bands
  double steps_per_period = 10;    // steps per shortest bonded period (the bond step limit)
  /// How the fastest bonded frequency is found: "lanczos" (an estimate of the largest eigenvalue,
  /// Simulation::bond_max_eigenvalue_estimate) or "gershgorin" (the row-sum bound,
  /// Simulation::bond_time_step_limit_s).
  std::string step_bound = "lanczos";
  /// [bonds.healing]: cohesion that returns under pressure (pressure_pa 0: off).
  BondHealing healing;
  /// With healing the step keeps this fraction of the bond limit at formation, so that the
  /// fastest mode may rise by 1/step_margin as healed bonds join before the step is too long.
  double healing_step_margin = 1;
  /// Bonds on and `scenario` among bonds.scenarios.
  bool applies(std::string_view scenario) const;
};

/// [bonds] with range checks (InputError naming the file, the key, the value and what was
/// expected).
BondConfig read_bonds(const Config& cfg);

/// What the healing did to the step: the fastest bonded mode re-estimated as bonds heal.
struct HealingWatch {
  std::int64_t estimates = 0;          // Lanczos re-estimates after heals
  std::int64_t heals_at_estimate = 0;  // Simulation::bonds_healed() at the last one
  double omega_max_rad_s = 0;          // the largest fastest-mode estimate seen
  double step_required_min_s = 0;      // the shortest step the bonds needed at any estimate
};

/// What bonding a bed did.
struct BondedBed {
  bool bonded = false;
  std::size_t formed = 0;
  double surface_z_m = 0;             // the bed surface the depths are measured from
  double contact_time_step_s = 0;     // the step before the bonds (contact and Rayleigh rules)
  double bond_time_step_limit_s = 0;  // the bonds' limit (Simulation::bond_time_step_limit_s)
  int bonds_of_bounding_body = 0;     // intact bonds of the body on the Gershgorin bound's row
  double omega_gershgorin_rad_s = 0;  // the Gershgorin bound on the fastest bonded frequency
  double omega_lanczos_rad_s = 0;     // the Lanczos estimate of it
  std::string step_bound;             // which of the two set the bond limit (bonds.step_bound)
  double damping_ratio_bound = 0;     // bound on the fastest mode's damping ratio (Lanczos step)
  std::string constraint;             // what set the run's Δt: the contact rule's key or "bonds"
  std::shared_ptr<HealingWatch> healing;  // set when [bonds.healing] is on
};

/// The fastest bonded mode now and the step it allows with b's rule (steps_per_period, the
/// Lanczos or Gershgorin bound, the damping factor), as bond_bed uses it.
struct BondStepEstimate {
  double omega_gershgorin_rad_s = 0, omega_lanczos_rad_s = 0, damping_ratio_bound = 0;
  int bonds_of_bounding_body = 0;
  double dt_s = 0;  // infinite without intact bonds
};
BondStepEstimate estimate_bond_step(const Simulation& sim, const BondConfig& b);

/// Forms the bonds of cfg's [bonds] in `sim` (stress-free, in its current configuration) and
/// shortens the step to the bond limit when that is shorter. `step_key` names what set the
/// current step (e.g. "dem.time_step_fraction" or "cone.time_step_s").
BondedBed bond_bed(Simulation& sim, const BondConfig& b, double surface_z_m,
                   std::string_view step_key, bool quiet, spdlog::logger& log);

/// The poured heap (repose) with "repose" in bonds.scenarios and healing on: no bond forms at the
/// start, pairs pressed long enough heal (Simulation::set_bond_healing), and the step is checked
/// after every heal (a run whose heap heals stops with a message saying so). nullptr otherwise.
std::shared_ptr<HealingWatch> heal_poured_soil(Simulation& sim, const BondConfig& b);

/// The summary's bond keys: bonds (formed, intact, broken, broken_fraction, by_depth bands of
/// depth_band_m below the surface at formation: formed, broken, broken_fraction), the bond step
/// limit and time_step_constraint. Without bonds: {"bonds_formed": 0, "time_step_constraint": key}.
nlohmann::json bonds_summary(const Simulation& sim, const BondConfig& b, const BondedBed& bed,
                             std::string_view step_key);

}  // namespace auger::dem
