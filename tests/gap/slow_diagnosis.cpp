// The diagnosis end to end on the analytic test double: where (a known gap is located and put
// in words over the signal features), which (post-processing effects identified blind, also on
// top of a model-form error), a mis-set soil taken for the model's own error and not for an
// effect, no false attribution when the data hold only noise, and the seed paper's Table 11
// through the scalars path. Slow: each diagnosis fits the model error and each effect jointly
// with it, leave one case out, over ~1000 features per case (1-3 minutes each on a shared core).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>

#include "core/config.hpp"
#include "core/error.hpp"
#include "gap/diagnosis.hpp"
#include "tests/gap/support_analytic_simulator.hpp"

using namespace auger::gap;
namespace fs = std::filesystem;

namespace {

/// Faster diagnosis for unit tests: a coarser record.
AnalyticDrillModel quick_model() {
  AnalyticDrillModel m;
  m.sample_rate_hz = 250.0;
  return m;
}

/// "Measured" data: the simulator with `effect` at `params`, another soil realisation, noise.
MeasuredData generate(CaseSimulator& sim, const std::vector<CaseConditions>& conds,
                      const Effect* effect, std::vector<double> params, double noise_fraction,
                      std::uint64_t seed) {
  MeasuredData d;
  d.source = "generated";
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  for (const auto& c : conds) {
    Signals s = simulate_with(sim, c, effect, params, 7);
    for (Signal sig : kAllSignals) {
      double peak = 0.0;
      for (double x : signal_values(s, sig)) peak = std::max(peak, std::abs(x));
      for (double& x : signal_values(s, sig)) x += noise_fraction * peak * g(rng);
    }
    d.cases.push_back({c, s, {}});
  }
  return d;
}

GapOptions post_processing_only() {
  GapOptions o = GapOptions::defaults();
  o.effects.resize(2);  // drivetrain, sensor
  return o;
}

}  // namespace

TEST(Diagnose, LocatesAGapAtHighSpeedAndSaysSo) {
  // Measured torque 10 % above the model at 400 rpm only, in steady cutting.
  AnalyticDrillSimulator sim(quick_model());
  const auto conds = selftest_conditions(12, 3);
  MeasuredData d = generate(sim, conds, nullptr, {}, 0.0, 1);
  GapOptions o = post_processing_only();
  for (auto& mc : d.cases)
    if (mc.conditions.speed_rpm == 400.0)
      for (std::size_t i = 0; i < mc.signals->torque_nm.size(); ++i)
        if (mc.signals->depth_m[i] >= o.geometry.steady_depth_m()) mc.signals->torque_nm[i] *= 1.10;
  const auto r = diagnose(d, sim, o);
  const auto& top = r["where"][0];
  EXPECT_EQ(top["signal"], "torque");
  EXPECT_EQ(top["condition"], "speed_rpm=400");
  EXPECT_EQ(top["phase"], "steady_cutting");
  EXPECT_TRUE(top["significant"].get<bool>());
  EXPECT_NEAR(top["gap_pct"].get<double>(), 100.0 * (1.0 / 1.1 - 1.0), 2.0);  // sim 9.1 % low
  const std::string words = r["where_sentence"];
  EXPECT_NE(words.find("torque too low at high speed (400 rpm), in steady cutting, by"),
            std::string::npos)
      << words;
  // The slower cases show no significant torque gap in steady cutting.
  for (const auto& w : r["where"]) {
    if (w["condition"] == "speed_rpm=100" && w["signal"] == "torque" &&
        w["phase"] == "steady_cutting") {
      EXPECT_FALSE(w["significant"].get<bool>()) << w.dump();
    }
  }
}

TEST(Diagnose, IdentifiesDrivetrainLossesBlind) {
  AnalyticDrillSimulator sim(quick_model());
  DrivetrainLosses truth;
  const auto d = generate(sim, selftest_conditions(6, 11), &truth, {2.0, 0.012}, 0.01, 2);
  const auto r = diagnose(d, sim, GapOptions::defaults());
  EXPECT_EQ(r["effect"], "drivetrain") << r["ranking"].dump();
  EXPECT_NEAR(r["fitted"]["c0_nm"].get<double>(), 2.0, 0.5);
  EXPECT_NEAR(r["fitted"]["c1_nm_per_rpm"].get<double>(), 0.012, 0.003);
  // What is left is realisation and measurement noise, over ~1000 features per case (measured
  // 2026-12-17: 32.5 % -> 20.5 % held out).
  EXPECT_LT(r["held_out_gap_after_pct"].get<double>(),
            0.75 * r["held_out_gap_before_pct"].get<double>());
  // Before contact the model has no torque: the largest gap is there, in words.
  const std::string words = r["where_sentence"];
  EXPECT_NE(words.find("torque too low"), std::string::npos) << words;
  EXPECT_NE(words.find("before contact"), std::string::npos) << words;
}

