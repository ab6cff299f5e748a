// Drilling phases from the tip depth and the auger geometry; per-phase statistics against
// hand-computed values; scalar column names.
#include <gtest/gtest.h>

#include <cmath>

#include "gap/signals.hpp"

using namespace auger::gap;

TEST(Phases, BoundariesFollowTipLengthAndPitch) {
  PhaseGeometry g;  // tip 30 mm, pitch 60 mm, steady after one turn
  EXPECT_DOUBLE_EQ(g.steady_depth_m(), 0.090);
  EXPECT_EQ(phase_at(-0.001, g), Phase::before_contact);
  EXPECT_EQ(phase_at(0.0, g), Phase::tip_entry);
  EXPECT_EQ(phase_at(0.0299, g), Phase::tip_entry);
  EXPECT_EQ(phase_at(0.030, g), Phase::flight_engagement);
  EXPECT_EQ(phase_at(0.0899, g), Phase::flight_engagement);
  EXPECT_EQ(phase_at(0.090, g), Phase::steady_cutting);
  g.steady_after_turns = 0.5;
  EXPECT_EQ(phase_at(0.061, g), Phase::steady_cutting);
}

TEST(Features, MeanPeakAndSampleStdPerPhase) {
  Signals s;
  // Two samples before contact (1, 3), three in tip entry (2, 4, 9).
  s.t_s = {0, 1, 2, 3, 4};
  s.depth_m = {-0.02, -0.01, 0.0, 0.01, 0.02};
  s.torque_nm = {1, 3, 2, 4, 9};
  const auto f = time_series_features(s, PhaseGeometry{}, 2, true);
  EXPECT_DOUBLE_EQ(f.at({Signal::torque, Phase::before_contact, Statistic::mean}), 2.0);
  EXPECT_DOUBLE_EQ(f.at({Signal::torque, Phase::before_contact, Statistic::peak}), 3.0);
  EXPECT_NEAR(f.at({Signal::torque, Phase::before_contact, Statistic::fluctuation}), std::sqrt(2.0),
              1e-12);
  EXPECT_DOUBLE_EQ(f.at({Signal::torque, Phase::tip_entry, Statistic::mean}), 5.0);
  EXPECT_NEAR(f.at({Signal::torque, Phase::tip_entry, Statistic::fluctuation}), std::sqrt(13.0),
              1e-12);  // (9+1+16)/2
  EXPECT_DOUBLE_EQ(f.at({Signal::torque, Phase::all, Statistic::peak}), 9.0);
  EXPECT_FALSE(
      f.count({Signal::torque, Phase::steady_cutting, Statistic::mean}));  // no samples there
  EXPECT_FALSE(f.count({Signal::fx, Phase::tip_entry, Statistic::mean}));  // missing signal
  // With min_samples 3 the two-sample phase is not compared.
  const auto g = time_series_features(s, PhaseGeometry{}, 3, false);
  EXPECT_FALSE(g.count({Signal::torque, Phase::before_contact, Statistic::mean}));
  EXPECT_TRUE(g.count({Signal::torque, Phase::tip_entry, Statistic::mean}));
}

TEST(Features, ScalarColumnsMapToWholeRecordFeatures) {
  auto k = feature_of_scalar_column("max_torque_nm");
  ASSERT_TRUE(k.has_value());
  EXPECT_EQ(k->signal, Signal::torque);
  EXPECT_EQ(k->phase, Phase::all);
  EXPECT_EQ(k->statistic, Statistic::peak);
  EXPECT_EQ(feature_of_scalar_column("mean_fy_n")->statistic, Statistic::mean);
  EXPECT_EQ(feature_of_scalar_column("std_fz_n")->signal, Signal::fz);
  EXPECT_FALSE(feature_of_scalar_column("soil_moisture").has_value());
  EXPECT_EQ(scalar_column_of(*k), "max_torque_nm");
  EXPECT_EQ(feature_name(*k), "torque.all.peak");
}

TEST(Signals, ValidationNamesOriginAndColumn) {
  Signals s;
  s.t_s = {0, 1, 1};
  s.depth_m = {0, 0, 0};
  s.torque_nm = {1, 2, 3};
  try {
    validate_signals(s, "c1.csv");
    FAIL() << "non-increasing time accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("c1.csv: column 't_s'"), std::string::npos) << e.what();
  }
  s.t_s = {0, 1, 2};
  s.fx_n = {1, 2};
  EXPECT_THROW(validate_signals(s, "c1.csv"), std::exception);
  s.fx_n = {};
  EXPECT_NO_THROW(validate_signals(s, "c1.csv"));
}
