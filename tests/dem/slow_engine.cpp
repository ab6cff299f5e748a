// DEM engine, slow cases: two-thread runs above the parallel threshold are bitwise
// reproducible and a restarted run matches an uninterrupted one (seconds on an idle machine,
// minutes on an oversubscribed one: OpenMP barriers wait for time slices).
#include <gtest/gtest.h>
#include <omp.h>

#include <filesystem>

#include "core/config.hpp"
#include "dem/scenarios.hpp"
#include "dem/simulation.hpp"
#include "tests/dem/support_cases.hpp"

using namespace auger;
using namespace auger::dem;

namespace {
std::filesystem::path temp_path(const std::string& name) {
  return test_support::temp_path("auger_test_engine_slow", name);
}
using auger::dem::test_support::same_state;
}  // namespace

TEST(Engine, TwoThreadRunsAreBitwiseReproducibleAndRestartable) {
  // 14 × 14 × 12 = 2352 spheres: above the threshold where the loops run in parallel.
  const Config cfg =
      Config::from_string("", "test",
                          {"bed.box_m=[0.07, 0.07, 0.2]", "bed.fill_hi_m=[0.068, 0.068, 0.058]",
                           "dem.sort_interval_steps=100"});
  const int before = omp_get_max_threads();
  omp_set_num_threads(2);
  auto a = make_bed(cfg, 11);
  auto b = make_bed(cfg, 11);
  ASSERT_EQ(a->spheres().size(), 2352u);
  a->run(700);
  b->run(400);
  const auto path = temp_path("restart2.bin");
  b->save_checkpoint(path);
  auto c = make_bed(cfg, 12);
  c->load_checkpoint(path);
  c->run(300);
  b->run(300);
  omp_set_num_threads(before);
  EXPECT_GT(a->rebuilds(), 2);
  EXPECT_TRUE(same_state(*a, *b));
  EXPECT_TRUE(same_state(*a, *c));
}
