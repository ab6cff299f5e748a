// Blind self-test of the whole diagnosis on 10 generated cases, every candidate effect hidden
// once (six trials): identification rate and held-out shrinkage. Slow (about a minute of CPU).
#include <gtest/gtest.h>

#include <iostream>

#include "gap/analytic_simulator.hpp"
#include "gap/diagnosis.hpp"

using namespace auger::gap;

TEST(SelftestSlow, TenCasesEveryEffectHiddenOnce) {
  AnalyticDrillSimulator sim;
  GapOptions o = GapOptions::defaults();
  o.selftest_trials = static_cast<int>(o.effects.size());
  const auto r = selftest(sim, 10, 2026, o);
  for (const auto& t : r["trial_results"])
    std::cout << t["hidden"].get<std::string>() << " -> " << t["found"].get<std::string>() << "  shrink "
              << t["shrink_pct"].get<double>() << " %  fitted " << t["fitted"].dump() << "  true "
              << t["parameters"].dump() << "\n";
  std::cout << "identified " << r["identified"] << " of " << r["trials"] << ", mean shrink " << r["mean_shrink_pct"]
            << " %\n";
  EXPECT_EQ(r["cases"], 10);
  EXPECT_EQ(r["trials"], 6);
  // The post-processing effects have signatures no soil effect has (torque before contact;
  // lower peaks at unchanged means): they must be found.
  for (const auto& t : r["trial_results"])
    if (t["hidden"] == "drivetrain" || t["hidden"] == "sensor") {
      EXPECT_TRUE(t["identified"].get<bool>()) << t.dump();
    }
  // Soil effects may be confused (stones and adhesion both raise the torque; the stone spikes
  // fall elsewhere in each realisation). Measured at seed 2026: 6 of 6, mean shrink 52.6 %.
  EXPECT_GE(r["identified"].get<int>(), 4);
  EXPECT_GT(r["mean_shrink_pct"].get<double>(), 35.0);
}
