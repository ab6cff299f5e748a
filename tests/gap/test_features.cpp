// Signal features against closed forms (profile, slope, spikes, lag), and each effect's signature
// on them: what its physics says it changes, and what it leaves alone (on the analytic test
// double for the soil effects; the post-processing effects and the model error act on any record).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "gap/effects.hpp"
#include "gap/features.hpp"
#include "tests/gap/support_analytic_simulator.hpp"

using namespace auger::gap;

namespace {

/// A record at dt: depth (t - t_contact) v, torque f(depth) in soil, 0 in air.
Signals ramp_record(double dt, double t_end, double t_contact, double v, double slope_nm_per_m) {
  Signals s;
  for (double t = 0.0; t <= t_end + 1e-12; t += dt) {
    const double d = v * (t - t_contact);
    s.t_s.push_back(t);
    s.depth_m.push_back(d);
    s.torque_nm.push_back(d > 0.0 ? slope_nm_per_m * d : 0.0);
  }
  return s;
}

double feature(const std::map<FeatureKey, double>& f, Signal sig, Statistic st, int lo_um = 0,
               int hi_um = 0) {
  for (const auto& [k, v] : f)
    if (k.signal == sig && k.statistic == st && k.depth_lo_um == lo_um && k.depth_hi_um == hi_um)
      return v;
  return NAN;
}

double level(const std::map<FeatureKey, double>& f, Signal sig) {
  const auto it = f.find({sig, Phase::before_contact, Statistic::mean});
  return it == f.end() ? NAN : it->second;
}

const CaseConditions kCase{"c", 200.0, 0.05, {}};

FeatureOptions options() {
  FeatureOptions o;  // the default auger: tip 30 mm, pitch 60 mm
  return o;
}

/// Thresholds fixed by one record, as the diagnosis fixes them by the measured record.
std::map<Signal, SpikeScale> thresholds(const Signals& s, const FeatureOptions& o) {
  std::map<Signal, SpikeScale> t;
  for (Signal sig : kAllSignals) t[sig] = spike_scale(s, sig, o.spike_window_s, o.spike_threshold);
  return t;
}

}  // namespace

TEST(Features, ProfileAndSlopeOfALinearRamp) {
  // T = 200 N m/m x d: the mean over the 5 mm bin [35, 40) mm is 200 x 37.5 mm; the change over
  // a 20 mm band is 200 x 20 mm; the level in air is 0.
  const Signals s = ramp_record(0.002, 2.0, 0.4, 0.05, 200.0);
  const auto f = record_features(s, options(), {});
  EXPECT_NEAR(feature(f, Signal::torque, Statistic::profile, 35000, 40000), 200.0 * 0.0375, 0.02);
  EXPECT_NEAR(feature(f, Signal::torque, Statistic::slope, 20000, 40000), 200.0 * 0.020, 1e-9);
  EXPECT_NEAR(level(f, Signal::torque), 0.0, 1e-12);
  // No thresholds given: no spike features.
  EXPECT_TRUE(std::isnan(feature(f, Signal::torque, Statistic::spike_rate)));
}

TEST(Features, SpikesAboveTheLocalTrendAreCountedAndMeasured) {
  Signals s = ramp_record(0.002, 2.0, 0.0, 0.05, 200.0);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 0.05);
  for (double& x : s.torque_nm) x += g(rng);
  // Three half-sine pulses of 3 N m, 20 ms long, at 0.5, 1.0 and 1.5 s.
  for (double tc : {0.5, 1.0, 1.5})
    for (std::size_t i = 0; i < s.t_s.size(); ++i)
      if (std::abs(s.t_s[i] - tc) < 0.01)
        s.torque_nm[i] += 3.0 * std::cos(std::numbers::pi * (s.t_s[i] - tc) / 0.02);
  const SpikeScale sc = spike_scale(s, Signal::torque, 0.2, 4.0);
  EXPECT_NEAR(sc.median(), 4.0 * 0.05, 0.04);  // 4 robust sd of the noise
  const Spikes sp = find_spikes(s, Signal::torque, 0.2, sc);
  EXPECT_EQ(sp.count, 3u);
  EXPECT_NEAR(sp.mean_height, 3.0, 0.35);  // the pulses lift the median trend under them a little
  EXPECT_NEAR(sp.rate_per_m, 3.0 / 0.1, 0.5);  // 100 mm drilled
}

