// The soil-effect surrogate (gap/surrogate.hpp): exact for a response that is multilinear in the
// effect parameters, node records fetched once per operating point and reused, queries on a
// node need no far corners, baseline / other realisations / unknown keys go to the exact
// simulator, node records on another time grid are resampled, bad levels refused.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/error.hpp"
#include "gap/diagnosis.hpp"
#include "gap/surrogate.hpp"

namespace {

using auger::gap::CaseConditions;
using auger::gap::EffectSettings;
using auger::gap::Signals;

/// Torque bilinear in the stone fraction f and diameter d, adhesion energy g enters linearly;
/// the record's time grid depends on the settings (a node may be sampled differently).
class Bilinear final : public auger::gap::CaseSimulator {
 public:
  std::vector<EffectSettings> calls;
  Signals simulate(const CaseConditions& c, const EffectSettings& s) override {
    calls.push_back(s);
    const double f = s.value("soil.stones.volume_fraction", 0.0),
                 d = s.value("soil.stones.diameter_m", 0.01);
    const double g = s.value("soil.adhesion.surface_energy_j_m2", 0.0);
    const double dt = f > 0.1 ? 0.004 : 0.005;  // another sampling on some nodes
    Signals out;
    for (double t = 0.0; t <= 1.0 + 1e-12; t += dt) {
      out.t_s.push_back(t);
      out.depth_m.push_back(0.02 * t - 0.005);
      const double shape = 1.0 + t;  // linear in t: resampling is exact too
      out.torque_nm.push_back(shape * (1.0 + 20.0 * f + 100.0 * d + 3000.0 * f * d + 0.1 * g) *
                              c.speed_rpm / 100.0);
      out.fx_n.push_back(shape * (2.0 + 5.0 * f));
      out.fy_n.push_back(shape * (3.0 + 0.5 * g));
      out.fz_n.push_back(shape);
    }
    return out;
  }
};

/// The standard candidates with the stones reduced to fraction and diameter (the bilinear
/// response's two axes): f in [0, 0.15], d in [0.010, 0.030].
std::vector<std::shared_ptr<const auger::gap::Effect>> candidates() {
  auto effects = auger::gap::GapOptions::defaults().effects;
  for (auto& e : effects)
    if (e->name() == "stones") {
      auto p = e->parameters();
      p.resize(2);
      e = std::make_shared<auger::gap::SoilEffect>("stones", e->meaning(), p);
    }
  return effects;
}

double torque_at(const Signals& s, double t) {
  for (std::size_t i = 0; i < s.t_s.size(); ++i)
    if (std::abs(s.t_s[i] - t) < 1e-9) return s.torque_nm[i];
  ADD_FAILURE() << "no sample at t = " << t;
  return NAN;
}

TEST(Surrogate, ExactForMultilinearResponseAndReusesNodes) {
  Bilinear exact;
  auger::gap::SurrogateSimulator sur(exact, candidates(), 2);
  const CaseConditions c{"c", 200.0, 0.05, {}};
  EffectSettings q;
  q.values = {{"soil.stones.volume_fraction", 0.07}, {"soil.stones.diameter_m", 0.018}};
  const Signals s = sur.simulate(c, q);
  Bilinear truth;
  const Signals t = truth.simulate(c, q);
  ASSERT_EQ(s.t_s.size(), s.torque_nm.size());
  for (double time : {0.0, 0.25, 0.5, 1.0})
    EXPECT_NEAR(torque_at(s, time), torque_at(t, time), 1e-9) << time;
  EXPECT_EQ(exact.calls.size(), 4u);  // the four corners of the stone grid
  for (const auto& call : exact.calls) EXPECT_EQ(call.realisation, 0u);
  EXPECT_EQ(sur.node_runs(), 4u);
  // Another query in the same cell: no new runs; another operating point: four new ones.
  q.values["soil.stones.volume_fraction"] = 0.02;
  sur.simulate(c, q);
  EXPECT_EQ(exact.calls.size(), 4u);
  sur.simulate({"c2", 400.0, 0.05, {}}, q);
  EXPECT_EQ(exact.calls.size(), 8u);
  EXPECT_EQ(sur.interpolations(), 3u);
}

TEST(Surrogate, QueryOnANodeNeedsOnlyThatNode) {
  Bilinear exact;
  auger::gap::SurrogateSimulator sur(exact, candidates(), 3);
  EffectSettings q;
  q.values = {{"soil.adhesion.surface_energy_j_m2", 5.0}};  // the middle of [0, 10] with 3 levels
  const Signals s = sur.simulate({"c", 100.0, 0.03, {}}, q);
  ASSERT_EQ(exact.calls.size(), 1u);
  EXPECT_DOUBLE_EQ(exact.calls[0].value("soil.adhesion.surface_energy_j_m2", -1.0), 5.0);
  EXPECT_NEAR(s.fy_n.back(), 2.0 * (3.0 + 2.5), 1e-12);
  // Beyond the bounds the value is clamped to the last node.
  q.values["soil.adhesion.surface_energy_j_m2"] = 12.0;
  const Signals clamped = sur.simulate({"c", 100.0, 0.03, {}}, q);
  ASSERT_EQ(exact.calls.size(), 2u);
  EXPECT_DOUBLE_EQ(exact.calls[1].value("soil.adhesion.surface_energy_j_m2", -1.0), 10.0);
  EXPECT_NEAR(clamped.fy_n.back(), 2.0 * (3.0 + 5.0), 1e-12);
}

TEST(Surrogate, BaselineOtherRealisationAndUnknownKeysRunExactly) {
  Bilinear exact;
  auger::gap::SurrogateSimulator sur(exact, candidates(), 2);
  const CaseConditions c{"c", 300.0, 0.07, {}};
  sur.simulate(c, {});
  EffectSettings other;
  other.values = {{"soil.stones.volume_fraction", 0.07}, {"soil.stones.diameter_m", 0.018}};
  other.realisation = 2;
  sur.simulate(c, other);
  EffectSettings unknown;
  unknown.values = {{"soil.stones.volume_fraction", 0.07}};  // not the stone effect's full key set
  sur.simulate(c, unknown);
  ASSERT_EQ(exact.calls.size(), 3u);
  EXPECT_TRUE(exact.calls[0].values.empty());
  EXPECT_EQ(exact.calls[1].realisation, 2u);
  EXPECT_DOUBLE_EQ(exact.calls[1].value("soil.stones.volume_fraction", 0.0), 0.07);
  EXPECT_EQ(exact.calls[2].values.size(), 1u);
  EXPECT_EQ(sur.exact_runs(), 3u);
  EXPECT_EQ(sur.interpolations(), 0u);
}

TEST(Surrogate, ResampleIsLinearAndHeldOutside) {
  const std::vector<double> t = {0.0, 1.0, 3.0}, x = {1.0, 3.0, 7.0};
  const auto y = auger::gap::resample(t, x, {-1.0, 0.5, 2.0, 3.0, 4.0});
  ASSERT_EQ(y.size(), 5u);
  EXPECT_DOUBLE_EQ(y[0], 1.0);
  EXPECT_DOUBLE_EQ(y[1], 2.0);
  EXPECT_DOUBLE_EQ(y[2], 5.0);
  EXPECT_DOUBLE_EQ(y[3], 7.0);
  EXPECT_DOUBLE_EQ(y[4], 7.0);
}

TEST(Surrogate, FewerThanTwoLevelsRefused) {
  Bilinear exact;
  EXPECT_THROW(auger::gap::SurrogateSimulator(exact, candidates(), 1), auger::InputError);
}

}  // namespace
