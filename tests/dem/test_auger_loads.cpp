// Signs and magnitudes of the auger loads (PHYSICS.md "Auger loads"): a pure-rotation case where
// the soil resists the blade gives positive torque and Fx; soil pushing back up gives Fy > 0.
#include <gtest/gtest.h>

#include "dem/auger_loads.hpp"

using auger::dem::AugerLoadAccumulator;
using Eigen::Vector3d;

namespace {
// Auger axis along z through the origin, turning clockwise seen from above (ω along −z),
// feeding down (−z).
const Vector3d kOmegaHat(0, 0, -1), kFeedHat(0, 0, -1);
}  // namespace

TEST(AugerLoads, ResistedRotationGivesPositiveTorqueAndFx) {
  AugerLoadAccumulator acc(Vector3d::Zero(), kOmegaHat, kFeedHat);
  // At (r, 0, 0) the blade moves along ω̂ × e_r = (0,0,−1) × (1,0,0) = (0,−1,0); soil resists: +y.
  const double r = 0.04, f = 10.0;
  acc.add(Vector3d(r, 0, -0.05), Vector3d(0, f, 0));
  EXPECT_NEAR(acc.loads().torque_nm, r * f, 1e-12);
  EXPECT_NEAR(acc.loads().fx_n, f, 1e-12);
  EXPECT_NEAR(acc.loads().fy_n, 0, 1e-12);
  EXPECT_NEAR(acc.loads().fz_n, 0, 1e-12);
}

TEST(AugerLoads, SymmetricResistanceCancelsInWorldFrameButNotInBladeFrame) {
  AugerLoadAccumulator acc(Vector3d::Zero(), kOmegaHat, kFeedHat);
  const double r = 0.03, f = 2.0;
  acc.add(Vector3d(r, 0, 0), Vector3d(0, f, 0));
  acc.add(Vector3d(-r, 0, 0), Vector3d(0, -f, 0));
  EXPECT_NEAR(acc.loads().torque_nm, 2 * r * f, 1e-12);
  EXPECT_NEAR(acc.loads().fx_n, 2 * f, 1e-12);  // summed in the turning frame
}

TEST(AugerLoads, SoilPushingUpOpposesFeedAndInwardIsPositive) {
  AugerLoadAccumulator acc(Vector3d::Zero(), kOmegaHat, kFeedHat);
  acc.add(Vector3d(0, 0.02, -0.01), Vector3d(0, -3.0, 5.0));  // up and towards the axis
  EXPECT_NEAR(acc.loads().fy_n, 5.0, 1e-12);
  EXPECT_NEAR(acc.loads().fz_n, 3.0, 1e-12);
  EXPECT_NEAR(acc.loads().total_n(), std::sqrt(34.0), 1e-12);
}

TEST(AugerLoads, PowerAndPaperPower) {
  auger::dem::AugerLoads l;
  l.torque_nm = 30.0;
  l.fy_n = 100.0;
  const double w = auger::dem::rpm_to_rad_s(100.0);
  EXPECT_NEAR(l.power_w(w, 0.05), 30.0 * w + 5.0, 1e-9);
  // The seed paper's optimum: 30 N m at 100 rpm is 0.314 kW.
  EXPECT_NEAR(auger::dem::paper_power_kw(30.0, 100.0), 0.314, 5e-4);
}
