// Options of the diagnosis and its input checks (the end-to-end runs are in slow_diagnosis.cpp:
// a diagnosis with the signal features and the model error costs minutes on the test double).
#include <gtest/gtest.h>

#include "core/config.hpp"
#include "core/error.hpp"
#include "gap/diagnosis.hpp"
#include "tests/gap/support_analytic_simulator.hpp"

using namespace auger::gap;

TEST(GapOptions, DefaultConfigMatchesBuiltInBounds) {
  const GapOptions a = GapOptions::defaults();
  const GapOptions b = GapOptions::from_config(auger::Config::defaults());
  ASSERT_EQ(a.effects.size(), b.effects.size());
  for (std::size_t i = 0; i < a.effects.size(); ++i) {
    EXPECT_EQ(a.effects[i]->name(), b.effects[i]->name());
    for (std::size_t j = 0; j < a.effects[i]->parameters().size(); ++j) {
      EXPECT_DOUBLE_EQ(a.effects[i]->parameters()[j].lower, b.effects[i]->parameters()[j].lower);
      EXPECT_DOUBLE_EQ(a.effects[i]->parameters()[j].upper, b.effects[i]->parameters()[j].upper);
    }
  }
  EXPECT_DOUBLE_EQ(b.geometry.steady_depth_m(), 0.030 + 0.060);
  const auto c = auger::Config::from_string("[gap.stones]\nconsider = false\n", "t.toml");
  EXPECT_EQ(GapOptions::from_config(c).effects.size(), 5u);
  // Reversed bounds are refused (at load by core/config_rules, whichever reader meets them first).
  EXPECT_THROW(GapOptions::from_config(
                   auger::Config::from_string("[gap.sensor]\ntau_s = [0.1, 0.0]\n", "t.toml")),
               auger::InputError);
  // The model error: on by default with the built-in bounds; its bounds must hold the identity.
  ASSERT_TRUE(b.discrepancy);
  for (std::size_t j = 0; j < 2; ++j) {
    EXPECT_DOUBLE_EQ(a.discrepancy->parameters()[j].lower, b.discrepancy->parameters()[j].lower);
    EXPECT_DOUBLE_EQ(a.discrepancy->parameters()[j].upper, b.discrepancy->parameters()[j].upper);
  }
  EXPECT_THROW(GapOptions::from_config(
                   auger::Config::from_string("[gap.model]\nscale = [1.2, 2.0]\n", "t.toml")),
               auger::InputError);
  EXPECT_FALSE(GapOptions::from_config(
                   auger::Config::from_string("[gap.model]\nconsider = false\n", "t.toml"))
                   .discrepancy);
  // Layer tops the bed maker cannot split the bed at (a lift thinner than two particle
  // diameters) are refused before any run, naming the bounds' key and the limits.
  for (const char* bounds : {"[0.01, 0.08]", "[0.02, 0.11]"}) {
    std::string m = "no error";
    try {
      GapOptions::from_config(auger::Config::from_string(
          std::string("[gap.layers]\ntop_depth_m = ") + bounds + "\n", "t.toml"));
    } catch (const auger::InputError& e) {
      m = e.what();
    }
    EXPECT_NE(m.find("gap.layers.top_depth_m"), std::string::npos) << m;
    EXPECT_NE(m.find("(0.016, 0.104)"), std::string::npos) << m;
  }
  // Self-test plan: controls and mis-set soils must fit in the trials.
  EXPECT_THROW(
      GapOptions::from_config(auger::Config::from_string("[gap.selftest]\ntrials = 3\n", "t.toml")),
      auger::InputError);
}

TEST(Diagnose, RefusesTooFewCases) {
  AnalyticDrillSimulator sim;
  MeasuredData d;
  d.source = "two cases";
  for (const auto& c : selftest_conditions(2, 1)) d.cases.push_back({c, sim.simulate(c, {}), {}});
  EXPECT_THROW(diagnose(d, sim, GapOptions::defaults()), auger::InputError);
}
