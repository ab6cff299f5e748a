// Post-processing effects against their closed forms, and every effect changing the loads the
// way its physics says (on the analytic test double for the soil effects).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <numeric>

#include "gap/effects.hpp"
#include "tests/gap/support_analytic_simulator.hpp"

using namespace auger::gap;

namespace {

std::vector<double> time_axis(double dt, std::size_t n) {
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = static_cast<double>(i) * dt;
  return t;
}

double mean_where(const Signals& s, const std::vector<double>& v, double d_lo, double d_hi) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (s.depth_m[i] >= d_lo && s.depth_m[i] < d_hi) {
      sum += v[i];
      ++n;
    }
  return sum / n;
}

std::size_t argmax(const std::vector<double>& v) {
  return static_cast<std::size_t>(std::max_element(v.begin(), v.end()) - v.begin());
}

const CaseConditions kCase{"c", 200.0, 0.05, {}};

}  // namespace

TEST(SensorDynamics, StepResponseIsOneMinusExp) {
  const double tau = 0.02;
  const auto t = time_axis(1e-3, 200);
  std::vector<double> x(t.size(), 1.0);
  x[0] = 0.0;  // step between the first two samples (linear ramp over 1 ms)
  const auto y = first_order_lowpass(t, x, tau);
  // Response to a unit ramp of duration h, then constant: exact 1 - (tau/h)(e^{h/tau} - 1)
  // e^{-t/tau}.
  const double h = 1e-3;
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double exact = 1.0 - tau / h * (std::exp(h / tau) - 1.0) * std::exp(-t[i] / tau);
    EXPECT_NEAR(y[i], exact, 1e-12) << i;
  }
}

TEST(SensorDynamics, SineAmplitudeAndPhaseOfFirstOrderLowPass) {
  const double tau = 0.01, f = 10.0, w = 2 * std::numbers::pi * f;
  const auto t = time_axis(2e-4, 20000);  // 4 s, steady state after ~100 tau
  std::vector<double> x(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) x[i] = 3.0 + std::sin(w * t[i]);
  const auto y = first_order_lowpass(t, x, tau);
  // Over the last second: amplitude 1/sqrt(1 + (w tau)^2), lag atan(w tau)/w, mean kept.
  double mean = 0.0, amp = 0.0;
  const std::size_t i0 = 15000;
  for (std::size_t i = i0; i < t.size(); ++i) {
    mean += y[i];
    amp = std::max(amp, y[i] - 3.0);
  }
  mean /= static_cast<double>(t.size() - i0);
  EXPECT_NEAR(mean, 3.0, 2e-3);
  EXPECT_NEAR(amp, 1.0 / std::sqrt(1.0 + w * tau * w * tau), 1e-3);
  const double lag = std::atan(w * tau) / w;
  for (std::size_t i = i0; i < t.size(); i += 37) {
    const double expected = 3.0 + std::sin(w * (t[i] - lag)) / std::sqrt(1.0 + w * tau * w * tau);
    EXPECT_NEAR(y[i], expected, 2e-4);
  }
}

