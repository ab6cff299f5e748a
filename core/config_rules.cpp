#include "core/config_rules.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "core/config.hpp"
#include "core/error.hpp"

namespace auger {
namespace {

using K = KeyRule::Kind;
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------- rule builders

KeyRule closed(std::string_view p, double lo, double hi) {
  return {p, K::number, lo, hi, false, false, {}, 0};
}
/// > 0 (and finite).
KeyRule positive(std::string_view p) { return {p, K::number, 0.0, kInf, true, false, {}, 0}; }
/// lo < v ≤ hi.
KeyRule above(std::string_view p, double lo, double hi) {
  return {p, K::number, lo, hi, true, false, {}, 0};
}
/// lo ≤ v < hi.
KeyRule below(std::string_view p, double lo, double hi) {
  return {p, K::number, lo, hi, false, true, {}, 0};
}
KeyRule at_least(std::string_view p, double lo) { return closed(p, lo, kInf); }
KeyRule finite(std::string_view p) { return closed(p, -kInf, kInf); }
KeyRule integer(std::string_view p, double lo, double hi) {
  return {p, K::integer, lo, hi, false, false, {}, 0};
}
KeyRule flag(std::string_view p) { return {p, K::flag, 0, 0, false, false, {}, 0}; }
KeyRule text(std::string_view p) { return {p, K::text, 0, 0, false, false, {}, 0}; }
KeyRule choice(std::string_view p, std::vector<std::string_view> words) {
  return {p, K::choice, 0, 0, false, false, std::move(words), 0};
}
KeyRule section(std::string_view p, std::string_view table) {
  return {p, K::section, 0, 0, false, false, {table}, 0};
}
KeyRule numbers(std::string_view p, double lo, double hi, std::size_t count = 0,
                bool lo_open = false) {
  return {p, K::numbers, lo, hi, lo_open, false, {}, count};
}
KeyRule bounds(std::string_view p, double lo, double hi) {
  return {p, K::bounds, lo, hi, false, false, {}, 2};
}
KeyRule choices(std::string_view p, std::vector<std::string_view> words) {
  return {p, K::choices, 0, 0, false, false, std::move(words), 0};
}
KeyRule assignments(std::string_view p) { return {p, K::assignments, 0, 0, false, false, {}, 0}; }
KeyRule schema_key(std::string_view p) { return {p, K::schema_key, 0, 0, false, false, {}, 0}; }

// Shared limits (the module readers use the same, or stricter relative ones).
constexpr double kMaxSteps = 1099511627776.0;  // 2^40
constexpr double kMaxAugerSize_m = 2.0;        // beyond any soil auger; catches mm given for m
constexpr double kMinRatio = 1e-3, kMaxRatio = 1e3;
constexpr double kMaxRayleighFractionOfImpact = 0.4;
constexpr double kMaxRun_s = 1e6;
constexpr double kMaxBudget = 100000;

std::vector<KeyRule> make_rules() {
  return {
      // [run] [output]
      integer("run.seed", 0, 4611686018427387904.0),  // 2^62
      choice("run.log_level", {"warn", "info", "debug"}),
      positive("output.snapshot_interval_s"),
      positive("output.series_interval_s"),
      flag("output.paraview"),
      flag("output.hdf5"),
      choice("scenario.kind", {"bed", "impact", "repose", "drill", "cone"}),
      // [dem]
      closed("dem.time_step_fraction", 1e-6, 1.0),
      closed("dem.jkr_adhesion_steps", 0.0, 100.0),  // dem/time_step.hpp kMaxJkrAdhesionSteps
      positive("dem.skin_m"),
      integer("dem.sort_interval_steps", 1, 1e9),
      flag("dem.contact_lanes"),
      numbers("dem.gravity_m_s2", -1e3, 1e3, 3),
      positive("dem.max_speed_m_s"),
      closed("dem.wear_coefficient", 0.0, 1.0),
      positive("dem.blade_hardness_pa"),
      integer("dem.checkpoint_interval_steps", 0, kMaxSteps),
      // [bed]
      numbers("bed.box_m", 1e-6, 1e3, 3),
      positive("bed.lattice_spacing_m"),
      numbers("bed.fill_lo_m", 0.0, 1e3, 3),
      numbers("bed.fill_hi_m", 0.0, 1e3, 3),
      positive("bed.radius_m"),
      at_least("bed.max_offset_m", 0.0),
      closed("bed.time_step_s", 0.0, 1.0),
      integer("bed.settle_steps", 0, kMaxSteps),
      integer("bed.timed_steps", 1, kMaxSteps),
      section("bed.material", "materials"),
      section("bed.pair", "pairs"),
      section("bed.wall_material", "materials"),
      above("bed.wall_restitution", 0.0, 1.0),
      at_least("bed.wall_static_friction", 0.0),
      at_least("bed.wall_rolling_friction", 0.0),
      text("bed.from_csv"),
      flag("bed.save_csv"),
      // [impact]
      choice("impact.target", {"wall", "sphere"}),
      section("impact.material", "materials"),
      section("impact.wall_material", "materials"),
      section("impact.pair", "pairs"),
      positive("impact.radius_m"),
      positive("impact.speed_m_s"),
      closed("impact.time_step_fraction", 1e-5, kMaxRayleighFractionOfImpact),
      // [repose]
      positive("repose.box_m"),
      positive("repose.plate_height_m"),
      positive("repose.fill_height_m"),
      integer("repose.bodies", 1, 1e7),
      positive("repose.rate_per_s"),
      positive("repose.radius_m"),
      numbers("repose.clump_weights", 0.0, 1e9, 4),
      closed("repose.settle_s", 0.0, 1e3),
      positive("repose.lift_speed_m_s"),
      positive("repose.lift_height_m"),
      closed("repose.after_lift_s", 0.0, 1e3),
      integer("repose.seeds", 1, 1000),
      section("repose.material", "materials"),
      section("repose.wall_material", "materials"),
      section("repose.pair", "pairs"),
      section("repose.wall_pair", "pairs"),
      positive("repose.column_width_m"),
      positive("repose.runout_m"),
      at_least("repose.lateral_margin_m", 0.0),
      closed("repose.standing_outflow_fraction", 0.0, 1.0),
      // [drill]
      closed("drill.speed_rpm", 0.0, 5000.0),
      positive("drill.feed_m_s"),
      positive("drill.depth_m"),
      closed("drill.dwell_s", 0.0, 1e3),
      closed("drill.withdraw_m_s", 0.0, 10.0),
      closed("drill.start_clearance_m", 0.0, 1.0),
      positive("drill.bin_diameter_m"),
      positive("drill.bin_height_m"),
      positive("drill.settle_s"),
      positive("drill.sample_interval_s"),
      closed("drill.time_step_s", 0.0, 1.0),
      section("drill.wall_material", "materials"),
      section("drill.wall_pair", "pairs"),
      text("drill.bed_cache_dir"),
      text("drill.bed_csv"),
      flag("drill.load_series"),
      // [soil]
      section("soil.material", "materials"),
      section("soil.pair", "pairs"),
      positive("soil.radius_m"),
      numbers("soil.clump_weights", 0.0, 1e9, 4),
      positive("soil.bed_depth_m"),
      flag("soil.level"),
      closed("soil.settled_packing", 0.05, 0.74),
      closed("soil.insertion_packing", 0.01, 0.35),
      closed("soil.psd.log_sd", 0.0, 1.0),
      closed("soil.psd.truncate_sd", 0.0, 4.0),
      closed("soil.stones.volume_fraction", 0.0, 0.5),
      positive("soil.stones.diameter_m"),
      positive("soil.stones.shear_modulus_pa"),
      closed("soil.stones.poisson_ratio", 0.0, 0.5),
      positive("soil.stones.density_kg_m3"),
      closed("soil.layer.top_depth_m", 0.0, 10.0),
      closed("soil.layer.stiffness_ratio", kMinRatio, kMaxRatio),
      closed("soil.layer.surface_energy_ratio", 0.0, kMaxRatio),
      numbers("soil.bands.top_depth_m", 0.0, 10.0),
      numbers("soil.bands.stiffness_ratio", kMinRatio, kMaxRatio),
      numbers("soil.bands.surface_energy_ratio", 0.0, kMaxRatio),
      integer("soil.lifts.count", 0, 1000),
      numbers("soil.lifts.thickness_m", 0.0, 10.0, 0, true),
      numbers("soil.lifts.pressure_pa", 0.0, 1e9),
      positive("soil.lifts.piston_speed_m_s"),
      closed("soil.lifts.hold_s", 0.0, 100.0),
      closed("soil.lifts.relax_s", 0.0, 100.0),
      closed("soil.adhesion.surface_energy_j_m2", 0.0, 1e3),
      // [bonds] (dem/bonded_bed.cpp reads them with the same limits)
      flag("bonds.enabled"),
      choices("bonds.scenarios", {"cone", "drill", "repose"}),
      positive("bonds.normal_stiffness_pa_m"),
      positive("bonds.shear_stiffness_pa_m"),
      above("bonds.radius_multiplier", 0.0, 10.0),
      positive("bonds.tensile_strength_pa"),
      positive("bonds.shear_strength_pa"),
      closed("bonds.damping_ratio", 0.0, 1.0),
      closed("bonds.softening_ratio", 1.0, 100.0),
      closed("bonds.formation_gap_ratio", -0.5, 1.0),
      positive("bonds.depth_band_m"),
      closed("bonds.steps_per_period", 4.0, 1e4),
      choice("bonds.step_bound", {"lanczos", "gershgorin"}),
      closed("bonds.healing.pressure_pa", 0.0, 1e12),
      closed("bonds.healing.time_s", 0.0, 1e3),
      above("bonds.healing.strength_ratio", 0.0, 10.0),
      positive("bonds.healing.check_interval_s"),
      above("bonds.healing.step_margin", 0.0, 1.0),
      // [materials.*] [pairs.*]
      positive("materials.*.shear_modulus_pa"),
      closed("materials.*.poisson_ratio", 0.0, 0.5),
      positive("materials.*.density_kg_m3"),
      above("pairs.*.restitution", 0.0, 1.0),
      at_least("pairs.*.static_friction", 0.0),
      at_least("pairs.*.rolling_friction", 0.0),
      at_least("pairs.*.surface_energy_j_m2", 0.0),
      choice("pairs.*.model", {"hertz_jkr", "eepa"}),
      choice("pairs.*.rolling_model", {"sds", "cdt_limited", "cdt", "edem"}),
      choice("pairs.*.jkr_break", {"edem", "lammps"}),
      choice("pairs.*.tangential_cap", {"total", "spring"}),
      below("pairs.*.eepa.plasticity_ratio", 0.0, 1.0),
      closed("pairs.*.eepa.exponent", 1.0, 2.0),
      closed("pairs.*.eepa.adhesive_exponent", 1.0, 5.0),
      closed("pairs.*.eepa.pulloff_force_n", -kInf, 0.0),
      at_least("pairs.*.eepa.surface_energy_j_m2", 0.0),
      at_least("pairs.*.eepa.loading_modulus_pa", 0.0),
      positive("pairs.*.eepa.tangential_multiplier"),
      // [cone]
      positive("cone.base_diameter_m"),
      closed("cone.included_angle_deg", 1.0, 179.0),
      positive("cone.shaft_diameter_m"),
      positive("cone.shaft_length_m"),
      positive("cone.max_edge_m"),
      positive("cone.speed_m_s"),
      positive("cone.depth_m"),
      closed("cone.start_clearance_m", 0.0, 1.0),
      positive("cone.bin_diameter_m"),
      positive("cone.bin_height_m"),
      positive("cone.settle_s"),
      positive("cone.sample_depth_m"),
      closed("cone.time_step_s", 0.0, 1.0),
      section("cone.wall_material", "materials"),
      section("cone.wall_pair", "pairs"),
      text("cone.reference_csv"),
      text("cone.bed_csv"),
      closed("cone.compaction_pressure_pa", 0.0, 1e9),
      positive("cone.compaction_speed_m_s"),
      closed("cone.compaction_hold_s", 0.0, 100.0),
      closed("cone.compaction_relax_s", 0.0, 100.0),
      // [auger] (the intersection of the ranges of meshes/auger.cpp and fem/blade.cpp)
      closed("auger.outer_diameter_m", 1e-3, kMaxAugerSize_m),
      closed("auger.shaft_diameter_m", 1e-3, kMaxAugerSize_m),
      closed("auger.pitch_m", 1e-4, kMaxAugerSize_m),
      closed("auger.pitch_end_m", 0.0, kMaxAugerSize_m),
      closed("auger.blade_thickness_m", 1e-5, kMaxAugerSize_m),
      closed("auger.turns", 0.1, 50.0),
      choice("auger.tip", {"cone", "fishtail", "flat"}),
      closed("auger.tip_length_m", 1e-4, 1.0),
      closed("auger.chord_tolerance_m", 1e-6, kMaxAugerSize_m),
      closed("auger.max_edge_m", 1e-4, kMaxAugerSize_m),
      closed("auger.shaft_extension_m", 1e-4, kMaxAugerSize_m),
      text("auger.stl_file"),
      positive("auger.stl_scale"),
      // [calibrate]
      closed("calibrate.target_angle_deg", 0.0, 90.0),
      integer("calibrate.seeds_per_point", 1, 100),
      integer("calibrate.parallel_runs", 1, 1024),
      integer("calibrate.threads_per_run", 1, 1024),
      closed("calibrate.significance", 1e-6, 0.5),
      integer("calibrate.chosen_factors", 3, 5),
      integer("calibrate.steepest_points", 2, 20),
      closed("calibrate.steepest_step_coded", 0.05, 2.0),
      integer("calibrate.centre_points", 1, 20),
      integer("calibrate.validation_runs", 1, 100),
      flag("calibrate.screen_paper_ranges"),
      choices("calibrate.responses", {"repose_angle", "cone_index"}),
      positive("calibrate.angle_uncertainty_deg"),
      positive("calibrate.angle_weight"),
      integer("calibrate.pareto_points", 2, 1001),
      text("calibrate.cone.reference_csv"),
      positive("calibrate.cone.depth_cm"),
      closed("calibrate.cone.window_min_m", 0.0, 1.0),
      closed("calibrate.cone.window_max_m", 0.0, 1.0),
      positive("calibrate.cone.weight"),
      flag("calibrate.cone.log_response"),
      assignments("calibrate.cone.set"),
      text("calibrate.factors[].name"),
      schema_key("calibrate.factors[].key"),
      finite("calibrate.factors[].low"),
      finite("calibrate.factors[].high"),
      finite("calibrate.factors[].paper_low"),
      finite("calibrate.factors[].paper_high"),
      finite("calibrate.factors[].hold"),
      finite("calibrate.factors[].limit_low"),
      finite("calibrate.factors[].limit_high"),
      choice("calibrate.factors[].scale", {"linear", "log"}),
      // [fem] [coupling]
      closed("fem.shear_modulus_pa", 1e9, 1e12),
      closed("fem.poisson_ratio", 0.0, 0.49),
      closed("fem.yield_strength_pa", 1e6, 1e10),
      closed("fem.required_safety_factor", 1.0, 100.0),
      closed("fem.pressure_pa", -1e9, 1e9),
      choice("fem.loaded_face", {"upper", "lower"}),
      integer("fem.element_degree", 1, 4),
      integer("fem.cells_radial", 1, 256),
      integer("fem.cells_per_turn", 4, 4096),
      integer("fem.cells_thickness", 1, 16),
      integer("fem.refinement", 0, 6),
      choice("fem.preconditioner", {"boomeramg", "gamg", "mumps"}),
      closed("fem.solver_tolerance", 1e-14, 1e-2),
      integer("fem.max_iterations", 1, 1e6),
      flag("fem.write_vtu"),
      flag("fem.write_maps"),
      choice("coupling.load_window", {"peak_torque", "mean", "envelope"}),
      closed("coupling.window_start_s", 0.0, kMaxRun_s),
      closed("coupling.window_end_s", 0.0, kMaxRun_s),
      closed("coupling.wear_allowance_m", 1e-6, 0.1),
      closed("coupling.holes_per_run", 1e-6, 1e6),
      // [optimize]
      integer("optimize.budget", 1, kMaxBudget),
      integer("optimize.initial_points", 0, kMaxBudget),
      integer("optimize.batch_size", 1, 1024),
      choice("optimize.surrogate", {"auto", "quadratic", "gp"}),
      closed("optimize.trust_radius", 1e-6, 1.0),
      closed("optimize.trust_radius_min", 1e-9, 1.0),
      closed("optimize.trust_radius_max", 1e-6, 1.0),
      closed("optimize.shrink_factor", 0.01, 0.99),
      closed("optimize.expand_factor", 1.0, 10.0),
      closed("optimize.ratio_poor", 0.0, 1.0),
      closed("optimize.ratio_good", 0.0, 10.0),
      closed("optimize.tolerance", 1e-9, 1.0),
      closed("optimize.penalty", 0.0, 1e9),
      integer("optimize.seed", -1, 9223372036854775807.0),
      choice("optimize.objective", {"mean_power", "peak_power", "energy_per_hole"}),
      positive("optimize.max_time_per_hole_s"),
      closed("optimize.required_holes", 1.0, 1e12),
      positive("optimize.hole_diameter_m"),
      flag("optimize.verify_optimum"),
      positive("optimize.*.lower"),
      positive("optimize.*.upper"),
      flag("optimize.*.fixed"),
      positive("optimize.*.value"),
      assignments("optimize.evaluation.set"),
      // [gap]
      text("gap.run_cache_dir"),
      closed("gap.steady_after_turns", 0.0, 20.0),
      integer("gap.min_phase_samples", 2, 1e6),
      closed("gap.relative_floor", 1e-6, 1.0),
      integer("gap.folds", 0, 1e6),
      closed("gap.significance", 1e-6, 0.5),
      closed("gap.min_explained_shrink", 0.0, 1.0),
      closed("gap.confidence", 0.5, 0.9999),
      at_least("gap.profile_bin_m", 0.0),
      at_least("gap.slope_band_m", 0.0),
      positive("gap.spike_window_s"),
      at_least("gap.spike_threshold", 0.0),
      positive("gap.spike_rate_floor_per_m"),
      at_least("gap.max_lag_s", 0.0),
      positive("gap.lag_scale_s"),
      flag("gap.phase_statistics"),
      bounds("gap.model.scale", 1e-3, 1e3),
      bounds("gap.model.depth_trend", -0.99, 0.99),
      closed("gap.max_realisation_scatter", 0.0, 1e6),
      flag("gap.*.consider"),
      bounds("gap.drivetrain.c0_nm", 0.0, 1e4),
      bounds("gap.drivetrain.c1_nm_per_rpm", 0.0, 1e3),
      bounds("gap.sensor.tau_s", 0.0, 10.0),
      bounds("gap.sensor.delay_s", 0.0, 10.0),
      bounds("gap.stones.volume_fraction", 0.0, 0.5),
      bounds("gap.stones.diameter_m", 0.0, 1.0),
      bounds("gap.layers.top_depth_m", 0.0, 10.0),
      bounds("gap.stones.shear_modulus_pa", 1e3, 1e12),
      bounds("gap.layers.compaction_pressure_pa", 0.0, 1e8),
      bounds("gap.layers.surface_energy_ratio", 1e-3, 1e3),
      bounds("gap.psd.log_sd", 0.0, 1.0),
      bounds("gap.adhesion.surface_energy_j_m2", 0.0, 1e3),
      integer("gap.surrogate.levels", 0, 9),
      integer("gap.selftest.trials", 1, 1000),
      integer("gap.selftest.controls", 0, 1000),
      integer("gap.selftest.missets", 0, 1000),
      closed("gap.selftest.misset_friction", 0.0, 0.9),
      closed("gap.selftest.noise_fraction", 0.0, 0.5),
      closed("gap.selftest.min_strength", 0.0, 0.95),
  };
}

// ---------------------------------------------------------------- matching and checking

std::vector<std::string_view> split(std::string_view key) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= key.size(); ++i) {
    if (i == key.size() || key[i] == '.') {
      out.push_back(key.substr(start, i - start));
      start = i + 1;
    }
  }
  return out;
}

}  // namespace

