// Golden tests: the seed paper's Tables 5, 8 and 12 recomputed from its Tables 4, 7 and 11.
// Where a published number cannot be reproduced, the test pins the correct value and says why.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "calibrate/regression.hpp"
#include "core/error.hpp"
#include "support_tables.hpp"

using namespace auger::calibrate;
using auger::calibrate::testing::seed_dataset;
using auger::calibrate::testing::seed_table;

namespace {

/// |got − published| within half a unit of the last printed digit of `published` (`digits`
/// significant digits printed).
void expect_printed(double got, double published, int digits, const std::string& what) {
  const double unit = std::pow(10.0, std::floor(std::log10(std::abs(published))) - (digits - 1));
  EXPECT_LE(std::abs(got - published), 0.5 * unit + 1e-12)
      << what << ": got " << got << ", published " << published;
}

const TermEstimate& term(const Analysis& a, const std::string& name) {
  for (const auto& t : a.terms)
    if (t.name == name) return t;
  throw std::runtime_error("no term " + name);
}

Analysis table7(SumOfSquares ss = SumOfSquares::partial_type3) {
  const Dataset d = seed_dataset("table07_box_behnken.csv", {"G", "A", "E"}, "repose_angle_deg");
  return analyze(d, ModelKind::quadratic, ranges_from_data(d), ss);
}

}  // namespace

TEST(Table7BoxBehnken, PublishedCodedCoefficients) {
  const Analysis a = table7();
  // The paper: 35.29 + 0.76 G + 0.2875 A + 0.3975 E − 0.2175 GA + 0.3125 GE + 0.0575 AE
  //            + 0.4833 G² + 0.2533 A² + 0.1433 E²  (squares printed to four decimals).
  EXPECT_NEAR(a.intercept_coded, 35.29, 0.005);
  const std::map<std::string, double> published{{"G", 0.76},     {"A", 0.2875},   {"E", 0.3975},
                                                {"GA", -0.2175}, {"GE", 0.3125},  {"AE", 0.0575},
                                                {"G^2", 0.4833}, {"A^2", 0.2533}, {"E^2", 0.1433}};
  // Half a unit of the last printed digit, plus round-off: the exact squares 0.48325, 0.25325 and
  // 0.14325 sit on the rounding boundary of the four printed decimals.
  constexpr double kPrinted = 5e-5 + 1e-12;
  for (const auto& [name, value] : published)
    EXPECT_NEAR(term(a, name).coef_coded(0), value, kPrinted) << name;
  EXPECT_NEAR(a.intercept_coded, 35.286,
              1e-9);  // the centre-run mean, (35.36+34.96+35.38+35.25+35.48)/5
}

TEST(Table7BoxBehnken, Table8Anova) {
  const Analysis a = table7();
  const auto t8 = seed_table("table08_bbd_anova_published.csv");  // source, ss, df, ms, p
  const std::vector<std::string> names{"G", "A", "E", "GA", "GE", "AE", "G^2", "A^2", "E^2"};
  // Row 0 is the model, rows 1..9 the terms in this order.
  expect_printed(a.model.ss, t8.rows[0][1], 3, "model SS");
  EXPECT_EQ(a.model.df, 9);
  expect_printed(a.model.ms, t8.rows[0][3], 4, "model MS");
  EXPECT_NEAR(*a.model.p, t8.rows[0][4], 5e-5);
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto& t = term(a, names[i]);
    const auto& r = t8.rows[i + 1];
    // Design-Expert prints three significant digits from 1 up and four decimals below 1.
    if (r[1] >= 1)
      expect_printed(t.anova.ss, r[1], 3, names[i] + " SS");
    else
      EXPECT_NEAR(t.anova.ss, r[1], 5e-5) << names[i] << " SS";
    EXPECT_EQ(t.anova.df, 1);
    EXPECT_NEAR(*t.anova.p, r[4], 5e-5) << names[i];
  }
  expect_printed(a.residual.ss, 0.5786, 4, "residual SS");
  EXPECT_EQ(a.residual.df, 7);
  ASSERT_TRUE(a.lack_of_fit && a.pure_error);
  expect_printed(a.lack_of_fit->ss, 0.4190, 4, "lack of fit SS");
  EXPECT_EQ(a.lack_of_fit->df, 3);
  EXPECT_NEAR(*a.lack_of_fit->p, 0.1287, 5e-5);
  expect_printed(a.pure_error->ss, 0.1595, 4, "pure error SS");
  EXPECT_EQ(a.pure_error->df, 4);
  expect_printed(a.total.ss, 9.17, 3, "cor total SS");
  EXPECT_EQ(a.total.df, 16);
}

