// The trust-region surrogate loop on the analytic drilling stand-in (support_analytic_drill.hpp):
// convergence to the known constrained optimum with noise, the summary keys of CLI.md, the
// config, and resume after a kill without re-evaluating a finished point.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <set>

#include "core/config.hpp"
#include "core/error.hpp"
#include "optimize/store.hpp"
#include "optimize/study.hpp"
#include "optimize/trust_region.hpp"
#include "support_analytic_drill.hpp"

namespace {
using namespace auger::optimize;
using auger::optimize::testing::AnalyticDrill;
using auger::optimize::testing::AnalyticDrillEvaluator;

// The study over speed and feed, geometry held at the default auger.
const char* kTwoVariableStudy = R"(
[optimize]
budget = 40
[optimize.pitch_m]
fixed = true
[optimize.blade_thickness_m]
fixed = true
[optimize.outer_diameter_m]
fixed = true
)";

auger::Config study_config(const std::vector<std::string>& sets = {}) {
  return auger::Config::from_string(kTwoVariableStudy, "test", sets);
}

DesignSpace two_variable_space() { return design_space_from_config(study_config()); }

TEST(DesignSpace, ReadsBoundsAndFixedVariablesFromTheConfig) {
  const DesignSpace s = two_variable_space();
  ASSERT_EQ(s.size(), 5u);
  EXPECT_EQ(s.names[0], "speed_rpm");
  EXPECT_EQ(s.free_count(), 2);
  EXPECT_DOUBLE_EQ(s.lower(0), 100.0);
  EXPECT_DOUBLE_EQ(s.upper(1), 0.07);
  const Eigen::VectorXd x = s.to_physical(Eigen::Vector2d(0.5, 0.25));
  EXPECT_DOUBLE_EQ(x(0), 250.0);
  EXPECT_DOUBLE_EQ(x(1), 0.04);
  EXPECT_DOUBLE_EQ(x(2), 0.060);  // fixed pitch at its value
  EXPECT_TRUE(s.to_scaled(x).isApprox(Eigen::Vector2d(0.5, 0.25)));
}