TEST(SensorDynamics, DelayShiftsByInterpolation) {
  const auto t = time_axis(0.01, 100);
  std::vector<double> x(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) x[i] = 2.0 * t[i] + 1.0;
  const auto y = delayed(t, x, 0.025);
  for (std::size_t i = 3; i < t.size(); ++i) EXPECT_NEAR(y[i], 2.0 * (t[i] - 0.025) + 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(y[0], 1.0);  // before the record: the first value holds
}

TEST(SensorDynamics, LowersAndDelaysThePeakAndKeepsTheMean) {
  AnalyticDrillSimulator sim;
  Signals base = sim.simulate(kCase, {});
  Signals meas = base;
  SensorDynamics sensor;
  const double params[] = {0.02, 0.01};
  sensor.apply(kCase, params, meas);
  const double peak_b = *std::max_element(base.torque_nm.begin(), base.torque_nm.end());
  const double peak_m = *std::max_element(meas.torque_nm.begin(), meas.torque_nm.end());
  EXPECT_LT(peak_m, 0.97 * peak_b);
  // An isolated load pulse (a stone): lower and later.
  Signals pulse;
  pulse.t_s = time_axis(1e-3, 400);
  pulse.depth_m.assign(400, 0.1);
  pulse.torque_nm.assign(400, 0.0);
  for (std::size_t i = 100; i <= 120; ++i)
    pulse.torque_nm[i] = std::sin(std::numbers::pi * (i - 100) / 20.0);
  Signals seen = pulse;
  sensor.apply(kCase, params, seen);
  EXPECT_LT(*std::max_element(seen.torque_nm.begin(), seen.torque_nm.end()), 0.5);
  EXPECT_GT(argmax(seen.torque_nm),
            argmax(pulse.torque_nm) + 10);  // delay 10 ms plus the filter lag
  // A 10 mm delay moves features by 0.5 mm of depth; the mean over steady cutting stays.
  const double mb = mean_where(base, base.torque_nm, 0.095, 0.145),
               mm = mean_where(meas, meas.torque_nm, 0.095, 0.145);
  EXPECT_NEAR(mm / mb, 1.0, 0.01);
}

TEST(DrivetrainLosses, OffsetBeforeContactGrowingWithSpeed) {
  AnalyticDrillSimulator sim;
  DrivetrainLosses dt;
  const double params[] = {1.5, 0.01};
  for (double n : {100.0, 400.0}) {
    const CaseConditions c{"c", n, 0.05, {}};
    Signals base = sim.simulate(c, {});
    Signals with = base;
    dt.apply(c, params, with);
    EXPECT_NEAR(mean_where(base, base.torque_nm, -1.0, 0.0), 0.0, 1e-12);  // no soil, no torque
    EXPECT_NEAR(mean_where(with, with.torque_nm, -1.0, 0.0), 1.5 + 0.01 * n, 1e-9);
    EXPECT_NEAR(
        mean_where(with, with.torque_nm, 0.1, 0.14) - mean_where(base, base.torque_nm, 0.1, 0.14),
        1.5 + 0.01 * n, 1e-9);
    EXPECT_EQ(with.fx_n, base.fx_n);  // forces unchanged
  }
}

TEST(SoilEffects, ParametersTravelAsConfigKeys) {
  auto stones = make_stones();
  EXPECT_FALSE(stones->post_processing());
  EffectSettings s;
  const double p[] = {0.05, 0.02, 5e7};
  stones->configure(p, s);
  EXPECT_DOUBLE_EQ(s.value("soil.stones.volume_fraction", 0.0), 0.05);
  EXPECT_DOUBLE_EQ(s.value("soil.stones.diameter_m", 0.0), 0.02);
  EXPECT_DOUBLE_EQ(s.value("soil.stones.shear_modulus_pa", 0.0), 5e7);
  EXPECT_FALSE(s.has("soil.psd.log_sd"));
  for (const auto& e : standard_effects()) {
    EXPECT_FALSE(e->meaning().empty()) << e->name();
    for (const auto& q : e->parameters()) {
      EXPECT_LT(q.lower, q.upper) << e->name() << "." << q.name;
      EXPECT_FALSE(q.meaning.empty());
      EXPECT_EQ(q.config_key.empty(), e->post_processing()) << e->name() << "." << q.name;
    }
  }
}

TEST(SoilEffects, StonesRaiseMeanAndAddSpikes) {
  AnalyticDrillSimulator sim;
  const Signals base = sim.simulate(kCase, {});
  EffectSettings s;
  s.values = {{"soil.stones.volume_fraction", 0.1}, {"soil.stones.diameter_m", 0.02}};
  const Signals st = sim.simulate(kCase, s);
  const double rise =
      mean_where(st, st.torque_nm, 0.1, 0.15) / mean_where(base, base.torque_nm, 0.1, 0.15);
  EXPECT_GT(rise, 1.1);
  // Spikes: the largest excess over the baseline is far above the mean rise.
  double excess = 0.0;
  for (std::size_t i = 0; i < st.torque_nm.size(); ++i)
    excess = std::max(excess, st.torque_nm[i] - base.torque_nm[i] * rise);
  EXPECT_GT(excess, 0.5 * sim.model().stone_spike_nm);
  EXPECT_NEAR(mean_where(st, st.torque_nm, -1.0, 0.0), 0.0, 1e-12);  // nothing before contact
}

TEST(SoilEffects, CompactionLayerActsOnlyBelowItsTop) {
  AnalyticDrillSimulator sim;
  const Signals base = sim.simulate(kCase, {});
  for (const auto& values : std::vector<std::map<std::string, double>>{
           {{"soil.layer.top_depth_m", 0.08},
            {"soil.layer.compaction_pressure_pa", 4e4}},  // denser
           {{"soil.layer.top_depth_m", 0.08},
            {"soil.layer.surface_energy_ratio", 2.5}}}) {  // more cohesive
    EffectSettings s;
    s.values = values;
    const Signals l = sim.simulate(kCase, s);
    // The tip reaches the layer at d = 0.08 m, the cut at the flight start at L_t + 0.08 = 0.11 m.
    EXPECT_NEAR(
        mean_where(l, l.torque_nm, 0.0, 0.075) / mean_where(base, base.torque_nm, 0.0, 0.075), 1.0,
        0.005);
    EXPECT_GT(mean_where(l, l.torque_nm, 0.13, 0.15) / mean_where(base, base.torque_nm, 0.13, 0.15),
              1.15);
  }
}

TEST(SoilEffects, AdhesionGrowsWithContactArea) {
  AnalyticDrillSimulator sim;
  const Signals base = sim.simulate(kCase, {});
  EffectSettings s;
  s.values = {{"soil.adhesion.surface_energy_j_m2", 5.0}};
  const Signals a = sim.simulate(kCase, s);
  const double early =
      mean_where(a, a.torque_nm, 0.03, 0.05) - mean_where(base, base.torque_nm, 0.03, 0.05);
  const double late =
      mean_where(a, a.torque_nm, 0.12, 0.15) - mean_where(base, base.torque_nm, 0.12, 0.15);
  EXPECT_GT(early, 0.0);
  EXPECT_GT(late, 3.0 * early);  // contact area ~ buried flight length
  // Same rise at every speed: adhesion depends on area, not on n.
  const CaseConditions fast{"c", 400.0, 0.05, {}};
  const double late_fast =
      mean_where(sim.simulate(fast, s), sim.simulate(fast, s).torque_nm, 0.12, 0.15) -
      mean_where(sim.simulate(fast, {}), sim.simulate(fast, {}).torque_nm, 0.12, 0.15);
  EXPECT_NEAR(late_fast / late, 1.0, 0.05);
}

TEST(SoilEffects, SizeDistributionRaisesFluctuations) {
  AnalyticDrillSimulator sim;
  auto fluct = [](const Signals& s) {
    std::vector<double> v;
    for (std::size_t i = 0; i < s.torque_nm.size(); ++i)
      if (s.depth_m[i] > 0.1) v.push_back(s.torque_nm[i]);
    const double m = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
    double ss = 0.0;
    for (double x : v) ss += (x - m) * (x - m);
    return std::sqrt(ss / static_cast<double>(v.size() - 1));
  };
  EffectSettings s;
  s.values = {{"soil.psd.log_sd", 0.4}};
  EXPECT_GT(fluct(sim.simulate(kCase, s)), 1.15 * fluct(sim.simulate(kCase, {})));
}

TEST(AnalyticSimulator, DeterministicPerRealisation) {
  AnalyticDrillSimulator sim;
  EffectSettings a, b;
  b.realisation = 3;
  EXPECT_EQ(sim.simulate(kCase, a).torque_nm, sim.simulate(kCase, a).torque_nm);
  EXPECT_NE(sim.simulate(kCase, a).torque_nm, sim.simulate(kCase, b).torque_nm);
  // Torque grows with speed (conveying inertia) as in the seed paper's Table 11.
  const Signals slow = sim.simulate({"c", 100.0, 0.05, {}}, a),
                fast = sim.simulate({"c", 400.0, 0.05, {}}, a);
  EXPECT_GT(mean_where(fast, fast.torque_nm, 0.1, 0.15),
            mean_where(slow, slow.torque_nm, 0.1, 0.15));
}
