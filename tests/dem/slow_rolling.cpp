// Rolling resistance on the LIGGGHTS identical drilling case (data/liggghts-drill;
// dem/VALIDATION.md): the drilling torque with the default law converged in the time step
// (< 5 % at Δt/2) and within ±10 % of LIGGGHTS.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "core/config.hpp"
#include "dem/scenario_drill.hpp"

namespace auger::dem {
namespace {

const std::filesystem::path kData =
    std::filesystem::path(AUGER_SOURCE_DIR) / "data" / "liggghts-drill";

// The identical drilling case at 100 rpm with the default rolling law (sds), Δt = 1e-4 s (the
// LIGGGHTS step) and Δt/2: the mean drive torque with the tip deeper than LIGGGHTS's 40 mm
// (absolute tip height z ≤ 0.110 m) moves by less than 5 %. Measured (dem/VALIDATION.md):
// 0.1352 and 0.1400 N·m (+3.6 %). About 60,000 steps of 9,971 spheres: tens of minutes on 2 cores.
double deep_mean_torque_nm(double dt) {
  const Config cfg =
      Config::load(std::filesystem::path(AUGER_SOURCE_DIR) / "examples" / "liggghts_drill.toml",
                   {"drill.bed_csv=\"" + (kData / "bed_nc.csv").string() + "\"",
                    "drill.time_step_s=" + std::to_string(dt), "drill.speed_rpm=100.0"});
  ScenarioOptions opt;
  opt.threads = 2;
  opt.quiet = true;
  const DrillResult r = simulate_drill(read_drill(cfg), opt);
  double sum = 0;
  int n = 0;
  for (const DrillSample& s : r.samples)
    if (s.phase == DrillPhase::kCutting && r.surface_z_m - s.depth_m <= 0.150 - 0.040)
      sum += s.torque_nm, ++n;
  EXPECT_GT(n, 100);
  return sum / n;
}

TEST(RollingSlow, IdenticalDrillingCaseConvergesInTheTimeStep) {
  const double full = deep_mean_torque_nm(1e-4), half = deep_mean_torque_nm(5e-5);
  std::printf(
      "identical case, 100 rpm, sds: mean torque at depth >= 40 mm %.4f N m (dt 1e-4 s), %.4f "
      "(5e-5 s)\n",
      full, half);
  EXPECT_NEAR(half / full, 1.0, 0.05);
  // and LIGGGHTS's 0.1345 N m (data/liggghts-drill/results.csv) within ±10 %
  EXPECT_NEAR(full / 0.1345, 1.0, 0.10);
}

}  // namespace
}  // namespace auger::dem