TEST(DesignSpace, BadBoundsAreInputErrorsNamingTheKey) {
  try {
    design_space_from_config(study_config({"optimize.speed_rpm.upper=50"}));
    FAIL();
  } catch (const auger::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("optimize.speed_rpm.upper"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(design_space_from_config(study_config({"optimize.pitch_m.value=0.2"})),
               auger::InputError);
  EXPECT_THROW(
      trust_region_settings_from_config(study_config({"optimize.trust_radius_min=0.9"}), 1),
      auger::InputError);
  EXPECT_THROW(
      trust_region_settings_from_config(study_config({"optimize.surrogate=\"kriging\""}), 1),
      auger::InputError);
}

TEST(TrustRegion, SettingsFromTheDefaultConfig) {
  const TrustRegionSettings s = trust_region_settings_from_config(auger::Config::defaults(), 17);
  EXPECT_EQ(s.budget, 40);
  EXPECT_EQ(s.seed, 17u);  // optimize.seed = -1: the run seed
  EXPECT_EQ(trust_region_settings_from_config(study_config({"optimize.seed=5"}), 17).seed, 5u);
  EXPECT_EQ(default_initial_points(2), 7);
  EXPECT_EQ(default_initial_points(5), 22);
}

TEST(TrustRegion, NoisyAnalyticDrillConvergesToTheKnownConstrainedOptimum) {
  // Along the active torque limit the cost is flat (f = a v + b / v: 1 % off in f is 15 % off
  // in v), so 0.2 % noise on cost and torque is what allows the optimum to be located within
  // a few per cent; several seeds, so that a lucky design does not carry the test.
  for (const std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    AnalyticDrillEvaluator ev(0.002);
    StudyOptions o;
    o.threads = 2;
    o.seed = seed;
    const auto s = run_study(study_config(), ev, o);
    SCOPED_TRACE("seed " + std::to_string(seed) + ": " + s.dump().substr(0, 2000));
    EXPECT_TRUE(s.at("converged").get<bool>()) << s.at("stop_reason");
    const double n = s.at("optimum").at("speed_rpm"), v = s.at("optimum").at("feed_m_s");
    EXPECT_NEAR(n / AnalyticDrill::speed_opt(), 1.0, 0.05);
    EXPECT_NEAR(v / AnalyticDrill::feed_opt(), 1.0, 0.05);
    EXPECT_NEAR(s.at("power_w").get<double>() / AnalyticDrill::cost_opt(), 1.0, 0.01);
    const auto& torque = s.at("constraints").at("torque_nm");
    EXPECT_TRUE(torque.at("active").get<bool>());
    EXPECT_DOUBLE_EQ(torque.at("limit").get<double>(), 30.0);
    EXPECT_LT(torque.at("value").get<double>(), 30.0 * 1.01);
    EXPECT_LE(s.at("evaluations").get<int>(), 40);
    EXPECT_EQ(s.at("evaluations").get<int>(), ev.calls());
    EXPECT_EQ(s.at("ipopt_status"), "success");
    EXPECT_DOUBLE_EQ(s.at("optimum").at("pitch_m").get<double>(), 0.060);
    EXPECT_GE(s.at("history").size(), 1u);
    EXPECT_TRUE(s.at("surrogates").contains("cost_w"));
    EXPECT_TRUE(s.at("surrogates").contains("torque_nm"));
  }
}

TEST(TrustRegion, BudgetIsNeverExceeded) {
  AnalyticDrillEvaluator ev(0.002);
  StudyOptions o;
  const auto s = run_study(study_config({"optimize.budget=10"}), ev, o);
  EXPECT_LE(ev.calls(), 10);
  EXPECT_EQ(s.at("evaluations").get<int>(), ev.calls());
}

TEST(TrustRegion, FailedEvaluationsAreRecordedAndSkipped) {
  class Flaky final : public AnalyticDrillEvaluator {
   public:
    Evaluation evaluate(const Eigen::VectorXd& x) override {
      if (x(0) > 350.0) throw std::runtime_error("soil bed blew up");
      return AnalyticDrillEvaluator::evaluate(x);
    }
  } ev;
  StudyOptions o;
  const auto s = run_study(study_config(), ev, o);
  EXPECT_GT(s.at("evaluations_failed").get<int>(), 0);
  EXPECT_NEAR(s.at("optimum").at("speed_rpm").get<double>() / AnalyticDrill::speed_opt(), 1.0,
              0.05);
}

std::string key_of(const EvaluationStore& store, const Eigen::VectorXd& x) { return store.key(x); }

/// Run the study with its store in a child process killed (std::_Exit, no clean-up) as
/// evaluation k + 1 starts.
void kill_study_at(int k, const DesignSpace& space, const TrustRegionSettings& settings,
                   const StudyOptions& o) {
  EXPECT_EXIT(
      {
        AnalyticDrillEvaluator dying(0.002);
        dying.before_each([&](const Eigen::VectorXd&) {
          if (dying.calls() == k) std::_Exit(7);
        });
        run_trust_region(space, dying, settings, o);
        std::_Exit(0);
      },
      ::testing::ExitedWithCode(7), "");
}

TEST(TrustRegion, AKillAtAnyEvaluationResumesToTheBitIdenticalOptimum) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const auto dir = std::filesystem::temp_directory_path() / "auger_optimize_resume_any_test";
  const DesignSpace space = two_variable_space();
  const TrustRegionSettings settings = trust_region_settings_from_config(study_config(), 3);
  StudyOptions o;
  o.seed = 3;
  AnalyticDrillEvaluator reference(0.002);
  const StudyResult ref = run_trust_region(space, reference, settings, o);
  ASSERT_GT(ref.evaluations, 4);
  // The first point, one of the initial design, the first trust-region round, the last point.
  for (const int k : {0, 2, ref.evaluations / 2, ref.evaluations - 1}) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    o.store = dir / "evaluations.json";
    kill_study_at(k, space, settings, o);
    AnalyticDrillEvaluator resumed(0.002);
    const StudyResult res = run_trust_region(space, resumed, settings, o);
    EXPECT_EQ(res.evaluations_cached, k) << "killed at " << k;
    EXPECT_EQ(res.evaluations, ref.evaluations) << "killed at " << k;
    ASSERT_EQ(res.optimum.x.size(), ref.optimum.x.size());
    for (Eigen::Index i = 0; i < ref.optimum.x.size(); ++i)
      EXPECT_EQ(res.optimum.x(i), ref.optimum.x(i)) << "killed at " << k << ", variable " << i;
    EXPECT_EQ(res.optimum.objective, ref.optimum.objective) << "killed at " << k;
  }
  std::filesystem::remove_all(dir);
}

