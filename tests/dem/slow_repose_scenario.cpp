// The virtual repose test on a reduced case (400 bodies of the clump mix, the paper's 30 mm/s
// lift, shorter settling): without cohesion the soil flows out and leaves a slope of about 30°
// (measured 29.1°, LAMMPS 28–30° for single spheres); with the seed paper's calibrated JKR surface
// energy (5.85 J/m²) the pull-off force is ~25 particle weights and the soil stands as a vertical
// face (measured 81–82° by the column step, 0–0.25 % flowed out; reference/peer-findings.md
// item 1). About 15 s of CPU per run.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "core/config.hpp"
#include "dem/scenario_repose.hpp"

namespace {

using namespace auger;

Config reduced(double surface_energy_j_m2) {
  return Config::from_string(fmt::format(R"(
[scenario]
kind = "repose"
[repose]
bodies = 400
fill_height_m = 0.1
settle_s = 0.3
after_lift_s = 0.3
seeds = 1
[output]
paraview = false
hdf5 = false
[pairs.soil_soil]
surface_energy_j_m2 = {}
)",
                                         surface_energy_j_m2),
                             "reduced repose");
}

TEST(ReposeScenarioSlow, CohesionlessSoilFlowsToAModerateSlope) {
  dem::ScenarioOptions opt;
  opt.quiet = true;
  const auto j = dem::run_scenario(reduced(0.0), opt);
  for (const char* k :
       {"scenario", "particles", "steps", "wall_s", "particle_steps_per_s", "repose_angle_deg",
        "repose_angle_sd_deg", "seeds", "per_seed", "standing_face"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["particles"].get<int>(), 400);
  EXPECT_GT(j["spheres"].get<int>(), 400);  // 2-4-sphere clumps in the mix
  EXPECT_FALSE(j["standing_face"].get<bool>());
  // Equal-sphere clumps with μs 0.36 and μr 0.2: between the sliding angle of spheres and 45°.
  EXPECT_GT(j["repose_angle_deg"].get<double>(), 20.0);
  EXPECT_LT(j["repose_angle_deg"].get<double>(), 40.0);
  EXPECT_GE(j["per_seed"][0]["columns_used"].get<int>(), 3);
}

TEST(ReposeScenarioSlow, PaperSurfaceEnergyGivesAStandingFace) {
  const dem::ReposeRun r = dem::simulate_repose(dem::read_repose(reduced(5.85)), 1, 1, true);
  EXPECT_TRUE(r.standing_face);
  EXPECT_LT(r.outflow_fraction, 0.01);
  EXPECT_GT(r.angle.angle_deg, 60.0);
}

}  // namespace