TEST(Diagnose, IdentifiesSensorDynamicsBlind) {
  AnalyticDrillSimulator sim(quick_model());
  SensorDynamics truth;
  const auto d = generate(sim, selftest_conditions(6, 12), &truth, {0.03, 0.02}, 0.01, 3);
  const auto r = diagnose(d, sim, GapOptions::defaults());
  EXPECT_EQ(r["effect"], "sensor") << r["ranking"].dump();
  EXPECT_LT(r["held_out_gap_after_pct"].get<double>(), r["held_out_gap_before_pct"].get<double>());
  EXPECT_NEAR(r["fitted"]["tau_s"].get<double>(), 0.03, 0.012);
}

TEST(Diagnose, NoCandidateWhenOnlyNoiseDiffers) {
  AnalyticDrillSimulator sim(quick_model());
  const auto d = generate(sim, selftest_conditions(6, 13), nullptr, {}, 0.0, 4);
  const auto r = diagnose(d, sim, post_processing_only());
  EXPECT_EQ(r["effect"], "none") << r["candidates"].dump();
  EXPECT_FALSE(r["explained"].get<bool>());
  EXPECT_NE(r["conclusion"].get<std::string>().find("no candidate explains the gap"),
            std::string::npos);
  EXPECT_DOUBLE_EQ(r["gap_after_pct"].get<double>(), r["gap_before_pct"].get<double>());
}

TEST(Diagnose, SeedPaperTable11AsScalarsWritesReport) {
  const MeasuredData d =
      read_scalars_csv(fs::path(AUGER_SOURCE_DIR) / "data/seed-paper/table11_torque_runs.csv");
  AnalyticDrillModel m = quick_model();
  m.final_depth_m = 0.08;  // the paper's drilling depth
  AnalyticDrillSimulator sim(m);
  GapOptions o = post_processing_only();
  o.report_dir = fs::temp_directory_path() / ("auger_gap_table11_" + std::to_string(::getpid()));
  const auto r = diagnose(d, sim, o);
  for (const char* key : {"where", "ranking", "effect", "gap_before_pct", "gap_after_pct",
                          "held_out_gap_before_pct", "held_out_gap_after_pct"})
    EXPECT_TRUE(r.contains(key)) << key;
  EXPECT_EQ(r["cases"], 17);
  EXPECT_EQ(r["data"], "scalars");
  EXPECT_EQ(r["where"][0]["phase"], "all");
  EXPECT_EQ(r["where"][0]["statistic"], "peak");
  EXPECT_TRUE(r["ranking"].contains("drivetrain"));
  EXPECT_LE(r["gap_after_pct"].get<double>(), r["gap_before_pct"].get<double>() + 1e-9);
  for (const char* f : {"report.md", "where.csv", "where.svg", "ranking.svg"})
    EXPECT_TRUE(fs::exists(o.report_dir / f)) << f;
  fs::remove_all(o.report_dir);
}

TEST(Selftest, SmallBlindRunFindsThePostProcessingEffects) {
  AnalyticDrillSimulator sim(quick_model());
  GapOptions o = post_processing_only();
  o.selftest_trials = 2;  // each of the two candidates hidden once
  const auto r = selftest(sim, 6, 5, o);
  EXPECT_EQ(r["cases"], 6);
  EXPECT_EQ(r["trials"], 2);
  EXPECT_EQ(r["identified"], 2) << r.dump(1);
  EXPECT_GT(r["mean_shrink_pct"].get<double>(), 30.0);
  // Training shrinkage: each trial's from its own training gaps, the mean of them.
  double sum = 0.0;
  for (const auto& t : r["trial_results"]) {
    const double b = t["gap_before_pct"], a = t["gap_after_pct"];
    EXPECT_NEAR(t["train_shrink_pct"].get<double>(), 100.0 * (b - a) / b, 1e-9);
    sum += t["train_shrink_pct"].get<double>();
  }
  EXPECT_NEAR(r["mean_train_shrink_pct"].get<double>(), sum / 2.0, 1e-9);
  EXPECT_GT(r["mean_train_shrink_pct"].get<double>(), 30.0);
}

