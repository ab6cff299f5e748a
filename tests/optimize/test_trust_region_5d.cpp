// The full five-variable study of the default config on the analytic drill with geometry.
#include <gtest/gtest.h>

#include "core/config.hpp"
#include "optimize/study.hpp"
#include "support_analytic_drill.hpp"

namespace {
using namespace auger::optimize;
using auger::optimize::testing::AnalyticDrill;
using auger::optimize::testing::AnalyticDrillWithGeometry;

TEST(TrustRegion5D, DefaultStudyFindsSpeedFeedAndGeometryOptimum) {
  // The default [optimize] section: five free variables, budget 40 (22 initial points).
  for (const std::uint64_t seed : {1u, 4u}) {
    AnalyticDrillWithGeometry ev(0.002);
    StudyOptions o;
    o.threads = 2;
    o.seed = seed;
    const auto s = run_study(auger::Config::defaults(), ev, o);
    SCOPED_TRACE("seed " + std::to_string(seed) + ": " + s.dump().substr(0, 3000));
    const auto& x = s.at("optimum");
    EXPECT_NEAR(x.at("speed_rpm").get<double>() / AnalyticDrill::speed_opt(), 1.0, 0.08);
    EXPECT_NEAR(x.at("feed_m_s").get<double>() / AnalyticDrill::feed_opt(), 1.0, 0.08);
    EXPECT_NEAR(x.at("pitch_m").get<double>(), AnalyticDrillWithGeometry::kBest[0],
                0.1 * AnalyticDrillWithGeometry::kRange[0]);
    EXPECT_NEAR(x.at("blade_thickness_m").get<double>(), AnalyticDrillWithGeometry::kBest[1],
                0.1 * AnalyticDrillWithGeometry::kRange[1]);
    EXPECT_NEAR(x.at("outer_diameter_m").get<double>(), AnalyticDrillWithGeometry::kBest[2],
                0.1 * AnalyticDrillWithGeometry::kRange[2]);
    EXPECT_NEAR(s.at("power_w").get<double>() / AnalyticDrill::cost_opt(), 1.0, 0.015);
    EXPECT_LT(s.at("constraints").at("torque_nm").at("value").get<double>(), 30.0 * 1.01);
    EXPECT_LE(s.at("evaluations").get<int>(), 40);
  }
}

}  // namespace
