// The virtual repose test: input checks before any step (the heaps themselves are in
// slow_repose_scenario.cpp: a run takes 15 s of CPU).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "core/config.hpp"
#include "core/error.hpp"
#include "dem/scenario_repose.hpp"

namespace {

using namespace auger;

Config reduced() {
  return Config::from_string("[scenario]\nkind = \"repose\"\n[repose]\nbodies = 50\n",
                             "reduced repose");
}

TEST(ReposeScenario, RefusesBadInput) {
  Config cfg = reduced();
  cfg.set("repose.clump_weights=[1.0, 1.0]");
  EXPECT_THROW(dem::simulate_repose(dem::read_repose(cfg), 1, 1, true), InputError);
  Config big = reduced();
  big.set("repose.radius_m=0.05");
  EXPECT_THROW(dem::simulate_repose(dem::read_repose(big), 1, 1, true), InputError);
}

}  // namespace