TEST(TrustRegion, KilledStudyResumesWithoutReEvaluatingFinishedPoints) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const auto dir = std::filesystem::temp_directory_path() / "auger_optimize_resume_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto store_path = dir / "evaluations.json";
  const DesignSpace space = two_variable_space();
  TrustRegionSettings settings = trust_region_settings_from_config(study_config(), 3);
  StudyOptions o;
  o.seed = 3;

  // The uninterrupted study, for reference.
  AnalyticDrillEvaluator reference(0.002);
  const StudyResult ref = run_trust_region(space, reference, settings, o);
  ASSERT_GT(ref.evaluations, 12);

  // The same study with a store, killed (std::_Exit, no clean-up) as evaluation k + 1 starts.
  const int k = 12;
  o.store = store_path;
  kill_study_at(k, space, settings, o);
  const EvaluationStore stored(store_path, space, reference.constraints());
  ASSERT_EQ(stored.size(), static_cast<std::size_t>(k));
  std::set<std::string> finished;
  for (const auto& e : stored.all()) finished.insert(key_of(stored, e.x));

  // Resume: the same points are proposed, the k finished ones come from the store.
  AnalyticDrillEvaluator resumed(0.002);
  const StudyResult res = run_trust_region(space, resumed, settings, o);
  for (const auto& x : resumed.seen())
    EXPECT_FALSE(finished.count(key_of(stored, x))) << "re-evaluated " << x.transpose();
  EXPECT_EQ(resumed.calls(), ref.evaluations - k);
  EXPECT_EQ(res.evaluations_cached, k);
  EXPECT_EQ(res.evaluations_new, ref.evaluations - k);
  EXPECT_EQ(res.evaluations, ref.evaluations);
  EXPECT_TRUE(res.optimum.x.isApprox(ref.optimum.x));

  // A third run finds everything in the store.
  AnalyticDrillEvaluator again(0.002);
  const StudyResult all = run_trust_region(space, again, settings, o);
  EXPECT_EQ(again.calls(), 0);
  EXPECT_EQ(all.evaluations_cached, ref.evaluations);
  std::filesystem::remove_all(dir);
}

TEST(EvaluationStore, RefusesAStoreOfAnotherStudy) {
  const auto path = std::filesystem::temp_directory_path() / "auger_optimize_store_mismatch.json";
  std::filesystem::remove(path);
  const DesignSpace space = two_variable_space();
  {
    EvaluationStore s(path, space, {{"torque_nm", 30.0, 30.0}});
    Evaluation e;
    e.x = space.to_physical(Eigen::Vector2d(0.1, 0.2));
    e.objective = 1.0;
    e.constraints = Eigen::VectorXd::Constant(1, 2.0);
    e.ok = true;
    s.add(e);
  }
  EXPECT_THROW(EvaluationStore(path, space, {{"stress_pa", 1.0, 1.0}}), auger::InputError);
  const EvaluationStore back(path, space, {{"torque_nm", 30.0, 30.0}});
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back.resumed(), 1u);
  // Exact match after rounding at 1e-9 of the range: a point 1e-12 of the range away is the same
  // key.
  Eigen::VectorXd near = space.to_physical(Eigen::Vector2d(0.1 + 1e-12, 0.2));
  EXPECT_TRUE(back.find(near).has_value());
  Eigen::VectorXd far = space.to_physical(Eigen::Vector2d(0.1 + 1e-6, 0.2));
  EXPECT_FALSE(back.find(far).has_value());
  std::filesystem::remove(path);
}

}  // namespace
