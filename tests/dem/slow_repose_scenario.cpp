// The virtual repose test on a reduced case (400 bodies of the clump mix, the paper's 30 mm/s
// lift, shorter settling): without cohesion the soil flows out and leaves a slope of about 30°
// (measured 29.1°, LAMMPS 28–30° for single spheres); with the seed paper's calibrated JKR surface
// energy (5.85 J/m²) the pull-off force is ~25 particle weights and the soil stands as a vertical
// face (measured 81–82° by the column step, 0–0.25 % flowed out; reference/peer-findings.md
// item 1). About 15 s of CPU per run.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "core/config.hpp"
#include "core/error.hpp"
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

namespace {
Config heap_with_healing(double pressure_pa, double time_s) {
  Config c = reduced(0.068);
  for (const std::string& s :
       {std::string("pairs.soil_soil.restitution=0.487"), std::string("bonds.enabled=true"),
        std::string("bonds.scenarios=[\"repose\"]"),
        fmt::format("bonds.healing.pressure_pa={}", pressure_pa),
        fmt::format("bonds.healing.time_s={}", time_s)})
    c.set(s);
  return c;
}
}  // namespace

TEST(ReposeScenarioSlow, HealingUnderPressureLeavesThePouredHeapLoose) {
  // The heap soil with [bonds.healing] at 10 kPa held for 10 ms: impacts are shorter, the heap's
  // static contact stress lower (5 kPa held 10 ms, 10 kPa held 1 ms and 2 kPa held 0.1 s do heal
  // this heap: dem/BONDS.md "Healing"), so nothing heals and the heap is the one without healing,
  // bit for bit. A rule that heals on any touch stops the run with a message that says so.
  Config plain = reduced(0.068);
  plain.set("pairs.soil_soil.restitution=0.487");
  const dem::ReposeRun loose = dem::simulate_repose(dem::read_repose(plain), 1, 1, true);
  const dem::ReposeRun healed =
      dem::simulate_repose(dem::read_repose(heap_with_healing(1e4, 0.01)), 1, 1, true);
  EXPECT_TRUE(healed.healing);
  EXPECT_EQ(healed.bonds_healed, 0);
  EXPECT_EQ(healed.angle.angle_deg, loose.angle.angle_deg);
  EXPECT_FALSE(loose.healing);
  try {
    dem::simulate_repose(dem::read_repose(heap_with_healing(1.0, 0.0)), 1, 1, true);
    ADD_FAILURE() << "a heap that heals at every touch ran on at its contact step";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("the poured heap heals"), std::string::npos) << e.what();
  }
}
