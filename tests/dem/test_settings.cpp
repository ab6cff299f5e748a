// The typed settings of the DEM scenarios (dem/settings.hpp, dem/run_settings.hpp): each reader
// reads every key of its section (the key lists below must cover the built-in schema's section,
// so a key added to default.toml without a field fails here), refuses a bad value with the
// one-line message (file, key, value, what was expected), and a run takes its values from the
// settings alone, not from the config they were read from.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/config_rules.hpp"
#include "core/error.hpp"
#include "dem/scenario_drill.hpp"
#include "dem/settings.hpp"
#include "tests/dem/support_cases.hpp"

namespace auger::dem {
namespace {

/// One key of a section: its assignment (a value other than the default) and the check that the
/// settings carry it.
template <class S>
struct KeyCase {
  std::string key, value;
  std::function<bool(const S&)> holds;
};

/// The leaf keys of [section] in the built-in schema (sub-tables excluded).
std::set<std::string> schema_keys(const std::string& section) {
  std::set<std::string> out;
  for (const std::string& k : leaf_keys(Config::defaults().table()))
    if (k.rfind(section + ".", 0) == 0 && k.find('.', section.size() + 1) == std::string::npos)
      out.insert(k);
  return out;
}

/// Every case's value set at once (a TOML file, so messages name "t.toml"), read by `read`, and
/// each case's check; the cases must name every key of the section.
template <class S>
void expect_every_key_read(const std::string& section, const std::vector<KeyCase<S>>& cases,
                           const std::function<S(const Config&)>& read,
                           const std::string& extra_toml = "") {
  std::set<std::string> covered;
  std::string toml = extra_toml + "[" + section + "]\n";
  for (const auto& c : cases) {
    covered.insert(c.key);
    toml += c.key.substr(section.size() + 1) + " = " + c.value + "\n";
  }
  EXPECT_EQ(covered, schema_keys(section)) << "a key of [" << section << "] has no case";
  const S s = read(Config::from_string(toml, "t.toml"));
  for (const auto& c : cases) EXPECT_TRUE(c.holds(s)) << c.key << " = " << c.value;
}

/// The message of the InputError `f` throws ("" when it throws none).
std::string input_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(DemSettings, ReadDemReadsEveryKeyAndMakesTheEngineSettings) {
  const std::vector<KeyCase<DemSettings>> cases{
      {"dem.time_step_fraction", "0.2", [](auto& s) { return s.step.fraction == 0.2; }},
      {"dem.jkr_adhesion_steps", "5.0", [](auto& s) { return s.step.jkr_adhesion_steps == 5.0; }},
      {"dem.skin_m", "0.001", [](auto& s) { return s.skin_m == 0.001; }},
      {"dem.sort_interval_steps", "77", [](auto& s) { return s.sort_interval_steps == 77; }},
      {"dem.contact_lanes", "false", [](auto& s) { return !s.contact_lanes; }},
      {"dem.gravity_m_s2", "[1.0, 2.0, -3.0]",
       [](auto& s) { return s.gravity_m_s2 == Vector3(1, 2, -3); }},
      {"dem.max_speed_m_s", "12.0", [](auto& s) { return s.max_speed_m_s == 12.0; }},
      {"dem.wear_coefficient", "0.002", [](auto& s) { return s.wear_coefficient == 0.002; }},
      {"dem.blade_hardness_pa", "2.0e9", [](auto& s) { return s.blade_hardness_pa == 2e9; }},
      {"dem.checkpoint_interval_steps", "500",
       [](auto& s) { return s.checkpoint_interval_steps == 500; }},
  };
  expect_every_key_read<DemSettings>("dem", cases, read_dem);
  const DemSettings d = read_dem(Config::from_string("[dem]\nskin_m = 0.001\n", "t.toml"));
  const SimulationSettings e = d.engine(3e-5);
  EXPECT_EQ(e.time_step_s, 3e-5);
  EXPECT_EQ(e.skin_m, 0.001);
  EXPECT_TRUE(e.contact_lanes);
  EXPECT_FALSE(read_dem(Config::from_string("[dem]\ncontact_lanes = false\n", "t.toml"))
                   .engine(3e-5)
                   .contact_lanes);
  EXPECT_EQ(e.wear_coefficient_1_pa, d.wear_coefficient / d.blade_hardness_pa);  // Archard K / H
  const std::string m =
      input_error([] { read_dem(Config::from_string("[dem]\nskin_m = 0\n", "t.toml")); });
  EXPECT_NE(m.find("t.toml: dem.skin_m = 0: expected"), std::string::npos) << m;
}

TEST(OutputSettings, ReadOutputReadsEveryKey) {
  const std::vector<KeyCase<OutputSettings>> cases{
      {"output.snapshot_interval_s", "0.5", [](auto& s) { return s.snapshot_interval_s == 0.5; }},
      {"output.series_interval_s", "0.25", [](auto& s) { return s.series_interval_s == 0.25; }},
      {"output.paraview", "false", [](auto& s) { return !s.paraview; }},
      {"output.hdf5", "false", [](auto& s) { return !s.hdf5; }},
  };
  expect_every_key_read<OutputSettings>("output", cases, read_output);
  const std::string m = input_error(
      [] { read_output(Config::from_string("[output]\nseries_interval_s = -1.0\n", "t.toml")); });
  EXPECT_NE(m.find("t.toml: output.series_interval_s = -1: expected"), std::string::npos) << m;
}

TEST(BedSettings, ReadBedReadsEveryKeyAndRefusesAnOffsetOverHalfTheSpacing) {
  const std::vector<KeyCase<BedSettings>> cases{
      {"bed.box_m", "[0.2, 0.1, 0.3]", [](auto& s) { return s.box_m == Vector3(0.2, 0.1, 0.3); }},
      {"bed.lattice_spacing_m", "0.005", [](auto& s) { return s.lattice_spacing_m == 0.005; }},
      {"bed.fill_lo_m", "[0.003, 0.003, 0.003]",
       [](auto& s) { return s.fill_lo_m == Vector3(0.003, 0.003, 0.003); }},
      {"bed.fill_hi_m", "[0.09, 0.09, 0.15]",
       [](auto& s) { return s.fill_hi_m == Vector3(0.09, 0.09, 0.15); }},
      {"bed.radius_m", "0.0021", [](auto& s) { return s.radius_m == 0.0021; }},
      {"bed.max_offset_m", "0.0002", [](auto& s) { return s.max_offset_m == 0.0002; }},
      {"bed.time_step_s", "5.0e-5", [](auto& s) { return s.time_step_s == 5e-5; }},
      {"bed.settle_steps", "12", [](auto& s) { return s.settle_steps == 12; }},
      {"bed.timed_steps", "34", [](auto& s) { return s.timed_steps == 34; }},
      {"bed.material", "\"steel\"", [](auto& s) { return s.soil.name == "steel"; }},
      {"bed.pair", "\"soil_steel\"",
       [](auto& s) {
         return s.soil_pair.restitution == read_pair(Config::defaults(), "soil_steel").restitution;
       }},
      {"bed.wall_material", "\"steel\"", [](auto& s) { return s.wall.name == "steel"; }},
      {"bed.wall_restitution", "0.3", [](auto& s) { return s.wall_pair.restitution == 0.3; }},
      {"bed.wall_static_friction", "0.4",
       [](auto& s) { return s.wall_pair.static_friction == 0.4; }},
      {"bed.wall_rolling_friction", "0.1",
       [](auto& s) { return s.wall_pair.rolling_friction == 0.1; }},
      {"bed.from_csv", "\"\"", [](auto& s) { return s.from_csv.empty(); }},
      {"bed.save_csv", "false", [](auto& s) { return !s.save_csv; }},
  };
  // soil_steel differs from soil_soil in its restitution, so the pair's case can tell them apart.
  ASSERT_NE(read_pair(Config::defaults(), "soil_steel").restitution,
            read_pair(Config::defaults(), "soil_soil").restitution);
  expect_every_key_read<BedSettings>("bed", cases, read_bed);
  EXPECT_EQ(read_bed(Config::from_string("[bed]\nfrom_csv = \"b.csv\"\n", "t.toml")).from_csv,
            "b.csv");
  const std::string m = input_error([] {
    read_bed(
        Config::from_string("[bed]\nlattice_spacing_m = 0.004\nmax_offset_m = 0.0025\n", "t.toml"));
  });
  EXPECT_NE(m.find("t.toml: bed.max_offset_m = 0.0025: expected"), std::string::npos) << m;
}

TEST(DrillSettings, ReadDrillReadsEveryKeyAndRefusesADepthBelowTheBed) {
  const std::vector<KeyCase<DrillSettings>> cases{
      {"drill.speed_rpm", "150.0", [](auto& s) { return s.speed_rpm == 150.0; }},
      {"drill.feed_m_s", "0.04", [](auto& s) { return s.feed_m_s == 0.04; }},
      {"drill.depth_m", "0.07", [](auto& s) { return s.depth_m == 0.07; }},
      {"drill.dwell_s", "0.5", [](auto& s) { return s.dwell_s == 0.5; }},
      {"drill.withdraw_m_s", "0.2", [](auto& s) { return s.withdraw_m_s == 0.2; }},
      {"drill.start_clearance_m", "0.007", [](auto& s) { return s.clearance_m == 0.007; }},
      {"drill.bin_diameter_m", "0.22",
       [](auto& s) { return s.bin_diameter_m == 0.22 && s.bin_radius_m == 0.11; }},
      {"drill.bin_height_m", "0.25", [](auto& s) { return s.bin_height_m == 0.25; }},
      {"drill.settle_s", "0.4", [](auto& s) { return s.settle_s == 0.4; }},
      {"drill.sample_interval_s", "0.01", [](auto& s) { return s.sample_s == 0.01; }},
      {"drill.time_step_s", "2.0e-5", [](auto& s) { return s.time_step_s == 2e-5; }},
      {"drill.wall_material", "\"soil\"",
       [](auto& s) { return s.wall_material == "soil" && s.wall.name == "soil"; }},
      {"drill.wall_pair", "\"soil_soil\"",
       [](auto& s) {
         return s.wall_pair_name == "soil_soil" &&
                s.wall_pair.restitution == read_pair(Config::defaults(), "soil_soil").restitution;
       }},
      {"drill.bed_cache_dir", "\"cache-x\"", [](auto& s) { return s.cache_dir == "cache-x"; }},
      {"drill.bed_csv", "\"bed-x.csv\"", [](auto& s) { return s.bed_csv == "bed-x.csv"; }},
      {"drill.load_series", "false", [](auto& s) { return !s.load_series; }},
  };
  // The sections it carries come from their own readers, read in the same call.
  expect_every_key_read<DrillSettings>(
      "drill", cases,
      [](const Config& cfg) {
        const DrillSettings d = read_drill(cfg);
        EXPECT_EQ(d.soil.radius_m, 0.0031);
        EXPECT_EQ(d.auger.pitch_m, 0.07);
        EXPECT_EQ(d.run.dem.skin_m, 0.001);
        EXPECT_FALSE(d.run.output.hdf5);
        EXPECT_EQ(d.run.config_toml, cfg.to_toml());
        return d;
      },
      "[soil]\nradius_m = 0.0031\n[auger]\npitch_m = 0.07\n[dem]\nskin_m = 0.001\n"
      "[output]\nhdf5 = false\n");
  const std::string m =
      input_error([] { read_drill(Config::from_string("[drill]\ndepth_m = 0.15\n", "t.toml")); });
  EXPECT_EQ(m, "t.toml: drill.depth_m = 0.15: expected a depth less than soil.bed_depth_m = 0.12");
  const std::string wall = input_error(
      [] { read_drill(Config::from_string("[drill]\nwall_material = \"stel\"\n", "t.toml")); });
  EXPECT_NE(wall.find("drill.wall_material"), std::string::npos) << wall;
  EXPECT_NE(wall.find("stel"), std::string::npos) << wall;
}

TEST(ConeSettings, ReadConeReadsEveryKeyAndRefusesAShaftWiderThanTheCone) {
  const std::vector<KeyCase<ConeSettings>> cases{
      {"cone.base_diameter_m", "0.021",
       [](auto& s) { return s.geometry.base_diameter_m == 0.021; }},
      {"cone.included_angle_deg", "60.0",
       [](auto& s) { return s.geometry.included_angle_deg == 60.0; }},
      {"cone.shaft_diameter_m", "0.015",
       [](auto& s) { return s.geometry.shaft_diameter_m == 0.015; }},
      {"cone.shaft_length_m", "0.25", [](auto& s) { return s.geometry.shaft_length_m == 0.25; }},
      {"cone.max_edge_m", "0.004", [](auto& s) { return s.geometry.max_edge_m == 0.004; }},
      {"cone.speed_m_s", "0.03", [](auto& s) { return s.speed_m_s == 0.03; }},
      {"cone.depth_m", "0.05", [](auto& s) { return s.depth_m == 0.05; }},
      {"cone.start_clearance_m", "0.006", [](auto& s) { return s.clearance_m == 0.006; }},
      {"cone.bin_diameter_m", "0.12", [](auto& s) { return s.bin_radius_m == 0.06; }},
      {"cone.bin_height_m", "0.25", [](auto& s) { return s.bin_height_m == 0.25; }},
      {"cone.settle_s", "0.4", [](auto& s) { return s.settle_s == 0.4; }},
      {"cone.sample_depth_m", "0.004", [](auto& s) { return s.sample_depth_m == 0.004; }},
      {"cone.time_step_s", "2.0e-5", [](auto& s) { return s.time_step_s == 2e-5; }},
      {"cone.wall_material", "\"soil\"", [](auto& s) { return s.wall.name == "soil"; }},
      {"cone.wall_pair", "\"soil_soil\"",
       [](auto& s) {
         return s.wall_pair.restitution == read_pair(Config::defaults(), "soil_soil").restitution;
       }},
      {"cone.reference_csv", "\"ref.csv\"", [](auto& s) { return s.reference_csv == "ref.csv"; }},
      {"cone.bed_csv", "\"\"", [](auto& s) { return s.bed_csv.empty(); }},
      {"cone.compaction_pressure_pa", "1000.0", [](auto& s) { return s.compaction_pa == 1000.0; }},
      {"cone.compaction_speed_m_s", "0.04", [](auto& s) { return s.compaction_speed_m_s == 0.04; }},
      {"cone.compaction_hold_s", "0.06", [](auto& s) { return s.compaction_hold_s == 0.06; }},
      {"cone.compaction_relax_s", "0.07", [](auto& s) { return s.compaction_relax_s == 0.07; }},
  };
  expect_every_key_read<ConeSettings>("cone", cases, read_cone);
  const std::string m = input_error(
      [] { read_cone(Config::from_string("[cone]\nshaft_diameter_m = 0.02\n", "t.toml")); });
  EXPECT_EQ(m,
            "t.toml: cone.shaft_diameter_m = 0.02: expected a diameter below "
            "cone.base_diameter_m = 0.02");
}

TEST(ReposeSettings, ReadReposeReadsEveryKeyAndRefusesAFillOfLessThanTwoDiameters) {
  const std::vector<KeyCase<ReposeSettings>> cases{
      {"repose.box_m", "0.12", [](auto& s) { return s.box_m == 0.12; }},
      {"repose.plate_height_m", "0.11", [](auto& s) { return s.plate_height_m == 0.11; }},
      {"repose.fill_height_m", "0.18", [](auto& s) { return s.fill_height_m == 0.18; }},
      {"repose.bodies", "1500", [](auto& s) { return s.bodies == 1500; }},
      {"repose.rate_per_s", "900.0", [](auto& s) { return s.rate_per_s == 900.0; }},
      {"repose.radius_m", "0.0035", [](auto& s) { return s.radius_m == 0.0035; }},
      {"repose.clump_weights", "[1.0, 2.0, 3.0, 4.0]",
       [](auto& s) {
         return s.clump_weights == std::vector<double>{1, 2, 3, 4};
       }},
      {"repose.settle_s", "0.8", [](auto& s) { return s.settle_s == 0.8; }},
      {"repose.lift_speed_m_s", "0.02", [](auto& s) { return s.lift_speed_m_s == 0.02; }},
      {"repose.lift_height_m", "0.09", [](auto& s) { return s.lift_height_m == 0.09; }},
      {"repose.after_lift_s", "0.7", [](auto& s) { return s.after_lift_s == 0.7; }},
      {"repose.seeds", "2", [](auto& s) { return s.seeds == 2; }},
      {"repose.material", "\"steel\"", [](auto& s) { return s.soil.name == "steel"; }},
      {"repose.wall_material", "\"soil\"", [](auto& s) { return s.steel.name == "soil"; }},
      {"repose.pair", "\"soil_steel\"",
       [](auto& s) {
         return s.soil_pair.restitution == read_pair(Config::defaults(), "soil_steel").restitution;
       }},
      {"repose.wall_pair", "\"soil_soil\"",
       [](auto& s) {
         return s.wall_pair.restitution == read_pair(Config::defaults(), "soil_soil").restitution;
       }},
      {"repose.column_width_m", "0.009", [](auto& s) { return s.column_width_m == 0.009; }},
      {"repose.runout_m", "0.3", [](auto& s) { return s.runout_m == 0.3; }},
      {"repose.lateral_margin_m", "0.01", [](auto& s) { return s.lateral_margin_m == 0.01; }},
      {"repose.standing_outflow_fraction", "0.02",
       [](auto& s) { return s.standing_outflow_fraction == 0.02; }},
  };
  expect_every_key_read<ReposeSettings>("repose", cases, read_repose);
  const std::string m = input_error(
      [] { read_repose(Config::from_string("[repose]\nfill_height_m = 0.015\n", "t.toml")); });
  EXPECT_EQ(m, "t.toml: repose.fill_height_m = 0.015: expected more than two particle diameters");
}

TEST(DrillSettings, ARunTakesTheParsedValuesNotTheConfigItWasReadFrom) {
  const auto cache = std::filesystem::temp_directory_path() /
                     ("auger_test_settings_" + std::to_string(::getpid()));
  std::filesystem::remove_all(cache);
  DrillSettings parsed;
  std::string parsed_toml;
  {
    Config cfg = test_support::small_drill(cache, {"drill.speed_rpm=150"});
    parsed = read_drill(cfg);
    parsed_toml = cfg.to_toml();
    // Changed after parsing, then gone: the run below must not see any of it.
    cfg.set_number("drill.speed_rpm", 600, "test");
    cfg.set_number("drill.feed_m_s", 0.3, "test");
    cfg.set_number("dem.time_step_fraction", 0.1, "test");
  }
  const DrillSettings fresh_600 =
      read_drill(test_support::small_drill(cache, {"drill.speed_rpm=600"}));
  EXPECT_EQ(parsed.speed_rpm, 150.0);
  EXPECT_EQ(parsed.run.config_toml, parsed_toml);  // what a result file stores is what ran
  // The step rule sees the parsed speed (the tip speed sets the contact time it checks).
  const ChosenStep step = drill_time_step(parsed);
  EXPECT_NE(step.check.contact_time_s, drill_time_step(fresh_600).check.contact_time_s);
  ScenarioOptions opt;
  opt.threads = 1;
  opt.quiet = true;
  const DrillResult r = simulate_drill(parsed, opt);
  EXPECT_EQ(r.time_step_s, step.dt_s);
  ASSERT_FALSE(r.samples.empty());
  const double omega = 150.0 * 2 * std::numbers::pi / 60.0;
  for (const auto& s : r.samples) {  // P = M ω + Fy v at the parsed speed and feed (0.1 m/s)
    if (s.phase == DrillPhase::kCutting) {
      EXPECT_NEAR(s.power_w, s.torque_nm * omega + s.blade.fy_n * 0.1, 1e-12) << s.t_s;
    }
  }
  const nlohmann::json sum = drill_summary(parsed, r);
  EXPECT_EQ(sum["speed_rpm"].get<double>(), 150.0);
  EXPECT_EQ(sum["feed_m_s"].get<double>(), 0.1);
  std::filesystem::remove_all(cache);
}

}  // namespace
}  // namespace auger::dem
