// The repose-angle measurement recovers the slope of synthetic heaps of known angle.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/error.hpp"
#include "dem/repose_angle.hpp"

using auger::dem::measure_repose_angle;
using auger::dem::ReposeOptions;

namespace {
constexpr double kRadius_m = 0.002;

/// Random loose heap: spheres on a jittered lattice below a surface that is flat at the crest
/// (height h_m for s < s_crest) and falls at `angle_deg` to the floor.
void make_heap(double angle_deg, double h_m, double s_crest_m, unsigned seed,
               std::vector<Eigen::Vector3d>& x, std::vector<double>& r) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3 * kRadius_m, 0.3 * kRadius_m);
  const double t = std::tan(angle_deg * std::numbers::pi / 180.0);
  const double d = 2 * kRadius_m;
  for (double s = kRadius_m; s < 0.1; s += d)
    for (double l = kRadius_m; l < 0.1; l += d)
      for (double z = kRadius_m; z < 0.1; z += d) {
        const double surface = std::min(h_m, h_m - t * (s - s_crest_m));
        Eigen::Vector3d p(s + jitter(rng), l + jitter(rng), z + jitter(rng));
        if (p.z() + kRadius_m <= surface) {
          x.push_back(p);
          r.push_back(kRadius_m);
        }
      }
}
}  // namespace

class SyntheticHeap : public ::testing::TestWithParam<double> {};

TEST_P(SyntheticHeap, RecoversKnownAngleWithinOneDegree) {
  const double angle = GetParam();
  std::vector<Eigen::Vector3d> x;
  std::vector<double> r;
  // Crest 80 mm high; the slope reaches the floor inside the 100 mm box for these angles.
  const double h = 0.08, crest = 0.1 - h / std::tan(angle * std::numbers::pi / 180.0) - 0.005;
  make_heap(angle, h, std::max(0.0, crest), 7, x, r);
  ReposeOptions opt;
  const auto m = measure_repose_angle(x, r, opt);
  EXPECT_NEAR(m.angle_deg, angle, 1.0) << "r2 " << m.r2 << " columns " << m.columns_used;
  EXPECT_GT(m.r2, 0.95);
  EXPECT_LT(m.slope, 0.0);  // the heap falls towards +s
}

INSTANTIATE_TEST_SUITE_P(Angles, SyntheticHeap, ::testing::Values(25.0, 35.55, 45.0, 60.0));

TEST(ReposeAngle, FlatBedIsNoHeapAndStandingFaceIsSteep) {
  std::vector<Eigen::Vector3d> x;
  std::vector<double> r;
  make_heap(0.0, 0.05, 0.0, 3, x, r);
  // A flat bed has no height range to fit: it is reported as "no heap", not as 0°.
  EXPECT_THROW(measure_repose_angle(x, r, ReposeOptions{}), auger::RunError);
  x.clear();
  r.clear();
  make_heap(89.0, 0.08, 0.05, 3, x, r);
  ReposeOptions opt;
  opt.column_width_m = 0.004;  // one diameter: the face falls within one column step
  const auto m = measure_repose_angle(x, r, opt);
  EXPECT_GT(m.angle_deg, 80.0) << "standing face " << m.standing_face;
}

TEST(ReposeAngle, MeanAndSpread) {
  auto [mean, sd] = auger::dem::mean_and_spread({34.0, 36.0, 35.0});
  EXPECT_DOUBLE_EQ(mean, 35.0);
  EXPECT_DOUBLE_EQ(sd, 1.0);
}
