// The repose-angle measurement recovers the slope of synthetic heaps of known angle.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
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
  // The fitted line lies on the surface: in the middle of the fitting band it is within a
  // particle diameter of the heap's surface line (column tops sit up to one diameter below it).
  const double t = std::tan(angle * std::numbers::pi / 180.0);
  const double z_mid = 0.5 * (m.band_lo_z_m + m.band_hi_z_m);
  const double s_mid = std::max(0.0, crest) + (h - z_mid) / t;
  EXPECT_NEAR(m.intercept_m + m.slope * s_mid, z_mid, 2 * kRadius_m);
  EXPECT_LT(m.band_lo_z_m, m.band_hi_z_m);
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

// A block that slid out and stands: a terrace (80 mm to s = 30 mm, 50 mm to s = 70 mm) and a
// vertical front. A line through the 20-80 % band would lie along the 50 mm terrace (a few
// degrees); the 50 mm cliff makes it a standing face measured by its steepest step.
TEST(ReposeAngle, TerraceWithACliffIsAStandingFaceNotAShallowSlope) {
  std::vector<Eigen::Vector3d> x;
  std::vector<double> r;
  const double d = 2 * kRadius_m;
  for (double s = kRadius_m; s < 0.07; s += d)
    for (double l = kRadius_m; l < 0.1; l += d)
      for (double z = kRadius_m; z + kRadius_m <= (s < 0.03 ? 0.08 : 0.05); z += d) {
        x.emplace_back(s, l, z);
        r.push_back(kRadius_m);
      }
  const auto m = measure_repose_angle(x, r, ReposeOptions{});
  EXPECT_TRUE(m.standing_face);
  EXPECT_GT(m.angle_deg, 80.0);
  EXPECT_DOUBLE_EQ(m.angle_deg, m.steepest_step_deg);
}

TEST(ReposeAngle, ProfilePictureShowsSurfaceBandAndFit) {
  std::vector<Eigen::Vector3d> x;
  std::vector<double> r;
  make_heap(35.0, 0.06, 0.01, 5, x, r);
  const auto m = measure_repose_angle(x, r, ReposeOptions{});
  const auto path = std::filesystem::path(::testing::TempDir()) / "repose_profile.svg";
  std::filesystem::remove(path);
  auger::dem::write_repose_profile_svg(path, m, "synthetic 35°");
  std::ifstream in(path);
  const std::string svg((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(svg.find("fitted line"), std::string::npos);
  EXPECT_NE(svg.find("fitting band"), std::string::npos);
  EXPECT_NE(svg.find("surface"), std::string::npos);
  EXPECT_NE(svg.find(fmt::format("{:.2f}°", m.angle_deg)), std::string::npos);
}

TEST(ReposeAngle, MeanAndSpread) {
  auto [mean, sd] = auger::dem::mean_and_spread({34.0, 36.0, 35.0});
  EXPECT_DOUBLE_EQ(mean, 35.0);
  EXPECT_DOUBLE_EQ(sd, 1.0);
}
