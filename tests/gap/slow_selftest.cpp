// Blind self-test of the whole diagnosis on the analytic test double: 10 generated cases per
// trial, 10 trials (2 controls with no effect, 2 with a mis-set model soil and no effect, 6 with
// one hidden effect each): identification rate, control verdicts and held-out shrinkage. Slow.
#include <gtest/gtest.h>

#include <iostream>

#include "gap/diagnosis.hpp"
#include "tests/gap/support_analytic_simulator.hpp"

using namespace auger::gap;

TEST(SelftestSlow, TenTrialsWithControlsAndAMisSetSoil) {
  AnalyticDrillSimulator sim;
  GapOptions o = GapOptions::defaults();  // 10 trials: 2 controls, 2 mis-set soils, 6 effects
  const auto r = selftest(sim, 10, 2026, o);
  for (const auto& t : r["trial_results"])
    std::cout << t["kind"].get<std::string>() << ": " << t["hidden"].get<std::string>() << " -> "
              << t["found"].get<std::string>() << " (" << t["verdict"].get<std::string>()
              << ")  shrink " << t["shrink_pct"].get<double>() << " %  fitted "
              << t["fitted"].dump() << " model " << t["fitted_model"].dump() << "  true "
              << t["parameters"].dump() << "\n    " << t["where_sentence"].get<std::string>()
              << "\n";
  std::cout << "identified " << r["identified"] << " of " << r["trials"] << " (effects "
            << r["effects_identified"] << " of " << r["effect_trials"] << ", controls "
            << r["controls_right"] << " of " << r["control_trials"] << "), mean shrink "
            << r["mean_shrink_pct"] << " %, " << r["cost"]["wall_s"] << " s\n";
  EXPECT_EQ(r["cases"], 10);
  EXPECT_EQ(r["trials"], 10);
  EXPECT_EQ(r["control_trials"], 4);
  // Every control, the mis-set soils included, must come out "no unmodelled effect".
  EXPECT_EQ(r["controls_right"], 4) << r["control_verdicts"].dump(1);
  // The post-processing effects have signatures no soil effect has (level before contact; lag).
  for (const auto& t : r["trial_results"])
    if (t["hidden"] == "drivetrain" || t["hidden"] == "sensor") {
      EXPECT_TRUE(t["identified"].get<bool>()) << t.dump();
    }
  EXPECT_GE(r["identified"].get<int>(), 9);
  EXPECT_GT(r["mean_shrink_pct"].get<double>(), 50.0);
}