TEST(Features, LagOfADelayedRecordBelowOneSample) {
  // A rig-like record at 0.02 s with flight cycles; the copy is delayed by 37 ms (1.85 steps).
  Signals a = ramp_record(0.02, 3.0, 0.4, 0.04, 300.0);
  for (std::size_t i = 0; i < a.t_s.size(); ++i)
    if (a.depth_m[i] > 0.0)
      a.torque_nm[i] *= 1.0 + 0.1 * std::sin(2.0 * std::numbers::pi * 1.7 * a.t_s[i]);
  Signals b = a;
  b.torque_nm = delayed(b.t_s, b.torque_nm, 0.037);
  EXPECT_NEAR(record_lag_s(a, b, Signal::torque, 0.15), 0.037, 0.004);
  EXPECT_NEAR(record_lag_s(b, a, Signal::torque, 0.15), -0.037, 0.004);
  EXPECT_NEAR(record_lag_s(a, a, Signal::torque, 0.15), 0.0, 1e-9);
  // Too short a record for the search range: no lag.
  EXPECT_TRUE(std::isnan(record_lag_s(a, b, Signal::torque, 1.0)));
}

// ---------------------------------------------------------------- signatures of the effects

TEST(Signature, DrivetrainIsALevelInAirGrowingWithSpeedAndNothingElse) {
  AnalyticDrillSimulator sim;
  const Signals base = sim.simulate(kCase, {});
  const auto o = options();
  const auto thr = thresholds(base, o);
  Signals d = base;
  DrivetrainLosses e;
  const double p[] = {2.0, 0.01};
  e.apply(kCase, p, d);
  const auto fb = record_features(base, o, thr), fd = record_features(d, o, thr);
  EXPECT_NEAR(level(fd, Signal::torque) - level(fb, Signal::torque), 2.0 + 0.01 * 200.0, 1e-9);
  EXPECT_DOUBLE_EQ(level(fd, Signal::fy), level(fb, Signal::fy));  // forces untouched
  EXPECT_DOUBLE_EQ(feature(fd, Signal::torque, Statistic::spike_rate),
                   feature(fb, Signal::torque, Statistic::spike_rate));
  EXPECT_NEAR(record_lag_s(base, d, Signal::torque, o.max_lag_s), 0.0, 0.002);
  // The slope of every band is unchanged (a constant offset).
  EXPECT_NEAR(feature(fd, Signal::torque, Statistic::slope, 100000, 120000),
              feature(fb, Signal::torque, Statistic::slope, 100000, 120000), 1e-9);
}

TEST(Signature, SensorIsALagOfDelayPlusTimeConstantWithTheProfileKept) {
  AnalyticDrillSimulator sim;
  const Signals base = sim.simulate(kCase, {});
  const auto o = options();
  Signals d = base;
  SensorDynamics e;
  const double p[] = {0.02, 0.03};
  e.apply(kCase, p, d);
  // A first-order low-pass delays a ramp by tau; the transport delay adds t_d.
  // The group delay of the low-pass is tau for the slow parts of the record (the rise with
  // depth, the flight cycles) and less for the fast particle noise: the lag lies between t_d
  // and t_d + tau.
  for (Signal sig : {Signal::torque, Signal::fy}) {
    const double lag = record_lag_s(base, d, sig, o.max_lag_s);
    EXPECT_GT(lag, 0.03 - 0.002) << signal_name(sig);
    EXPECT_LT(lag, 0.05 + 0.003) << signal_name(sig);
  }
  const auto fb = record_features(base, o, {}), fd = record_features(d, o, {});
  // The profile shifts by v (t_d + tau) = 2.5 mm; the mean over steady cutting barely changes
  // (a 5 mm bin is a third of a revolution: its mean moves with the phase of the flight cycle).
  const FeatureKey mean{Signal::torque, Phase::steady_cutting, Statistic::mean};
  EXPECT_NEAR(fd.at(mean) / fb.at(mean), 1.0, 0.03);
  const double b = feature(fb, Signal::torque, Statistic::profile, 120000, 125000);
  EXPECT_NEAR(feature(fd, Signal::torque, Statistic::profile, 120000, 125000) / b, 1.0, 0.15);
  // Filtering lowers the fluctuation about the local trend.
  EXPECT_LT(spike_scale(d, Signal::torque, o.spike_window_s, o.spike_threshold).median(),
            0.8 * spike_scale(base, Signal::torque, o.spike_window_s, o.spike_threshold).median());
}