TEST(Table7BoxBehnken, FitStatisticsOfThePaperText) {
  const Analysis a = table7();
  EXPECT_NEAR(a.r2, 0.9369, 5e-5);
  EXPECT_NEAR(a.r2_adj, 0.8558, 5e-5);
  EXPECT_NEAR(a.cv_pct, 0.81, 5e-3);
  ASSERT_TRUE(a.adeq_precision);
  EXPECT_NEAR(*a.adeq_precision, 11.905, 5e-4);
  // Predicted R²: the paper's text says 0.8419; the correct value is 0.2419 (the published digits
  // with the first one changed). The 12 edge runs of this Box–Behnken design have leverage 0.75
  // for the 10-coefficient quadratic, so each of their PRESS residuals e/(1 − h) is 4× the
  // ordinary residual; PRESS = 6.95 against SS_total = 9.17. PRESS is checked against explicit
  // leave-one-out refits below. 0.2419 also breaks the rule the paper quotes (predicted and
  // adjusted R² within 0.2 of each other): the model predicts new runs poorly.
  ASSERT_TRUE(a.r2_pred);
  EXPECT_NEAR(*a.r2_pred, 0.241867, 5e-6);
  for (int i = 0; i < 12; ++i) EXPECT_NEAR(a.leverage(i), 0.75, 1e-12);
  for (int i = 12; i < 17; ++i) EXPECT_NEAR(a.leverage(i), 0.2, 1e-12);
}

TEST(Table7BoxBehnken, PressEqualsExplicitLeaveOneOutRefits) {
  const Dataset d = seed_dataset("table07_box_behnken.csv", {"G", "A", "E"}, "repose_angle_deg");
  const auto ranges = ranges_from_data(d);
  const Analysis full = analyze(d, ModelKind::quadratic, ranges);
  double press = 0;
  for (Eigen::Index i = 0; i < d.x.rows(); ++i) {
    Dataset loo = d;
    loo.x.resize(d.x.rows() - 1, d.x.cols());
    loo.y.resize(d.y.size() - 1);
    for (Eigen::Index r = 0, o = 0; r < d.x.rows(); ++r)
      if (r != i) loo.x.row(o) = d.x.row(r), loo.y(o++) = d.y(r);
    const Analysis fit = analyze(loo, ModelKind::quadratic, ranges);
    const double e = d.y(i) - fit.predict_actual(d.x.row(i).transpose());
    press += e * e;
  }
  EXPECT_NEAR(*full.press, press, 1e-9 * press);
}

TEST(Table7BoxBehnken, ActualUnitEquationPredictsLikeTheCodedOne) {
  const Analysis a = table7();
  // Actual-unit coefficients (G in J/m², A and E dimensionless), from expanding the coded model.
  EXPECT_NEAR(a.intercept_actual, 45.0291, 1e-4);
  EXPECT_NEAR(*term(a, "G^2").coef_actual, 0.48325 / (2.35 * 2.35), 1e-12);
  EXPECT_NEAR(*term(a, "GE").coef_actual, 0.3125 / (2.35 * 0.1), 1e-12);
  for (double g : {3.5, 4.4, 7.9})
    for (double al : {0.35, 0.52})
      for (double e : {0.5, 0.66}) {
        double y = a.intercept_actual;
        const double X[3] = {g, al, e};
        for (const auto& t : a.terms) {
          double m = *t.coef_actual;
          for (int j = 0; j < 3; ++j) m *= std::pow(X[j], t.powers[static_cast<std::size_t>(j)]);
          y += m;
        }
        EXPECT_NEAR(y, a.predict_actual(Eigen::Vector3d(g, al, e)), 1e-9);
      }
}

TEST(Table7BoxBehnken, TermSumsOfSquaresTypes) {
  // Linear and interaction columns of a Box–Behnken design are orthogonal to everything else, so
  // their SS are the same for all types; the square columns are correlated with the intercept and
  // each other, so sequential and partial SS differ for them.
  const Analysis t3 = table7(SumOfSquares::partial_type3),
                 t1 = table7(SumOfSquares::sequential_type1);
  for (const char* n : {"G", "A", "E", "GA", "GE", "AE"})
    EXPECT_NEAR(term(t1, n).anova.ss, term(t3, n).anova.ss, 1e-12);
  EXPECT_GT(std::abs(term(t1, "G^2").anova.ss - term(t3, "G^2").anova.ss), 1e-3);
  double seq = 0;
  for (const auto& t : t1.terms) seq += t.anova.ss;
  EXPECT_NEAR(seq, t1.model.ss, 1e-10);  // sequential SS add up to the model SS
}

