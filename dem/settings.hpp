#pragma once
// Typed settings of the DEM scenarios, each read once from the configuration (the deal.II
// tutorial `Parameters` pattern): a struct per scenario with a read_* function that checks every
// value and the relations between keys and throws the project's one-line InputError (file, key,
// value, what was expected). `auger run` reads them at the command boundary (run_scenario), a
// study right after it makes the config of a run (gap/dem_simulator.cpp, apps/cmd_calibrate.cpp);
// the scenario bodies, the time-step rule, the bed builder and the output take these structs and
// never see the Config, so a value cannot be read twice with two different results.
//
// Where each section is read (docs/ARCHITECTURE.md "Configuration"):
//   [dem]               DemSettings    read_dem        dem/settings.cpp
//   [output]            OutputSettings read_output     dem/settings.cpp
//   [bed]               BedSettings    read_bed        dem/settings.cpp
//   [drill]             DrillSettings  read_drill      dem/settings.cpp
//   [cone]              ConeSettings   read_cone       dem/settings.cpp
//   [repose]            ReposeSettings read_repose     dem/settings.cpp
//   [impact]            ImpactSpec     read_impact     dem/scenarios.cpp
//   [soil]              SoilSpec       read_soil       dem/soil.cpp
//   [materials.<name>]  Material       read_material   dem/materials.cpp
//   [pairs.<name>]      PairProperties read_pair       dem/materials.cpp
//   [bonds]             BondConfig     read_bonds      dem/bonded_bed.cpp
//   [auger]             AugerGeometry  read_auger      meshes/auger.cpp
#include <cstdint>
#include <string>

#include "dem/bonded_bed.hpp"
#include "dem/materials.hpp"
#include "dem/run_settings.hpp"
#include "dem/soil.hpp"
#include "meshes/auger.hpp"
#include "meshes/cone.hpp"

namespace auger {
class Config;
}

namespace auger::dem {

/// `scenario.kind = "bed"`: the peer soil bed of bench/peers ([bed]).
struct BedSettings {
  Vector3 box_m, fill_lo_m, fill_hi_m;
  double radius_m = 0;
  Material soil, wall;
  PairProperties soil_pair;
  PairProperties wall_pair;  // bed.wall_restitution, wall_static_friction, wall_rolling_friction
  double time_step_s = 0;    // bed.time_step_s (0: the [dem] rule)
  std::string from_csv;      // bed.from_csv ("" = the lattice below)
  double lattice_spacing_m = 0, max_offset_m = 0;
  std::int64_t settle_steps = 0, timed_steps = 1;
  bool save_csv = false;
  RunSettings run;
};
BedSettings read_bed(const Config& cfg);

/// `scenario.kind = "drill"` ([drill], its soil, auger, walls and bonds).
struct DrillSettings {
  double speed_rpm = 0, feed_m_s = 0, depth_m = 0, dwell_s = 0, withdraw_m_s = 0;
  double clearance_m = 0;  // drill.start_clearance_m
  double bin_diameter_m = 0, bin_radius_m = 0, bin_height_m = 0;
  double settle_s = 0, sample_s = 0;          // drill.settle_s, drill.sample_interval_s
  double time_step_s = 0;                     // drill.time_step_s (0: the [dem] rule)
  std::string wall_material, wall_pair_name;  // the names drill.wall_material / wall_pair give
  Material wall;
  PairProperties wall_pair;
  std::string cache_dir, bed_csv;  // drill.bed_cache_dir, drill.bed_csv
  bool load_series = false;
  SoilSpec soil;
  BondConfig bonds;
  meshes::AugerGeometry auger;
  RunSettings run;
  /// [soil], [materials], [pairs] and [dem] as TOML text: the part of the bed cache's key that
  /// the sections give (dem/scenario_drill.cpp bed_key_text).
  std::string bed_sections_toml;
};
DrillSettings read_drill(const Config& cfg);

/// `scenario.kind = "cone"` ([cone], its soil, walls and bonds).
struct ConeSettings {
  meshes::ConeGeometry geometry;
  double speed_m_s = 0, depth_m = 0, clearance_m = 0, bin_radius_m = 0, bin_height_m = 0;
  double settle_s = 0, sample_depth_m = 0;
  double time_step_s = 0;  // cone.time_step_s (0: the [dem] rule)
  double compaction_pa = 0, compaction_relax_s = 0, compaction_hold_s = 0, compaction_speed_m_s = 0;
  Material wall;
  PairProperties wall_pair;
  std::string reference_csv;
  std::string bed_csv;  // a prepared bed to start from ("" = fill, settle and compact one)
  SoilSpec soil;
  BondConfig bonds;
  RunSettings run;
};
ConeSettings read_cone(const Config& cfg);

/// `scenario.kind = "repose"` ([repose]).
struct ReposeSettings {
  double box_m = 0, plate_height_m = 0, fill_height_m = 0, radius_m = 0, rate_per_s = 0;
  std::int64_t bodies = 0;
  std::vector<double> clump_weights;
  double settle_s = 0, lift_speed_m_s = 0, lift_height_m = 0, after_lift_s = 0;
  double column_width_m = 0, runout_m = 0, lateral_margin_m = 0, standing_outflow_fraction = 0;
  int seeds = 1;
  Material soil, steel;
  PairProperties soil_pair, wall_pair;
  RunSettings run;
  BondConfig bonds;  // the heap is poured unbonded; with "repose" in bonds.scenarios it may heal
};
ReposeSettings read_repose(const Config& cfg);

}  // namespace auger::dem
