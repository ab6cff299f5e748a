// Soil effects through the DEM drilling scenario move its outputs in the documented direction
// (gap/effects.hpp). Reduced case of examples/gap.toml drilled to 30 mm.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "core/config.hpp"
#include "gap/dem_simulator.hpp"

namespace {

std::filesystem::path temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("auger_slow_gapdem_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

auger::Config reduced(const std::filesystem::path& dir) {
  return auger::Config::load(std::filesystem::path(AUGER_SOURCE_DIR) / "examples/gap.toml",
                             {"drill.depth_m=0.03", "soil.bed_depth_m=0.04",
                              "drill.bed_cache_dir=\"" + (dir / "beds").string() + "\""});
}

struct InSoil {
  double mean_torque_nm = 0, peak_torque_nm = 0;
};

InSoil in_soil(const auger::gap::Signals& s) {
  InSoil r;
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < s.t_s.size(); ++i)
    if (s.depth_m[i] > 0.01) {  // past the tip: the flight is cutting
      sum += s.torque_nm[i];
      ++n;
      r.peak_torque_nm = std::max(r.peak_torque_nm, s.torque_nm[i]);
    }
  r.mean_torque_nm = n ? sum / double(n) : 0.0;
  return r;
}

TEST(DemSimulatorSlow, SoilEffectsMoveTheLoadsTheDocumentedWay) {
  const auto dir = temp_dir("effects");
  auger::gap::DemCaseSimulator sim(reduced(dir), dir / "runs", 2, 5, true);
  const auger::gap::CaseConditions c{"c", 200.0, 0.05, {}};
  const InSoil base = in_soil(sim.simulate(c, {}));
  ASSERT_GT(base.mean_torque_nm, 0.0);

  // Soil-steel adhesion (JKR energy on the wall pair) adds pull-off work to every blade contact:
  // a higher mean torque.
  auger::gap::EffectSettings adh;
  adh.values["soil.adhesion.surface_energy_j_m2"] = 10.0;
  const InSoil a = in_soil(sim.simulate(c, adh));
  EXPECT_GT(a.mean_torque_nm, 1.05 * base.mean_torque_nm) << "base " << base.mean_torque_nm;

  // Stones (100x stiffer, 2650 kg/m^3 bodies): the flight meets one now and then, peak torque
  // rises.
  auger::gap::EffectSettings st;
  st.values["soil.stones.volume_fraction"] = 0.15;
  st.values["soil.stones.diameter_m"] = 0.010;
  const InSoil s = in_soil(sim.simulate(c, st));
  EXPECT_GT(s.peak_torque_nm, base.peak_torque_nm) << "base " << base.peak_torque_nm;

  // A compacted layer from 14 mm down (both lifts of the 40 mm bed thicker than two 6 mm
  // spheres), denser (the lower lift pressed at 50 kPa) and more cohesive (3x the surface
  // energy): the mean torque rises.
  auger::gap::EffectSettings lay;
  lay.values["soil.layer.top_depth_m"] = 0.014;
  lay.values["soil.layer.compaction_pressure_pa"] = 5e4;
  lay.values["soil.layer.surface_energy_ratio"] = 3.0;
  const InSoil l = in_soil(sim.simulate(c, lay));
  EXPECT_GT(l.mean_torque_nm, base.mean_torque_nm) << "base " << base.mean_torque_nm;
}

}  // namespace
