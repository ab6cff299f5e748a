// Virtual cone penetrometer: the [cone] input checks (the run itself: slow_cone.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/error.hpp"
#include "dem/scenario_cone.hpp"
#include "meshes/cone.hpp"

using namespace auger;
using namespace auger::dem;

namespace {

/// A Ø60 mm bin of ~1700 spheres of 2.5 mm (cone-to-particle diameter ratio 4), cohesionless
/// (γ = 0 soil-soil: the cone index then follows the overburden, q_c ∝ depth), pushed 25 mm deep
/// at 0.1 m/s from 15 mm above the surface.
Config small_cone(std::vector<std::string> extra = {}) {
  std::vector<std::string> sets{"scenario.kind=\"cone\"", "cone.bin_diameter_m=0.06", "cone.bin_height_m=0.12",
                                "soil.radius_m=0.0025", "soil.clump_weights=[1.0, 0.0, 0.0, 0.0]",
                                "soil.bed_depth_m=0.07", "pairs.soil_soil.surface_energy_j_m2=0.0",
                                "cone.depth_m=0.025", "cone.speed_m_s=0.1", "cone.start_clearance_m=0.015",
                                "cone.settle_s=0.3", "cone.sample_depth_m=0.005", "cone.shaft_length_m=0.06",
                                "output.paraview=false"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return Config::from_string("", "test", sets);
}

}  // namespace

TEST(ConeScenario, InputErrorsNameTheKey) {
  ScenarioOptions opt;
  opt.quiet = true;
  auto message = [&](std::vector<std::string> extra) {
    try {
      simulate_cone(small_cone(std::move(extra)), opt);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({"cone.shaft_diameter_m=0.02"}).find("cone.shaft_diameter_m"), std::string::npos);
  EXPECT_NE(message({"cone.bin_diameter_m=0.03"}).find("cone.bin_diameter_m"), std::string::npos);
  EXPECT_NE(message({"cone.depth_m=0.05"}).find("cone.depth_m"), std::string::npos);
  EXPECT_NE(message({"cone.speed_m_s=-1"}).find("cone.speed_m_s"), std::string::npos);
  EXPECT_NE(message({"cone.compaction_pressure_pa=-1"}).find("cone.compaction_pressure_pa"), std::string::npos);
  EXPECT_NE(message({"cone.compaction_speed_m_s=0"}).find("cone.compaction_speed_m_s"), std::string::npos);
  EXPECT_NE(message({"cone.compaction_hold_s=-0.1"}).find("cone.compaction_hold_s"), std::string::npos);
}
