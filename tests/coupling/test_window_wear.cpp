// Load windows from a synthetic DEM series, wear depth and life against a hand-computed case,
// and the [coupling] settings.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "core/config.hpp"
#include "core/error.hpp"
#include "coupling/load_window.hpp"
#include "coupling/settings.hpp"
#include "coupling/wear.hpp"

using namespace auger::coupling;

namespace {
// Two triangles at radius 0.04 m on ±x; tangential forces so the torque is easy by hand.
LoadSeries two_triangle_series() {
  LoadSeries s;
  s.centroid = {{0.04, 0, 0.05}, {-0.04, 0, 0.05}};
  s.area_m2 = {1e-4, 2e-4};
  s.wear_volume_m3 = {3e-12, 2e-12};
  s.time_s = {0.0, 0.1, 0.2, 0.4};
  // Sample k: triangle 0 force (0, a_k, 0) → torque 0.04 a_k; triangle 1 force (0, b_k, 0) → −0.04
  // b_k.
  const double a[] = {1, 5, -2, 3}, b[] = {0, 1, -9, 2};
  for (int k = 0; k < 4; ++k) s.force.push_back({{0, a[k], 0}, {0, b[k], 0}});
  return s;
}
}  // namespace

TEST(LoadWindow, PeakTorqueMeanAndEnvelope) {
  const LoadSeries s = two_triangle_series();
  const Eigen::Vector3d o(0, 0, 0), e(0, 0, 1);
  // Torques: 0.04·(a − b) = 0.04, 0.16, 0.28, 0.04 → the peak is sample 2.
  EXPECT_NEAR(sample_torque(s, 2, o, e), 0.04 * (-2 + 9), 1e-15);
  const WindowChoice w = choose_window(s, o, e);
  EXPECT_EQ(w.peak_sample, 2u);
  EXPECT_NEAR(w.peak_torque_nm, 0.28, 1e-15);
  const TriangleLoads peak = select_window(s, LoadWindow::kPeakTorque, o, e);
  EXPECT_EQ(peak.force[1], Eigen::Vector3d(0, -9, 0));
  EXPECT_EQ(peak.wear_volume_m3, s.wear_volume_m3);
  // Trapezoidal mean of triangle 0: [(1+5)·0.1 + (5−2)·0.1 + (−2+3)·0.2] / 2 / 0.4 = 1.375.
  const TriangleLoads mean = select_window(s, LoadWindow::kMean, o, e);
  EXPECT_NEAR(mean.force[0].y(), 1.375, 1e-14);
  EXPECT_NEAR(mean.force[1].y(), ((0 + 1) * 0.1 + (1 - 9) * 0.1 + (-9 + 2) * 0.2) / 2 / 0.4, 1e-14);
  // Envelope: the largest magnitude per triangle, with its sign.
  const TriangleLoads env = select_window(s, LoadWindow::kEnvelope, o, e);
  EXPECT_EQ(env.force[0].y(), 5);
  EXPECT_EQ(env.force[1].y(), -9);
  // A window that excludes sample 2 moves the peak; a window of one sample averages to itself.
  EXPECT_EQ(choose_window(s, o, e, 0.25, 1.0).peak_sample, 3u);
  EXPECT_EQ(select_window(s, LoadWindow::kMean, o, e, 0.05, 0.15).force[0].y(), 5);
  EXPECT_EQ(select_window(s, LoadWindow::kEnvelope, o, e, 0.0, 0.05).force[0].y(), 1);
  EXPECT_THROW(select_window(s, LoadWindow::kMean, o, e, 0.5, 0.6), auger::RunError);
}

TEST(LoadWindow, InconsistentSeriesIsARunError) {
  LoadSeries s = two_triangle_series();
  s.force[1].pop_back();
  EXPECT_THROW(s.check(), auger::RunError);
  s = two_triangle_series();
  s.time_s[2] = 0.05;
  EXPECT_THROW(s.check(), auger::RunError);
  EXPECT_EQ(load_window_from_string("envelope"), LoadWindow::kEnvelope);
  EXPECT_THROW(load_window_from_string("max"), auger::InputError);
}

TEST(Wear, DepthPerHoleAndHolesToAllowanceByHand) {
  const LoadSeries s = two_triangle_series();
  const TriangleLoads loads = select_window(s, LoadWindow::kMean, {0, 0, 0}, {0, 0, 1});
  // Depths: 3e-12 / 1e-4 = 3e-8 m and 2e-12 / 2e-4 = 1e-8 m over a run that drilled half a hole.
  const auto depth = wear_depth_m(loads);
  EXPECT_NEAR(depth[0], 3e-8, 1e-22);
  EXPECT_NEAR(depth[1], 1e-8, 1e-22);
  const WearLife life = wear_life(loads, 0.5, 0.001);
  EXPECT_EQ(life.worst_triangle, 0);
  EXPECT_NEAR(life.max_depth_per_hole_m, 6e-8, 1e-22);
  EXPECT_NEAR(life.holes_to_allowance, 0.001 / 6e-8, 1e-6);  // 16,667 holes
  TriangleLoads none = loads;
  none.wear_volume_m3 = {0, 0};
  const WearLife forever = wear_life(none, 1, 0.001);
  EXPECT_EQ(forever.worst_triangle, -1);
  EXPECT_EQ(forever.holes_to_allowance, std::numeric_limits<double>::infinity());
  none.wear_volume_m3.clear();
  EXPECT_THROW(wear_life(none, 1, 0.001), auger::RunError);
  EXPECT_THROW(wear_life(loads, 0, 0.001), auger::RunError);
}

TEST(CouplingSettings, DefaultsAndRangeChecks) {
  const CouplingSettings s = read_coupling(auger::Config::defaults());
  EXPECT_EQ(s.load_window, LoadWindow::kPeakTorque);
  EXPECT_EQ(s.wear_allowance_m, 0.001);
  EXPECT_EQ(s.holes_per_run, 1.0);
  EXPECT_EQ(s.window_end_or_inf(), std::numeric_limits<double>::infinity());
  const auto bad = auger::Config::from_string(
      "[coupling]\nwindow_start_s = 6.0\nwindow_end_s = 5.0\n", "c.toml");
  try {
    read_coupling(bad);
    FAIL() << "expected an InputError";
  } catch (const auger::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("c.toml: coupling.window_end_s = 5"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(
      read_coupling(auger::Config::from_string("[coupling]\nload_window = \"max\"\n", "c.toml")),
      auger::InputError);
}