TEST(Signature, StonesAreSpikesNotAHigherMean) {
  AnalyticDrillSimulator sim;
  const Signals base = sim.simulate(kCase, {});
  const auto o = options();
  const auto thr = thresholds(base, o);
  EffectSettings s;
  s.values = {{"soil.stones.volume_fraction", 0.05},
              {"soil.stones.diameter_m", 0.02},
              {"soil.stones.shear_modulus_pa", 1e8}};
  const Signals st = sim.simulate(kCase, s);
  const auto fb = record_features(base, o, thr), fs = record_features(st, o, thr);
  const double rb = feature(fb, Signal::torque, Statistic::spike_rate),
               rs = feature(fs, Signal::torque, Statistic::spike_rate);
  EXPECT_GT(rs, 3.0 * rb + 20.0) << rb << " " << rs;  // many more spikes per metre
  EXPECT_GT(feature(fs, Signal::torque, Statistic::spike_height), 0.0);
  // The mean of a deep bin rises by less than a tenth; nothing before contact; no lag.
  const double pb = feature(fb, Signal::torque, Statistic::profile, 120000, 125000);
  EXPECT_LT(std::abs(feature(fs, Signal::torque, Statistic::profile, 120000, 125000) / pb - 1.0),
            0.15);
  EXPECT_NEAR(level(fs, Signal::torque), 0.0, 1e-12);
  // Softer stones give lower spikes (Hertz: force ~ E*^(2/5)).
  s.values["soil.stones.shear_modulus_pa"] = 2e7;
  const auto fsoft = record_features(sim.simulate(kCase, s), o, thr);
  EXPECT_LT(feature(fsoft, Signal::torque, Statistic::spike_height),
            feature(fs, Signal::torque, Statistic::spike_height));
}

TEST(Signature, CompactedLayerIsAChangeOfSlopeAtItsTop) {
  AnalyticDrillSimulator sim;
  const Signals base = sim.simulate(kCase, {});
  const auto o = options();
  EffectSettings s;
  s.values = {{"soil.layer.top_depth_m", 0.06},
              {"soil.layer.compaction_pressure_pa", 4e4},
              {"soil.layer.surface_energy_ratio", 2.0}};
  const auto fb = record_features(base, o, {}), fl = record_features(sim.simulate(kCase, s), o, {});
  // Above the top: the same profile; below it the rise across a band is steeper.
  EXPECT_NEAR(feature(fl, Signal::torque, Statistic::profile, 40000, 45000) /
                  feature(fb, Signal::torque, Statistic::profile, 40000, 45000),
              1.0, 0.01);
  EXPECT_NEAR(feature(fl, Signal::torque, Statistic::slope, 20000, 40000) /
                  feature(fb, Signal::torque, Statistic::slope, 20000, 40000),
              1.0, 0.02);
  EXPECT_GT(feature(fl, Signal::torque, Statistic::slope, 100000, 120000),
            1.2 * feature(fb, Signal::torque, Statistic::slope, 100000, 120000));
  EXPECT_NEAR(level(fl, Signal::torque), 0.0, 1e-12);
}

TEST(Signature, ModelErrorScalesTheSoilLoadsAndAddsNoLevelNoLagNoShape) {
  AnalyticDrillSimulator sim;
  const Signals base = sim.simulate(kCase, {});
  const auto o = options();
  ModelDiscrepancy m;
  Signals d = base;
  const double p[] = {1.3, 0.0};
  m.apply(kCase, p, d);
  const auto fb = record_features(base, o, {}), fd = record_features(d, o, {});
  for (int lo : {40000, 80000, 120000})
    EXPECT_NEAR(feature(fd, Signal::torque, Statistic::profile, lo, lo + 5000) /
                    feature(fb, Signal::torque, Statistic::profile, lo, lo + 5000),
                1.3, 1e-9);
  EXPECT_NEAR(level(fd, Signal::torque), level(fb, Signal::torque), 1e-12);
  EXPECT_NEAR(record_lag_s(base, d, Signal::torque, o.max_lag_s), 0.0, 1e-9);
  // The identity leaves the record as it is.
  Signals same = base;
  const auto id = m.identity();
  m.apply(kCase, id, same);
  EXPECT_EQ(same.torque_nm, base.torque_nm);
}

TEST(Signature, AdhesionIsATorqueGrowingWithDepthThatNeitherSpeedNorAxialForceShares) {
  AnalyticDrillSimulator sim;
  const auto o = options();
  EffectSettings s;
  s.values = {{"soil.adhesion.surface_energy_j_m2", 5.0}};
  auto rise = [&](const CaseConditions& c, Signal sig, int lo) {
    const auto fb = record_features(sim.simulate(c, {}), o, {}),
               fa = record_features(sim.simulate(c, s), o, {});
    return feature(fa, sig, Statistic::profile, lo, lo + 5000) -
           feature(fb, sig, Statistic::profile, lo, lo + 5000);
  };
  const CaseConditions fast{"c", 400.0, 0.05, {}};
  EXPECT_GT(rise(kCase, Signal::torque, 120000), 3.0 * rise(kCase, Signal::torque, 40000));
  EXPECT_NEAR(rise(fast, Signal::torque, 120000) / rise(kCase, Signal::torque, 120000), 1.0, 0.05);
  EXPECT_NEAR(rise(kCase, Signal::fy, 120000), 0.0, 1e-9);
}