TEST(Table11TwoWay, HierarchicalSumsOfSquaresReproduceTable12) {
  const Dataset d =
      seed_dataset("table11_torque_runs.csv", {"speed_rpm", "feed_m_s"}, "max_torque_nm");
  const Analysis a = analyze(d, ModelKind::two_way, {}, SumOfSquares::hierarchical_type2);
  const auto t12 =
      seed_table("table12_anova_published.csv");  // Model, n, v, nv, Pure Error, Cor Total
  expect_printed(a.model.ss, t12.rows[0][1], 6, "model SS");
  EXPECT_EQ(a.model.df, 11);
  expect_printed(*a.model.f, t12.rows[0][4], 5, "model F");
  EXPECT_LT(*a.model.p, 1e-4);
  const char* names[3] = {"speed_rpm", "feed_m_s", "speed_rpm*feed_m_s"};
  const int dfs[3] = {3, 2, 6};
  for (int i = 0; i < 3; ++i) {
    const auto& t = term(a, names[i]);
    const auto& r = t12.rows[static_cast<std::size_t>(i) + 1];
    EXPECT_EQ(t.df, dfs[i]);
    expect_printed(t.anova.ss, r[1], r[1] >= 1000 ? 6 : 5, std::string(names[i]) + " SS");
    expect_printed(t.anova.ms, r[3], r[3] >= 1000 ? 6 : 4, std::string(names[i]) + " MS");
    expect_printed(*t.anova.f, r[4], r[4] >= 1000 ? 6 : 4, std::string(names[i]) + " F");
  }
  EXPECT_NEAR(*term(a, "speed_rpm*feed_m_s").anova.p, 0.0011, 5e-5);
  // 12 cells, 5 of them replicated: the saturated model's residual is pure error, no lack of fit.
  ASSERT_TRUE(a.pure_error);
  EXPECT_FALSE(a.lack_of_fit);
  EXPECT_NEAR(a.pure_error->ss, 9.31, 5e-3);
  EXPECT_EQ(a.pure_error->df, 5);
  EXPECT_NEAR(a.total.ss, 7415.04, 5e-3);
  // One-run cells have leverage 1: PRESS and predicted R² are undefined (Design-Expert: N/A).
  EXPECT_FALSE(a.r2_pred);
  EXPECT_EQ(a.cells.size(), 12u);
}

TEST(Table11TwoWay, TypeThreeDiffersForTheseUnbalancedCells) {
  // Table 12's n and v lines are Type II (each main effect adjusted for the other, not for the
  // interaction). The Type III partial SS (effect coding, Design-Expert's default) test
  // unweighted marginal means and are smaller here; the interaction line, the model and the
  // error are the same for both.
  const Dataset d =
      seed_dataset("table11_torque_runs.csv", {"speed_rpm", "feed_m_s"}, "max_torque_nm");
  const Analysis t3 = analyze(d, ModelKind::two_way, {});
  const Analysis t2 = analyze(d, ModelKind::two_way, {}, SumOfSquares::hierarchical_type2);
  EXPECT_NEAR(term(t3, "speed_rpm").anova.ss, 5737.91, 5e-3);
  EXPECT_NEAR(term(t3, "feed_m_s").anova.ss, 600.766, 5e-3);
  EXPECT_NEAR(term(t3, "speed_rpm*feed_m_s").anova.ss, term(t2, "speed_rpm*feed_m_s").anova.ss,
              1e-9);
  EXPECT_NEAR(t3.model.ss, t2.model.ss, 1e-9);
  EXPECT_LT(*term(t3, "speed_rpm").anova.p, 1e-4);
  EXPECT_LT(*term(t3, "feed_m_s").anova.p, 1e-4);
  // Cell means are the fitted values of the saturated model: 100 rpm, 0.03 m/s: (36.1 + 33.7)/2.
  EXPECT_NEAR(t3.cells[0].mean, 34.9, 1e-12);
  EXPECT_EQ(t3.cells[0].count, 2);
  // ... and the predictions of the saturated model, equal to the fitted values.
  EXPECT_NEAR(t3.predict_actual(Eigen::Vector2d(100, 0.03)), 34.9, 1e-12);
  for (Eigen::Index i = 0; i < d.x.rows(); ++i)
    EXPECT_NEAR(t3.predict_actual(d.x.row(i).transpose()), t3.fitted(i), 1e-9);
  EXPECT_THROW(t3.predict_actual(Eigen::Vector2d(150, 0.03)), auger::InputError);
}