bool key_matches(std::string_view pattern, std::string_view key) {
  const auto p = split(pattern), k = split(key);
  if (p.size() != k.size()) return false;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p[i] != "*" && p[i] != k[i]) return false;
  return true;
}

namespace {

/// The built-in schema, parsed once (not through Config, which checks its rules with this).
const toml::table& schema() {
  static const toml::table t =
      toml::parse(default_config_text(), std::string_view("built-in default"));
  return t;
}

std::string number_text(double v) { return fmt::format("{}", v); }

bool in_range(const KeyRule& r, double v) {
  if (!std::isfinite(v)) return false;
  if (r.lo_open ? !(v > r.lo) : !(v >= r.lo)) return false;
  if (r.hi_open ? !(v < r.hi) : !(v <= r.hi)) return false;
  return true;
}

std::optional<double> as_number(const toml::node& n) {
  if (auto f = n.as_floating_point()) return f->get();
  if (auto i = n.as_integer()) return static_cast<double>(i->get());
  return std::nullopt;
}

std::string quoted_list(const std::vector<std::string_view>& words) {
  std::string list;
  for (auto w : words) list += (list.empty() ? "" : ", ") + fmt::format("\"{}\"", w);
  return list;
}

/// Check one leaf `key` of `cfg` (relative to it) against `r`.
void check(const Config& cfg, const KeyRule& r, const std::string& key) {
  const toml::node& n = *cfg.table().at_path(key).node();
  auto fail = [&] { cfg.fail(key, r.expected()); };
  switch (r.kind) {
    case K::number: {
      const auto v = as_number(n);
      if (!v || !in_range(r, *v)) fail();
      return;
    }
    case K::integer: {
      const auto* i = n.as_integer();
      if (i == nullptr || static_cast<double>(i->get()) < r.lo ||
          static_cast<double>(i->get()) > r.hi)
        fail();
      return;
    }
    case K::flag:
      if (!n.is_boolean()) fail();
      return;
    case K::text:
      if (!n.is_string()) fail();
      return;
    case K::choice: {
      const auto* s = n.as_string();
      if (s == nullptr) fail();
      for (auto w : r.words)
        if (w == s->get()) return;
      fail();
      return;
    }
    case K::section: {
      const auto* s = n.as_string();
      if (s == nullptr) fail();
      const toml::node* t = cfg.table().at_path(r.words.at(0)).node();
      if (t == nullptr || !t->is_table() || !t->as_table()->get(s->get()) ||
          !t->as_table()->get(s->get())->is_table())
        fail();
      return;
    }
    case K::numbers:
    case K::bounds: {
      const auto* a = n.as_array();
      if (a == nullptr || (r.count != 0 && a->size() != r.count)) fail();
      std::vector<double> v;
      for (auto&& el : *a) {
        const auto x = as_number(el);
        if (!x || !in_range(r, *x)) fail();
        v.push_back(*x);
      }
      if (r.kind == K::bounds && !(v[0] < v[1])) fail();
      return;
    }
    case K::choices: {
      const auto* a = n.as_array();
      if (a == nullptr) fail();
      for (auto&& el : *a) {
        const auto* s = el.as_string();
        bool ok = false;
        for (auto w : r.words) ok = ok || (s != nullptr && w == s->get());
        if (!ok) fail();
      }
      return;
    }
    case K::assignments: {
      const auto* a = n.as_array();
      if (a == nullptr) fail();
      for (auto&& el : *a) {
        const auto* s = el.as_string();
        if (s == nullptr) fail();
        const std::string& text = s->get();
        const auto eq = text.find('=');
        std::string target = text.substr(0, eq == std::string::npos ? 0 : eq);
        while (!target.empty() && target.back() == ' ') target.pop_back();
        if (eq == std::string::npos || target.empty() || !schema().at_path(target))
          cfg.fail(key,
                   fmt::format(
                       "an array of \"section.key=value\" strings naming keys of the configuration "
                       "(not \"{}\")",
                       text));
      }
      return;
    }
    case K::schema_key: {
      const auto* s = n.as_string();
      if (s == nullptr) fail();
      const auto target = schema().at_path(s->get());
      if (!target || !(target.is_floating_point() || target.is_integer())) fail();
      return;
    }
  }
}

void collect(const toml::table& t, const std::string& prefix, std::vector<std::string>& out) {
  for (auto&& [k, v] : t) {
    const std::string key =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = v.as_table()) {
      collect(*sub, key, out);
    } else if (const auto* a = v.as_array(); a != nullptr && !a->empty() && a->get(0)->is_table()) {
      std::vector<std::string> element_keys;
      for (auto&& el : *a)
        if (const auto* et = el.as_table()) collect(*et, key + "[]", element_keys);
      for (auto& e : element_keys)
        if (std::find(out.begin(), out.end(), e) == out.end()) out.push_back(std::move(e));
    } else {
      out.push_back(key);
    }
  }
}

}  // namespace

