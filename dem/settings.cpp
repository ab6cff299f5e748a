// The readers of the DEM scenarios' settings (dem/settings.hpp, dem/run_settings.hpp): the one
// place of the scenario layer that reads the Config.
#include "dem/settings.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/config.hpp"

namespace auger::dem {
namespace {

constexpr double kMinConeWallGapDiameters =
    2.0;  // the cone must clear the wall by two particle diameters

Vector3 read_vector3(const Config& cfg, const std::string& key, double lo, double hi) {
  const auto v = cfg.numbers(key, lo, hi);
  if (v.size() != 3) cfg.fail(key, "three numbers [x, y, z]");
  return {v[0], v[1], v[2]};
}

/// Interaction properties of the bed walls: the peer case gives them directly (no cohesion).
PairProperties bed_wall_pair(const Config& cfg) {
  PairProperties p;
  p.restitution = cfg.number("bed.wall_restitution", 0.0, 1.0);
  if (!(p.restitution > 0)) cfg.fail("bed.wall_restitution", "a restitution in (0, 1]");
  p.static_friction = cfg.number("bed.wall_static_friction", 0.0, HUGE_VAL);
  p.rolling_friction = cfg.number("bed.wall_rolling_friction", 0.0, HUGE_VAL);
  p.surface_energy_j_m2 = 0;
  return p;
}

}  // namespace

SimulationSettings DemSettings::engine(double dt_s) const {
  SimulationSettings s;
  s.time_step_s = dt_s;
  s.gravity_m_s2 = gravity_m_s2;
  s.skin_m = skin_m;
  s.sort_interval_steps = sort_interval_steps;
  s.contact_lanes = contact_lanes;
  s.max_speed_m_s = max_speed_m_s;
  s.wear_coefficient_1_pa = wear_coefficient / blade_hardness_pa;  // Archard W = K / H
  return s;
}

DemSettings read_dem(const Config& cfg) {
  DemSettings d;
  d.gravity_m_s2 = read_vector3(cfg, "dem.gravity_m_s2", -1e3, 1e3);
  d.skin_m = cfg.positive("dem.skin_m");
  d.sort_interval_steps = static_cast<int>(cfg.integer("dem.sort_interval_steps", 1, 1000000000));
  d.contact_lanes = cfg.boolean("dem.contact_lanes");
  d.max_speed_m_s = cfg.positive("dem.max_speed_m_s");
  d.wear_coefficient = cfg.number("dem.wear_coefficient", 0.0, 1.0);
  d.blade_hardness_pa = cfg.positive("dem.blade_hardness_pa");
  d.step.fraction = cfg.number("dem.time_step_fraction", 1e-6, 1.0);
  d.step.jkr_adhesion_steps = cfg.number("dem.jkr_adhesion_steps", 0.0, kMaxJkrAdhesionSteps);
  d.checkpoint_interval_steps =
      cfg.integer("dem.checkpoint_interval_steps", 0, std::int64_t{1} << 40);
  return d;
}

OutputSettings read_output(const Config& cfg) {
  OutputSettings o;
  o.snapshot_interval_s = cfg.positive("output.snapshot_interval_s");
  o.series_interval_s = cfg.positive("output.series_interval_s");
  o.paraview = cfg.boolean("output.paraview");
  o.hdf5 = cfg.boolean("output.hdf5");
  return o;
}

RunSettings read_run_settings(const Config& cfg) {
  return RunSettings{read_dem(cfg), read_output(cfg), cfg.to_toml()};
}

// ------------------------------------------------------------------ [bed]
BedSettings read_bed(const Config& cfg) {
  BedSettings b;
  b.box_m = read_vector3(cfg, "bed.box_m", 1e-6, 1e3);
  b.radius_m = cfg.positive("bed.radius_m");
  b.soil = read_material(cfg, cfg.string("bed.material"));
  b.soil_pair = read_pair(cfg, cfg.string("bed.pair"));
  b.wall = read_material(cfg, cfg.string("bed.wall_material"));
  b.time_step_s = cfg.number("bed.time_step_s", 0.0, 1.0);
  b.fill_lo_m = read_vector3(cfg, "bed.fill_lo_m", 0.0, 1e3);
  b.fill_hi_m = read_vector3(cfg, "bed.fill_hi_m", 0.0, 1e3);
  b.run = read_run_settings(cfg);
  b.wall_pair = bed_wall_pair(cfg);
  b.from_csv = cfg.string("bed.from_csv");
  if (b.from_csv.empty()) {  // the lattice is not read when the bed comes from a file
    b.lattice_spacing_m = cfg.positive("bed.lattice_spacing_m");
    b.max_offset_m = cfg.number("bed.max_offset_m", 0.0, 0.5 * b.lattice_spacing_m);
  }
  b.settle_steps = cfg.integer("bed.settle_steps", 0, std::int64_t{1} << 40);
  b.timed_steps = cfg.integer("bed.timed_steps", 1, std::int64_t{1} << 40);
  b.save_csv = cfg.boolean("bed.save_csv");
  return b;
}

// ------------------------------------------------------------------ [drill]
DrillSettings read_drill(const Config& cfg) {
  DrillSettings d;
  d.speed_rpm = cfg.number("drill.speed_rpm", 0.0, 5000.0);
  d.feed_m_s = cfg.positive("drill.feed_m_s");
  d.depth_m = cfg.positive("drill.depth_m");
  d.dwell_s = cfg.number("drill.dwell_s", 0.0, 1e3);
  d.withdraw_m_s = cfg.number("drill.withdraw_m_s", 0.0, 10.0);
  d.clearance_m = cfg.number("drill.start_clearance_m", 0.0, 1.0);
  d.bin_diameter_m = cfg.positive("drill.bin_diameter_m");
  d.bin_radius_m = 0.5 * d.bin_diameter_m;
  d.bin_height_m = cfg.positive("drill.bin_height_m");
  d.settle_s = cfg.positive("drill.settle_s");
  d.sample_s = cfg.positive("drill.sample_interval_s");
  d.wall_material = cfg.string("drill.wall_material");
  d.wall = read_material(cfg, d.wall_material, "drill.wall_material");
  d.wall_pair_name = cfg.string("drill.wall_pair");
  d.wall_pair = read_pair(cfg, d.wall_pair_name, "drill.wall_pair");
  d.cache_dir = cfg.string("drill.bed_cache_dir");
  d.bed_csv = cfg.string("drill.bed_csv");
  d.load_series = cfg.boolean("drill.load_series");
  d.soil = read_soil(cfg);
  d.bonds = read_bonds(cfg);
  d.auger = meshes::read_auger(cfg);
  if (!(d.auger.outer_radius_m() < d.bin_radius_m - 4 * d.soil.radius_m))
    cfg.fail_relation(
        "drill.bin_diameter_m",
        fmt::format("a bin wider than the auger (Ø{} m) by at least four particle diameters",
                    d.auger.outer_diameter_m),
        "soil.radius_m",
        fmt::format("a radius below (bin radius − auger radius) / 4 = {} m",
                    (d.bin_radius_m - d.auger.outer_radius_m()) / 4));
  if (!(d.depth_m < d.soil.bed_depth_m))
    cfg.fail_relation(
        "drill.depth_m", fmt::format("a depth less than soil.bed_depth_m = {}", d.soil.bed_depth_m),
        "soil.bed_depth_m", fmt::format("a bed deeper than drill.depth_m = {}", d.depth_m));
  d.time_step_s = cfg.number("drill.time_step_s", 0.0, 1.0);
  d.run = read_run_settings(cfg);
  std::ostringstream o;
  for (const char* section : {"soil", "materials", "pairs", "dem"})
    if (const auto* t = cfg.table()[section].as_table()) o << "[" << section << "]\n" << *t << "\n";
  d.bed_sections_toml = o.str();
  return d;
}

// ------------------------------------------------------------------ [cone]
ConeSettings read_cone(const Config& cfg) {
  ConeSettings c;
  c.geometry.base_diameter_m = cfg.positive("cone.base_diameter_m");
  c.geometry.included_angle_deg = cfg.number("cone.included_angle_deg", 1.0, 179.0);
  c.geometry.shaft_diameter_m = cfg.positive("cone.shaft_diameter_m");
  if (!(c.geometry.shaft_diameter_m < c.geometry.base_diameter_m))
    cfg.fail("cone.shaft_diameter_m",
             fmt::format("a diameter below cone.base_diameter_m = {}", c.geometry.base_diameter_m));
  c.geometry.shaft_length_m = cfg.positive("cone.shaft_length_m");
  c.geometry.max_edge_m = cfg.positive("cone.max_edge_m");
  c.speed_m_s = cfg.positive("cone.speed_m_s");
  c.depth_m = cfg.positive("cone.depth_m");
  c.clearance_m = cfg.number("cone.start_clearance_m", 0.0, 1.0);
  c.bin_radius_m = 0.5 * cfg.positive("cone.bin_diameter_m");
  c.bin_height_m = cfg.positive("cone.bin_height_m");
  c.settle_s = cfg.positive("cone.settle_s");
  c.sample_depth_m = cfg.positive("cone.sample_depth_m");
  c.compaction_pa = cfg.number("cone.compaction_pressure_pa", 0.0, 1e9);
  c.compaction_relax_s = cfg.number("cone.compaction_relax_s", 0.0, 100.0);
  c.compaction_hold_s = cfg.number("cone.compaction_hold_s", 0.0, 100.0);
  c.compaction_speed_m_s = cfg.positive("cone.compaction_speed_m_s");
  c.wall = read_material(cfg, cfg.string("cone.wall_material"), "cone.wall_material");
  c.wall_pair = read_pair(cfg, cfg.string("cone.wall_pair"), "cone.wall_pair");
  c.reference_csv = cfg.string("cone.reference_csv");
  c.bed_csv = cfg.string("cone.bed_csv");
  if (!c.bed_csv.empty() && !std::filesystem::is_regular_file(c.bed_csv))
    cfg.fail("cone.bed_csv", "an existing bed CSV (a cone run's bed.csv, or x,y,z,radius columns)");
  c.soil = read_soil(cfg);
  c.bonds = read_bonds(cfg);
  const double rmax = std::max(c.soil.max_soil_radius_m(), c.soil.radius_m);
  if (!(0.5 * c.geometry.base_diameter_m + kMinConeWallGapDiameters * 2 * rmax < c.bin_radius_m))
    cfg.fail("cone.bin_diameter_m",
             fmt::format("a bin wider than the cone (Ø{} m) by at least {} particle diameters",
                         c.geometry.base_diameter_m, 2 * kMinConeWallGapDiameters));
  if (!(c.depth_m + c.geometry.height_m() < c.soil.bed_depth_m))
    cfg.fail("cone.depth_m",
             fmt::format("a base depth with the tip (cone height {:.4g} m) above the bin floor: "
                         "less than soil.bed_depth_m − {:.4g} = {:.4g}",
                         c.geometry.height_m(), c.geometry.height_m(),
                         c.soil.bed_depth_m - c.geometry.height_m()));
  c.time_step_s = cfg.number("cone.time_step_s", 0.0, 1.0);
  c.run = read_run_settings(cfg);
  return c;
}

// ------------------------------------------------------------------ [repose]
ReposeSettings read_repose(const Config& cfg) {
  ReposeSettings s;
  s.box_m = cfg.positive("repose.box_m");
  s.plate_height_m = cfg.positive("repose.plate_height_m");
  s.fill_height_m = cfg.positive("repose.fill_height_m");
  s.radius_m = cfg.positive("repose.radius_m");
  if (!(s.radius_m < 0.25 * s.box_m))
    cfg.fail("repose.radius_m",
             fmt::format("a radius under a quarter of repose.box_m = {}", s.box_m));
  if (!(s.fill_height_m > 4 * s.radius_m))
    cfg.fail("repose.fill_height_m", "more than two particle diameters");
  s.rate_per_s = cfg.positive("repose.rate_per_s");
  s.bodies = cfg.integer("repose.bodies", 1, 10'000'000);
  s.clump_weights = cfg.numbers("repose.clump_weights", 0.0, 1e9);
  double wsum = 0;
  for (double w : s.clump_weights) wsum += w;
  if (s.clump_weights.size() != 4 || !(wsum > 0))
    cfg.fail("repose.clump_weights",
             "four non-negative weights (1-, 2-, 3-, 4-sphere clumps), not all zero");
  s.settle_s = cfg.number("repose.settle_s", 0.0, 1e3);
  s.lift_speed_m_s = cfg.positive("repose.lift_speed_m_s");
  s.lift_height_m = cfg.positive("repose.lift_height_m");
  s.after_lift_s = cfg.number("repose.after_lift_s", 0.0, 1e3);
  s.column_width_m = cfg.positive("repose.column_width_m");
  s.runout_m = cfg.positive("repose.runout_m");
  s.lateral_margin_m = cfg.number("repose.lateral_margin_m", 0.0, 0.49 * s.box_m);
  s.standing_outflow_fraction = cfg.number("repose.standing_outflow_fraction", 0.0, 1.0);
  s.soil = read_material(cfg, cfg.string("repose.material"), "repose.material");
  s.steel = read_material(cfg, cfg.string("repose.wall_material"), "repose.wall_material");
  s.soil_pair = read_pair(cfg, cfg.string("repose.pair"), "repose.pair");
  s.wall_pair = read_pair(cfg, cfg.string("repose.wall_pair"), "repose.wall_pair");
  s.seeds = static_cast<int>(cfg.integer("repose.seeds", 1, 1000));
  s.run = read_run_settings(cfg);
  s.bonds = read_bonds(cfg);
  return s;
}

}  // namespace auger::dem