TEST(Table4PlackettBurman, Table5UsedTheMainEffectsModelWithFourResidualDf) {
  // Table 5's p-values belong to F(1, 4): the paper fitted the seven main effects to twelve runs
  // (12 − 1 − 7 = 4 residual df). Check each published (F, p) pair against that distribution.
  const auto t5 = seed_table("table05_pb_anova_published.csv");  // factor, df, ss, ms, F, p
  // Table 5 prints F with two decimals from 1 up and four below 1, so p is checked over the F
  // interval those digits allow (widened by the rounding of p itself).
  for (std::size_t i = 0; i < t5.rows.size(); ++i) {
    const double f = t5.rows[i][4], p = t5.rows[i][5];
    const double half_unit = f >= 1 ? 0.005 : 0.00005;
    if (p <= 1e-4) {
      EXPECT_LT(f_upper_tail(f, 1, 4), 1e-4);
      continue;
    }
    EXPECT_LE(f_upper_tail(f + half_unit, 1, 4), p + 5e-5) << "row " << i;
    EXPECT_GE(f_upper_tail(f - half_unit, 1, 4), p - 5e-5) << "row " << i;
    // ... and not with the 10 residual df of a one-factor-at-a-time reading of the same runs.
    EXPECT_GT(std::abs(f_upper_tail(f, 1, 10) - p), 1e-3) << "row " << i;
  }
}

TEST(Table4PlackettBurman, MainEffectsAnovaFromTable4) {
  // Table 5 cannot be reproduced from Table 4's responses: the corrected total SS of Table 4 is
  // 261.22, while Table 5's term SS plus its residual (4 × MS_res, MS_res = 197.56/301.34)
  // add up to 225.25, and Table 4 gives A and E negative effects (−1.88°, −2.13°) although the
  // steepest-ascent path raised them. The values below are the correct analysis of Table 4:
  // only G is significant at 5 %.
  const Dataset d = seed_dataset("table04_plackett_burman.csv", {"A", "B", "C", "D", "E", "F", "G"},
                                 "repose_angle_deg");
  const Analysis a = analyze(d, ModelKind::linear, ranges_from_data(d));
  EXPECT_EQ(a.residual.df, 4);
  EXPECT_NEAR(a.total.ss, 261.224225, 1e-6);
  const std::map<std::string, double> ss{{"A", 10.622008}, {"B", 5.161408},  {"C", 0.210675},
                                         {"D", 3.131408},  {"E", 13.546875}, {"F", 1.248075},
                                         {"G", 205.758008}};
  for (const auto& [name, value] : ss) {
    EXPECT_NEAR(term(a, name).anova.ss, value, 1e-6) << name;
    // Orthogonal two-level design: SS_j = n b_j², the coded coefficient is half the main effect.
    EXPECT_NEAR(term(a, name).anova.ss, 12 * std::pow(term(a, name).coef_coded(0), 2), 1e-9);
  }
  EXPECT_NEAR(a.residual.ss, 21.5457667, 1e-6);
  EXPECT_LT(*term(a, "G").anova.p, 0.01);
  for (const char* n : {"A", "B", "C", "D", "E", "F"}) EXPECT_GT(*term(a, n).anova.p, 0.05) << n;
  EXPECT_NEAR(*term(a, "G").anova.f, 38.1992, 1e-4);
  // Pareto chart limits (Design-Expert): t(0.025, 4) = 2.7764 and Bonferroni t(0.025/7, 4) =
  // 5.0675 (upper-tail areas 0.025 and 0.003571, checked by numerical integration of the t(4)
  // density). From Table 4, G's |t| = 6.18 exceeds both (as the paper says), but A's 1.40 and
  // E's 1.59 stay under the t-value limit, which the paper reports them above.
  EXPECT_NEAR(a.t_crit_95, 2.7764, 1e-4);
  EXPECT_NEAR(a.bonferroni_t_95, 5.0675, 1e-4);
  const auto t_of = [&](const char* n) {
    return std::abs(term(a, n).coef_coded(0) / term(a, n).std_error(0));
  };
  EXPECT_GT(t_of("G"), a.bonferroni_t_95);
  EXPECT_LT(t_of("A"), a.t_crit_95);
  EXPECT_LT(t_of("E"), a.t_crit_95);
  EXPECT_FALSE(a.lack_of_fit);  // no replicated runs
  EXPECT_FALSE(a.pure_error);
}