TEST(Diagnose, ExplainsOnlyWhenEnoughOfTheGapClosesAndNamesParametersAtBounds) {
  AnalyticDrillSimulator sim(quick_model());
  DrivetrainLosses truth;
  const auto d = generate(sim, selftest_conditions(6, 11), &truth, {2.0, 0.012}, 0.01, 2);
  GapOptions o = post_processing_only();
  const auto r = diagnose(d, sim, o);
  ASSERT_EQ(r["effect"], "drivetrain");
  EXPECT_TRUE(r["explained"].get<bool>());
  EXPECT_GT(r["held_out_shrink_pct"].get<double>(), 30.0);  // measured 2026-12-17: 34.7 %
  EXPECT_TRUE(r["fitted_at_bounds"].empty()) << r["fitted"].dump();
  // The same fit judged against a higher bar: still the best candidate, but not named.
  o.min_explained_shrink = 0.999;
  const auto strict = diagnose(d, sim, o);
  EXPECT_EQ(strict["effect"], "none");
  EXPECT_EQ(strict["ranking_order"][0], "drivetrain");
  EXPECT_FALSE(strict["explained"].get<bool>());
  const std::string words = strict["conclusion"];
  EXPECT_EQ(words.rfind("no candidate explains the gap", 0), 0u) << words;
  EXPECT_NE(words.find("best candidate drivetrain"), std::string::npos) << words;
  // Bounds below the truth: the fit ends on the bound and the conclusion says so.
  GapOptions narrow = post_processing_only();
  narrow.effects[0] = std::make_shared<DrivetrainLosses>(1.0, 0.02);
  const auto n = diagnose(d, sim, narrow);
  ASSERT_EQ(n["effect"], "drivetrain");
  ASSERT_EQ(n["fitted_at_bounds"].size(), 1u) << n["fitted"].dump();
  EXPECT_EQ(n["fitted_at_bounds"][0], "c0_nm");
  EXPECT_NE(n["conclusion"].get<std::string>().find("fitted at the bound of c0_nm"),
            std::string::npos);
}

TEST(Diagnose, AMisSetSoilIsTheModelsOwnErrorNotAnEffect) {
  // "Measured" with the soil friction 20 % higher than the model's: the discrepancy explains it.
  AnalyticDrillSimulator sim(quick_model());
  MeasuredData d;
  d.source = "mis-set";
  std::mt19937_64 rng(8);
  std::normal_distribution<double> g(0.0, 1.0);
  for (const auto& c : selftest_conditions(6, 21)) {
    EffectSettings e;
    e.realisation = 4;
    e.values["model.friction_scale"] = 1.2;
    Signals s = sim.simulate(c, e);
    for (double& x : s.torque_nm) x += 0.01 * 20.0 * g(rng);
    d.cases.push_back({c, s, {}});
  }
  const auto r = diagnose(d, sim, post_processing_only());
  // No effect is blamed. The model error points the right way; with friction 20 % off the
  // loads move by ~15 %, and whether that beats the realisation noise of ~1000 features per case
  // by the 10 % of gap.min_explained_shrink decides between "model_error" and "none" (measured
  // 2026-12-17: "none", held-out 22.6 %).
  EXPECT_EQ(r["effect"], "none") << r["conclusion"];
  EXPECT_NE(r["verdict"], "effect") << r["conclusion"];
  ASSERT_TRUE(r.contains("model_error"));
  EXPECT_GT(r["model_error"]["parameters"]["scale"].get<double>(), 1.0) << r["model_error"].dump();
  if (r["verdict"] == "model_error") {
    const std::string words = r["conclusion"];
    EXPECT_EQ(words.rfind("the model is off by +", 0), 0u) << words;
    EXPECT_NE(words.find("no unmodelled effect is indicated"), std::string::npos) << words;
  }
  // Without the model error as a candidate, an effect takes the blame or nothing explains it.
  GapOptions no_model = post_processing_only();
  no_model.discrepancy = nullptr;
  const auto blamed = diagnose(d, sim, no_model);
  EXPECT_NE(blamed["verdict"], "model_error");
  EXPECT_FALSE(blamed.contains("model_error"));
}

