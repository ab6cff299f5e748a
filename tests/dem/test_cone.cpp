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
#include "tests/dem/support_cases.hpp"

using namespace auger;
using namespace auger::dem;

namespace {

using auger::dem::test_support::small_cone;

}  // namespace

TEST(ConeScenario, InputErrorsNameTheKey) {
  ScenarioOptions opt;
  opt.quiet = true;
  auto message = [&](std::vector<std::string> extra) {
    try {
      simulate_cone(read_cone(small_cone(std::move(extra))), opt);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({"cone.shaft_diameter_m=0.02"}).find("cone.shaft_diameter_m"),
            std::string::npos);
  EXPECT_NE(message({"cone.bin_diameter_m=0.03"}).find("cone.bin_diameter_m"), std::string::npos);
  EXPECT_NE(message({"cone.depth_m=0.05"}).find("cone.depth_m"), std::string::npos);
  EXPECT_NE(message({"cone.speed_m_s=-1"}).find("cone.speed_m_s"), std::string::npos);
  EXPECT_NE(message({"cone.compaction_pressure_pa=-1"}).find("cone.compaction_pressure_pa"),
            std::string::npos);
  EXPECT_NE(message({"cone.compaction_speed_m_s=0"}).find("cone.compaction_speed_m_s"),
            std::string::npos);
  EXPECT_NE(message({"cone.compaction_hold_s=-0.1"}).find("cone.compaction_hold_s"),
            std::string::npos);
  EXPECT_NE(message({"cone.bed_csv=\"no/such/bed.csv\""}).find("cone.bed_csv"), std::string::npos);
  // [soil.lifts] through the cone scenario (the whole set of lift errors:
  // tests/dem/test_drill.cpp).
  EXPECT_NE(message({"soil.lifts.count=2", "soil.lifts.pressure_pa=[1.0]"})
                .find("soil.lifts.pressure_pa"),
            std::string::npos);
}
