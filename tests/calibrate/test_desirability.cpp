// Target optimisation: Derringer–Suich desirability and the multi-start search on closed forms
// and on the seed paper's response surface.
#include <gtest/gtest.h>

#include <cmath>

#include "calibrate/desirability.hpp"
#include "core/error.hpp"
#include "support_tables.hpp"

using namespace auger::calibrate;
using auger::calibrate::testing::seed_dataset;

namespace {

/// A noisy sample of `f` on a 5 × 5 coded grid: the fit recovers f up to the noise.
template <class F>
Analysis fit_on_grid(F f, ModelKind kind) {
  Dataset d;
  d.factor_names = {"A", "B"};
  d.x.resize(25, 2);
  d.y.resize(25);
  int r = 0;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j, ++r) {
      d.x(r, 0) = -1 + 0.5 * i;
      d.x(r, 1) = -1 + 0.5 * j;
      d.y(r) = f(d.x(r, 0), d.x(r, 1)) + 1e-4 * std::sin(7.0 * r);  // small deterministic "noise"
    }
  return analyze(d, kind, {{"A", -1, 1}, {"B", -1, 1}});
}

}  // namespace

TEST(Desirability, DerringerSuichClosedForms) {
  ResponseGoal t{Goal::target, 35.55, 34.81, 37.24, 1, 1};
  EXPECT_DOUBLE_EQ(desirability(t, 35.55), 1.0);
  EXPECT_NEAR(desirability(t, 35.18), (35.18 - 34.81) / (35.55 - 34.81), 1e-12);
  EXPECT_NEAR(desirability(t, 36.0), (37.24 - 36.0) / (37.24 - 35.55), 1e-12);
  EXPECT_EQ(desirability(t, 34.0), 0.0);
  EXPECT_EQ(desirability(t, 38.0), 0.0);
  t.weight_low = 2;
  EXPECT_NEAR(desirability(t, 35.18), std::pow((35.18 - 34.81) / (35.55 - 34.81), 2), 1e-12);
  const ResponseGoal mx{Goal::maximize, 0, 1, 3, 1, 1}, mn{Goal::minimize, 0, 1, 3, 1, 1};
  EXPECT_NEAR(desirability(mx, 2.5), 0.75, 1e-12);
  EXPECT_EQ(desirability(mx, 4), 1.0);
  EXPECT_NEAR(desirability(mn, 2.5), 0.25, 1e-12);
  EXPECT_EQ(desirability(mn, 0.5), 1.0);
}

TEST(TargetSearch, ReportsTheWholeLineOfSolutions) {
  // y = A + B, target 0: every point of the line B = −A solves it; the search must return many
  // distinct points spread along it, not one.
  const Analysis a = fit_on_grid([](double x, double y) { return x + y; }, ModelKind::linear);
  const auto sol = optimise_target(a, {Goal::target, 0.0, -2.0, 2.0, 1, 1});
  ASSERT_GE(sol.size(), 5u);
  double lo = 1, hi = -1;
  for (const auto& s : sol) {
    EXPECT_NEAR(s.predicted, 0.0, 1e-6);
    EXPECT_NEAR(s.desirability, 1.0, 1e-6);
    EXPECT_NEAR(s.coded(0) + s.coded(1), 0.0, 2e-3);
    EXPECT_LE(s.coded.cwiseAbs().maxCoeff(), 1.0);
    lo = std::min(lo, s.coded(0));
    hi = std::max(hi, s.coded(0));
  }
  EXPECT_LT(lo, -0.7);
  EXPECT_GT(hi, 0.7);
  // Nearest the centre first; solutions at least a cluster radius apart.
  EXPECT_LT(sol.front().coded.norm(), 0.2);
  for (std::size_t i = 0; i < sol.size(); ++i)
    for (std::size_t j = i + 1; j < sol.size(); ++j)
      EXPECT_GE((sol[i].coded - sol[j].coded).norm(), 0.2);
}

TEST(TargetSearch, FindsBothOfTwoSeparateOptima) {
  // y = A² − 0.2 B²... maximised over the box: two optima, A = ±1 with B = 0.
  const Analysis a =
      fit_on_grid([](double x, double y) { return x * x - 0.2 * y * y; }, ModelKind::quadratic);
  ResponseGoal g{
      Goal::maximize, 0, -0.2, 1.5, 1, 1};  // upper limit out of reach: d < 1 at the optima
  const auto sol = optimise_target(a, g);
  ASSERT_EQ(sol.size(), 2u);
  EXPECT_NEAR(std::abs(sol[0].coded(0)), 1.0, 1e-9);
  EXPECT_NEAR(sol[0].coded(0), -sol[1].coded(0), 1e-9);
  EXPECT_NEAR(sol[0].coded(1), 0.0, 1e-3);
  EXPECT_NEAR(sol[0].desirability, (1.0 + 0.2) / 1.7, 1e-3);
}

TEST(TargetSearch, SeedPaperRepose3555) {
  // The paper set the measured 35.55° as the target on the Table 7 model and read off
  // G = 5.85 J/m², A = 0.65, E = 0.5 (coded 0, +1, −1), where the model predicts 35.515°. The
  // target is met on a whole surface; the search reports points on it, one of them next to the
  // paper's choice, and all inside the design box.
  const Dataset d = seed_dataset("table07_box_behnken.csv", {"G", "A", "E"}, "repose_angle_deg");
  const Analysis a = analyze(d, ModelKind::quadratic, ranges_from_data(d));
  const Eigen::Vector3d paper(0, 1, -1);
  EXPECT_NEAR(a.predict_coded(paper), 35.515, 1e-9);
  TargetSearchOptions o;
  o.seed = 11;
  const auto sol = optimise_target(a, target_goal(a, 35.55), o);
  ASSERT_GE(sol.size(), 10u);
  double nearest = 1e9;
  for (const auto& s : sol) {
    EXPECT_NEAR(s.predicted, 35.55, 1e-6);
    EXPECT_LE(s.coded.cwiseAbs().maxCoeff(), 1.0 + 1e-12);
    EXPECT_NEAR(a.predict_actual(s.actual), 35.55, 1e-6);
    nearest = std::min(nearest, (s.coded - paper).norm());
  }
  EXPECT_LT(nearest, 0.3);
  // Deterministic for a seed.
  const auto again = optimise_target(a, target_goal(a, 35.55), o);
  ASSERT_EQ(again.size(), sol.size());
  EXPECT_EQ(again.front().coded, sol.front().coded);
  // A target outside the observed range is refused.
  EXPECT_THROW(target_goal(a, 40.0), auger::InputError);
}