TEST(Diagnose, NamesAnEffectOnTopOfTheModelsOwnError) {
  // Drivetrain losses in data whose soil is 25 % stronger than the model's.
  AnalyticDrillSimulator sim(quick_model());
  const auto conds = selftest_conditions(6, 11);
  DrivetrainLosses truth;
  MeasuredData d = generate(sim, conds, &truth, {2.0, 0.012}, 0.01, 2);
  const ModelDiscrepancy m;
  const double scale[] = {1.25, 0.0};
  for (auto& mc : d.cases) {
    // Scale the soil part only: the record less the drivetrain's torque, scaled, plus it again.
    const double loss = 2.0 + 0.012 * mc.conditions.speed_rpm;
    for (double& x : mc.signals->torque_nm) x -= loss;
    m.apply(mc.conditions, scale, *mc.signals);
    for (double& x : mc.signals->torque_nm) x += loss;
  }
  const auto r = diagnose(d, sim, post_processing_only());
  EXPECT_EQ(r["effect"], "drivetrain") << r["conclusion"];
  EXPECT_EQ(r["verdict"], "effect");
  EXPECT_NEAR(r["fitted"]["c0_nm"].get<double>(), 2.0, 0.6);
  EXPECT_NEAR(r["fitted_model"]["scale"].get<double>(), 1.25, 0.06);
  EXPECT_NE(r["conclusion"].get<std::string>().find("beyond the model's own error"),
            std::string::npos);
}

TEST(Diagnose, WhereInWordsReadsProfileLagAndSpikes) {
  // Measured torque 60 % above the model below 90 mm only, and 40 ms late.
  AnalyticDrillSimulator sim(quick_model());
  MeasuredData d = generate(sim, selftest_conditions(6, 31), nullptr, {}, 0.0, 5);
  for (auto& mc : d.cases) {
    auto& s = *mc.signals;
    for (std::size_t i = 0; i < s.torque_nm.size(); ++i)
      if (s.depth_m[i] >= 0.09) s.torque_nm[i] *= 1.6;
    s.torque_nm = delayed(s.t_s, s.torque_nm, 0.04);
  }
  GapOptions o = post_processing_only();
  const auto r = diagnose(d, sim, o);
  std::string all;
  for (const auto& w : r["where_words"]) all += w["sentence"].get<std::string>() + "\n";
  EXPECT_NE(all.find("torque too low below 90 mm by"), std::string::npos) << all;
  EXPECT_NE(all.find("measured torque lags the model by"), std::string::npos) << all;
  // The lag in words is about 40 ms.
  for (const auto& w : r["where"]) {
    if (w["statistic"] == "lag" && w["signal"] == "torque" && w["condition"] == "all") {
      EXPECT_NEAR(-w["gap_pct"].get<double>() / 100.0 * o.lag_scale_s, 0.04, 0.01) << w.dump();
    }
  }
}

TEST(Diagnose, LeavesOutQuantitiesThatScatterBetweenRealisations) {
  AnalyticDrillSimulator sim(quick_model());
  DrivetrainLosses truth;
  const auto d = generate(sim, selftest_conditions(6, 11), &truth, {2.0, 0.012}, 0.01, 2);
  GapOptions o = post_processing_only();
  const auto plain = diagnose(d, sim, o);
  EXPECT_FALSE(plain.contains("realisation_scatter"));
  o.max_realisation_scatter = 1e6;  // checked, nothing left out
  const auto all = diagnose(d, sim, o);
  ASSERT_TRUE(all.contains("realisation_scatter"));
  EXPECT_EQ(all["irreproducible_quantities"], 0);
  EXPECT_EQ(all["compared_quantities"], plain["compared_quantities"]);
  std::vector<double> sd;
  for (const auto& q : all["realisation_scatter"])
    sd.push_back(q["scatter_pct"].get<double>() / 100.0);
  ASSERT_GT(sd.size(), 4u);
  std::sort(sd.begin(), sd.end());
  ASSERT_LT(sd.front(), sd.back());  // the realisations differ, more in some quantities
  o.max_realisation_scatter = 0.5 * (sd[sd.size() / 2 - 1] + sd[sd.size() / 2]);
  const fs::path dir = fs::temp_directory_path() / "auger_test_gap_scatter_report";
  fs::remove_all(dir);
  o.report_dir = dir;
  const auto half = diagnose(d, sim, o);
  o.report_dir.clear();
  std::ifstream md(dir / "report.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("Realisation check"), std::string::npos);
  EXPECT_NE(text.find("| no |"), std::string::npos);
  EXPECT_GT(half["irreproducible_quantities"].get<int>(), 0);
  EXPECT_LT(half["compared_quantities"].get<int>(), plain["compared_quantities"].get<int>());
  for (const auto& q : half["realisation_scatter"])
    EXPECT_EQ(q["compared"].get<bool>(),
              q["scatter_pct"].get<double>() / 100.0 <= o.max_realisation_scatter);
  o.max_realisation_scatter = 0.5 * sd.front();  // nothing reproducible is left
  if (sd.front() > 0.0) {
    EXPECT_THROW(diagnose(d, sim, o), auger::RunError);
  }
}