std::string KeyRule::expected() const {
  const auto range = [&] {
    if (lo == 0.0 && lo_open && hi == kInf) return std::string("positive");
    if (hi == kInf) return fmt::format("{} {}", lo_open ? ">" : "≥", number_text(lo));
    if (lo == -kInf) return fmt::format("{} {}", hi_open ? "<" : "≤", number_text(hi));
    return fmt::format("in {}{}, {}{}", lo_open ? "(" : "[", number_text(lo), number_text(hi),
                       hi_open ? ")" : "]");
  };
  switch (kind) {
    case K::number:
      if (lo == -kInf && hi == kInf) return "a finite number";
      return range() == "positive" ? "a positive number" : "a number " + range();
    case K::integer:
      return fmt::format("an integer in [{}, {}]", number_text(lo), number_text(hi));
    case K::flag:
      return "true or false";
    case K::text:
      return "a string";
    case K::choice:
      return "one of " + quoted_list(words);
    case K::section:
      return fmt::format("the name of a [{}.<name>] section", words.at(0));
    case K::numbers:
      return fmt::format(
          "{} numbers{}",
          count == 0 ? std::string("an array of") : fmt::format("an array of {}", count),
          range() == "positive" ? ", each positive" : ", each " + range());
    case K::bounds:
      return fmt::format("two bounds [lower, upper] with lower < upper, each {}", range());
    case K::choices:
      return "an array of strings, each one of " + quoted_list(words);
    case K::assignments:
      return "an array of \"section.key=value\" strings";
    case K::schema_key:
      return "a numeric key of the configuration, e.g. pairs.soil_soil.restitution";
  }
  return "";
}

const std::vector<KeyRule>& key_rules() {
  static const std::vector<KeyRule> rules = make_rules();
  return rules;
}

const KeyRule* rule_for(std::string_view key) {
  for (const auto& r : key_rules())
    if (key_matches(r.pattern, key)) return &r;
  return nullptr;
}

std::vector<std::string> leaf_keys(const toml::table& t) {
  std::vector<std::string> out;
  collect(t, "", out);
  return out;
}

void check_key_rules(const Config& cfg) {
  for (const auto& key : leaf_keys(cfg.table())) {
    const KeyRule* r = rule_for(key);
    if (r == nullptr)
      throw std::logic_error(
          fmt::format("config key '{}' has no rule in core/config_rules.cpp", key));
    const auto cut = key.find("[]");
    if (cut == std::string::npos) {
      check(cfg, *r, key);
      continue;
    }
    // An element key of an array of tables: check it in every element that has it.
    const std::string array_key = key.substr(0, cut), element_key = key.substr(cut + 3);
    for (std::size_t i = 0; i < cfg.array_size(array_key); ++i) {
      const Config e = cfg.element(array_key, i);
      if (e.has(element_key)) check(e, *r, element_key);
    }
  }
}

}  // namespace auger
