#pragma once
// The virtual cone penetrometer (`scenario.kind = "cone"`, [cone] and [soil]): the seed paper's
// cone meter (Table 1: cone index at 10-40 cm) as a DEM test. A cylinder bin (triangle mesh) is
// filled with the soil of [soil] by random sequential addition (dem/soil.hpp) and settles for
// cone.settle_s (or is made in lifts, [soil.lifts]: each lift filled, settled for cone.settle_s and
// compacted by a piston; dem/compaction.hpp); the surface is measured and the depth bands of
// [soil.layer] / [soil.bands] assigned by depth. A 30° cone of 20 mm base diameter on a thinner
// shaft (meshes/cone.hpp) starts cone.start_clearance_m above the surface and is pushed down at
// cone.speed_m_s.
//
// Cone index (ASABE EP542): the axial force on the cone body alone (lateral surface and base
// annulus; the shaft's friction is excluded, as the meter's load cell behind the cone does)
// divided by the base area, positive when the soil resists the push (F_z on the cone > 0 for a
// push along −z). Samples are means over depth intervals of cone.sample_depth_m of the cone
// base below the surface (ASABE references depth to the base); before the first contact the
// force is exactly zero.
//
// Pre-compaction (cone.compaction_pressure_pa > 0): after settling (after the last lift), a
// surcharge piston over the whole bin is pushed down until the bed carries the pressure, held there
// and lifted off; the piston is removed and the cone pushed into the overconsolidated bed
// (dem/compaction.hpp, dem/CONE.md).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dem/bonded_bed.hpp"
#include "dem/compaction.hpp"
#include "dem/scenarios.hpp"
#include "dem/settings.hpp"

namespace auger::dem {

struct ConeSample {
  double base_depth_m = 0;  // cone base below the surface at the interval's centre (negative above)
  double tip_depth_m = 0;   // tip below the surface
  double cone_force_n = 0;  // mean axial force on the cone, N (+ opposing the push)
  double shaft_force_n = 0;   // mean axial force on the shaft (friction), N
  double cone_index_kpa = 0;  // cone_force / base area, kPa
};

struct ConeResult {
  std::vector<ConeSample> samples;
  double surface_z_m = 0, base_area_m2 = 0, time_step_s = 0;
  std::string step_constraint;  // the key that set the contact step (ChosenStep::constraint)
  // Packing and pre-compaction (cone.compaction_pressure_pa > 0): the surface after settling
  // and after the piston, the solid fraction of the bed's core (r < 0.8 R, 20-80 % of the
  // height) after settling and before the push, the piston's highest and mean held pressure
  // (Pa) and its travel from first position to unloading (m).
  double surface_z_settled_m = 0, solid_fraction_settled = 0, solid_fraction = 0;
  double compaction_peak_pa = 0, compaction_hold_pa = 0, piston_travel_m = 0;
  std::vector<LiftResult> lifts;  // [soil.lifts], bottom first (empty without lifts)
  std::size_t particles = 0, spheres = 0, layer_spheres = 0;
  std::int64_t steps = 0;
  double settle_wall_s = 0, push_wall_s = 0, particle_steps_per_s = 0;
  double max_cone_index_kpa = 0;
  double first_contact_base_depth_m = 0;  // NaN if the cone never touched
  std::string bed_csv;   // cone.bed_csv the bed was loaded from ("" = prepared in this run)
  BondedBed bonded;      // [bonds] (bonded = false: the bed is loose)
  nlohmann::json bonds;  // bonds_summary: formed, broken by depth, Δt constraint
};

/// Δt of a cone run (choose_time_step): cone.time_step_s, or dem.time_step_fraction × the
/// smallest Rayleigh step of the soil (and layer) capped by the JKR adhesion limit
/// (dem.jkr_adhesion_steps); warns by the Hertz contact time at the push speed. `constraint`
/// names what set it.
ChosenStep cone_time_step(const ConeSettings& c);

/// One cone run (settings from read_cone, dem/settings.hpp); writes cone_profile.csv,
/// cone_index.svg (beside cone.reference_csv when given) and bed.csv (the prepared bed, which
/// cone.bed_csv reads back) into opt.out_dir unless it is empty. With cone.bed_csv the bed is
/// loaded instead of filled, settled and compacted.
ConeResult simulate_cone(const ConeSettings& c, const ScenarioOptions& opt);

/// Summary: cone_index_profile [{depth_m, cone_index_kpa}], max_cone_index_kpa, counts, timing.
nlohmann::json cone_summary(const ConeSettings& c, const ConeResult& r);

/// simulate_cone + cone_summary (the `auger run` entry).
nlohmann::json run_cone(const ConeSettings& c, const ScenarioOptions& opt);

}  // namespace auger::dem
