// The DEM drilling scenario as the gap's CaseSimulator, on a tiny bed (examples/gap.toml's
// reduced case drilled to 15 mm at 0.1 m/s): zero load before contact, positive torque in the
// soil, the run cache (a second call reads the file, equal signals), settings as [soil] overrides.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/config.hpp"
#include "core/error.hpp"
#include "gap/dem_simulator.hpp"

namespace {

std::filesystem::path temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("auger_test_gapdem_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

auger::Config tiny_config(const std::filesystem::path& dir) {
  return auger::Config::load(std::filesystem::path(AUGER_SOURCE_DIR) / "examples/gap.toml",
                             {"drill.depth_m=0.015", "soil.bed_depth_m=0.025", "drill.settle_s=0.2",
                              "drill.bed_cache_dir=\"" + (dir / "beds").string() + "\""});
}

TEST(DemCaseSimulator, ZeroBeforeContactPositiveInSoilAndCached) {
  const auto dir = temp_dir("basic");
  auger::gap::DemCaseSimulator sim(tiny_config(dir), dir / "runs", 1, 3, true);
  const auger::gap::CaseConditions c{"c1", 200.0, 0.1, {}};
  const auger::gap::Signals s = sim.simulate(c, {});
  ASSERT_GT(s.t_s.size(), 10u);
  ASSERT_EQ(s.t_s.size(), s.depth_m.size());
  ASSERT_EQ(s.t_s.size(), s.torque_nm.size());
  ASSERT_EQ(s.t_s.size(), s.fz_n.size());
  double max_soil_torque = 0.0, max_air_torque = 0.0, max_air_fy = 0.0, max_soil_fy = 0.0;
  std::size_t before = 0;
  for (std::size_t i = 0; i < s.t_s.size(); ++i) {
    // Samples are interval means: a sample that ends above the mean surface is in air, but for a
    // sphere of the loose bed that stands above that surface, which the tip may graze (its load is
    // then a few orders of magnitude below the cutting load; no offset is added to the signals).
    if (s.depth_m[i] < -0.001) {
      ++before;
      max_air_torque = std::max(max_air_torque, std::abs(s.torque_nm[i]));
      max_air_fy = std::max(max_air_fy, std::abs(s.fy_n[i]));
    }
    if (s.depth_m[i] > 0.005) {
      max_soil_torque = std::max(max_soil_torque, s.torque_nm[i]);
      max_soil_fy = std::max(max_soil_fy, std::abs(s.fy_n[i]));
    }
  }
  EXPECT_GT(before, 0u);
  EXPECT_GT(max_soil_torque, 0.0);
  EXPECT_LE(max_air_torque, 1e-3 * max_soil_torque);
  EXPECT_LE(max_air_fy, 1e-3 * max_soil_fy);
  EXPECT_LT(s.depth_m.back(), 0.0155);
  EXPECT_GT(s.depth_m.back(), 0.0145);
  EXPECT_EQ(sim.runs(), 1u);
  EXPECT_TRUE(std::filesystem::exists(sim.cache_file(c, {})));

  // Same operating point under another name: the cache answers, with the same numbers.
  const auger::gap::Signals again = sim.simulate({"other", 200.0, 0.1, {}}, {});
  EXPECT_EQ(sim.runs(), 1u);
  EXPECT_EQ(sim.cache_hits(), 1u);
  ASSERT_EQ(again.torque_nm.size(), s.torque_nm.size());
  for (std::size_t i = 0; i < s.torque_nm.size(); ++i)
    EXPECT_DOUBLE_EQ(again.torque_nm[i], s.torque_nm[i]);
}

TEST(DemCaseSimulator, SettingsBecomeSoilOverrides) {
  const auto dir = temp_dir("cfg");
  auger::gap::DemCaseSimulator sim(tiny_config(dir), dir / "runs", 1, 3, true);
  auger::gap::EffectSettings e;
  e.values["soil.adhesion.surface_energy_j_m2"] = 4.0;
  e.values["soil.layer.top_depth_m"] = 0.01;
  const auger::gap::CaseConditions c{"c", 300.0, 0.04, {}};
  const auger::Config cfg = sim.case_config(c, e);
  EXPECT_DOUBLE_EQ(cfg.number("drill.speed_rpm"), 300.0);
  EXPECT_DOUBLE_EQ(cfg.number("drill.feed_m_s"), 0.04);
  EXPECT_DOUBLE_EQ(cfg.number("soil.adhesion.surface_energy_j_m2"), 4.0);
  EXPECT_DOUBLE_EQ(cfg.number("soil.layer.top_depth_m"), 0.01);
  // Another realisation or setting is another cache entry.
  auger::gap::EffectSettings r = e;
  r.realisation = 1;
  EXPECT_NE(sim.cache_file(c, e), sim.cache_file(c, r));
  EXPECT_NE(sim.cache_file(c, e), sim.cache_file(c, {}));
  // The [gap] section (bounds, surrogate) is not part of a run: same cache entry; [soil] is.
  auger::Config other_bounds = tiny_config(dir);
  other_bounds.set("gap.drivetrain.c0_nm=[0.0, 1.0]");
  other_bounds.set("gap.surrogate.levels=3");
  EXPECT_EQ(auger::gap::DemCaseSimulator(other_bounds, dir / "runs", 1, 3, true).cache_file(c, e),
            sim.cache_file(c, e));
  auger::Config other_soil = tiny_config(dir);
  other_soil.set_number("soil.radius_m", 0.0031);
  EXPECT_NE(auger::gap::DemCaseSimulator(other_soil, dir / "runs", 1, 3, true).cache_file(c, e),
            sim.cache_file(c, e));
  // The run cache is per model, not per output folder: [output] is not part of a run either.
  auger::Config other_output = tiny_config(dir);
  other_output.set("output.paraview=true");
  EXPECT_EQ(auger::gap::DemCaseSimulator(other_output, dir / "runs", 1, 3, true).cache_file(c, e),
            sim.cache_file(c, e));
  // A compacted layer becomes two lifts, the lower one pressed; a mis-set soil scales the friction.
  auger::gap::EffectSettings lay;
  lay.values["soil.layer.top_depth_m"] = 0.01;
  lay.values["soil.layer.compaction_pressure_pa"] = 3e4;
  lay.values["soil.layer.surface_energy_ratio"] = 2.0;
  lay.values["model.friction_scale"] = 1.2;
  const auger::Config lc = sim.case_config(c, lay);
  const double bed = lc.number("soil.bed_depth_m");
  const auto thick = lc.numbers("soil.lifts.thickness_m", 0.0, 1.0);
  const auto press = lc.numbers("soil.lifts.pressure_pa", 0.0, 1e9);
  ASSERT_EQ(thick.size(), 2u);
  EXPECT_NEAR(thick[0], bed - 0.01, 1e-12);
  EXPECT_NEAR(thick[1], 0.01, 1e-12);
  EXPECT_EQ(press, (std::vector<double>{3e4, 0.0}));
  EXPECT_DOUBLE_EQ(lc.number("soil.layer.surface_energy_ratio"), 2.0);
  const std::string fkey = "pairs." + lc.string("soil.pair") + ".static_friction";
  EXPECT_NEAR(lc.number(fkey), 1.2 * sim.case_config(c, {}).number(fkey), 1e-12);
  // A key outside [soil] is refused.
  auger::gap::EffectSettings bad;
  bad.values["drill.depth_m"] = 0.1;
  EXPECT_THROW(sim.case_config(c, bad), auger::InputError);
}

}  // namespace
