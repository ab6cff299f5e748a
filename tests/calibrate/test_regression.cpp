// Least squares and ANOVA against closed forms, and the refusals of bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "calibrate/regression.hpp"
#include "core/error.hpp"

using namespace auger::calibrate;
using auger::InputError;

namespace {

Dataset grid_quadratic(double noise_sd, std::uint64_t seed) {
  // 3×3 grid with the centre replicated, y = 2 + 0.5 A − 1.5 B + 0.25 AB + 1.0 A² − 0.5 B² (coded,
  // A on 10..30, B on 0..1).
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> eps(0.0, noise_sd);
  Dataset d;
  d.factor_names = {"A", "B"};
  std::vector<std::pair<double, double>> pts;
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j) pts.push_back({i, j});
  pts.push_back({0, 0});
  pts.push_back({0, 0});
  d.x.resize(static_cast<Eigen::Index>(pts.size()), 2);
  d.y.resize(static_cast<Eigen::Index>(pts.size()));
  for (std::size_t r = 0; r < pts.size(); ++r) {
    const double a = pts[r].first, b = pts[r].second;
    d.x(static_cast<Eigen::Index>(r), 0) = 20 + 10 * a;
    d.x(static_cast<Eigen::Index>(r), 1) = 0.5 + 0.5 * b;
    d.y(static_cast<Eigen::Index>(r)) =
        2 + 0.5 * a - 1.5 * b + 0.25 * a * b + 1.0 * a * a - 0.5 * b * b + eps(rng);
  }
  return d;
}

}  // namespace

TEST(LeastSquares, ExactQuadraticRecovered) {
  const Dataset d = grid_quadratic(0.0, 1);
  // Exact data: the residual is zero, so F and p are undefined, but a tiny noise keeps it finite.
  Dataset noisy = grid_quadratic(1e-6, 2);
  const Analysis a = analyze(noisy, ModelKind::quadratic, {{"A", 10, 30}, {"B", 0, 1}});
  EXPECT_NEAR(a.intercept_coded, 2.0, 1e-5);
  const double expected[5] = {0.5, -1.5, 0.25, 1.0, -0.5};
  for (int t = 0; t < 5; ++t)
    EXPECT_NEAR(a.terms[static_cast<std::size_t>(t)].coef_coded(0), expected[t], 1e-5);
  EXPECT_EQ(a.terms[2].name, "AB");
  EXPECT_EQ(a.terms[3].name, "A^2");
  EXPECT_NEAR(a.r2, 1.0, 1e-9);
  // Actual units: A = 20 + 10 a, B = 0.5 + 0.5 b  ⇒  coefficient of A² is 1.0/100, of AB 0.25/5.
  EXPECT_NEAR(*a.terms[3].coef_actual, 0.01, 1e-7);
  EXPECT_NEAR(*a.terms[2].coef_actual, 0.05, 1e-6);
  const Analysis exact = analyze(d, ModelKind::quadratic, {{"A", 10, 30}, {"B", 0, 1}});
  EXPECT_FALSE(exact.model.f);  // MS_res = 0: no F test
}

TEST(LeastSquares, SimpleLinearRegressionClosedForm) {
  // y = b0 + b1 x: b1 = Sxy/Sxx, SS_model = Sxy²/Sxx, F = SS_model/(SS_res/(n−2)).
  const std::vector<double> x{1, 2, 3, 4, 5, 6, 7}, y{1.2, 1.9, 3.2, 3.8, 5.1, 6.3, 6.8};
  Dataset d;
  d.factor_names = {"x"};
  d.x = Eigen::Map<const Eigen::VectorXd>(x.data(), 7);
  d.y = Eigen::Map<const Eigen::VectorXd>(y.data(), 7);
  const Analysis a = analyze(d, ModelKind::linear, {{"x", 1, 7}});
  double mx = 4, my = 0, sxy = 0, sxx = 0;
  for (double v : y) my += v / 7;
  for (int i = 0; i < 7; ++i)
    sxy += (x[static_cast<std::size_t>(i)] - mx) * (y[static_cast<std::size_t>(i)] - my),
        sxx += std::pow(x[static_cast<std::size_t>(i)] - mx, 2);
  EXPECT_NEAR(*a.terms[0].coef_actual, sxy / sxx, 1e-12);
  EXPECT_NEAR(a.terms[0].coef_coded(0), 3 * sxy / sxx, 1e-12);  // half range 3
  EXPECT_NEAR(a.intercept_actual, my - sxy / sxx * mx, 1e-12);
  EXPECT_NEAR(a.model.ss, sxy * sxy / sxx, 1e-10);
  EXPECT_NEAR(*a.model.f, a.model.ss / (a.residual.ss / 5), 1e-9);
  // Standard error of the slope: σ/√Sxx (actual units) ⇒ ×3 in coded units.
  EXPECT_NEAR(a.terms[0].std_error(0), 3 * a.std_dev / std::sqrt(sxx), 1e-12);
  // t² = F for a single regressor; t(0.975, 5) = 2.570582 (tables).
  EXPECT_NEAR(std::pow(a.terms[0].coef_coded(0) / a.terms[0].std_error(0), 2), *a.terms[0].anova.f,
              1e-8);
  EXPECT_NEAR(a.t_crit_95, 2.570582, 1e-6);
  EXPECT_NEAR(a.mean, my, 1e-12);
}

TEST(LeastSquares, FDistributionTail) {
  // Tabulated upper 5 % points: F(1, 4) = 7.7086, F(3, 10) = 3.7083, F(9, 7) = 3.6767.
  EXPECT_NEAR(f_upper_tail(7.7086, 1, 4), 0.05, 1e-5);
  EXPECT_NEAR(f_upper_tail(3.7083, 3, 10), 0.05, 1e-5);
  EXPECT_NEAR(f_upper_tail(3.6767, 9, 7), 0.05, 1e-5);
}

TEST(LeastSquares, LackOfFitSplitsTheResidual) {
  const Dataset d = grid_quadratic(0.1, 7);
  const Analysis a = analyze(d, ModelKind::linear, {{"A", 10, 30}, {"B", 0, 1}});
  ASSERT_TRUE(a.lack_of_fit && a.pure_error);
  EXPECT_EQ(a.pure_error->df, 2);  // three centre runs
  EXPECT_EQ(a.lack_of_fit->df, a.residual.df - 2);
  EXPECT_NEAR(a.lack_of_fit->ss + a.pure_error->ss, a.residual.ss, 1e-10);
  const double c = (d.y(4) + d.y(9) + d.y(10)) / 3;  // the centre runs are rows 4, 9, 10
  EXPECT_NEAR(a.pure_error->ss,
              std::pow(d.y(4) - c, 2) + std::pow(d.y(9) - c, 2) + std::pow(d.y(10) - c, 2), 1e-12);
  // The linear model misses the curvature: lack of fit is significant.
  EXPECT_LT(*a.lack_of_fit->p, 0.05);
}

TEST(LeastSquares, SumOfSquaresTypesAgreeForBalancedData) {
  // Balanced 3 × 2 layout with two runs per cell: Type I, II and III coincide.
  Dataset d;
  d.factor_names = {"a", "b"};
  d.x.resize(12, 2);
  d.y.resize(12);
  const double cell[3][2] = {{10, 12}, {14, 19}, {11, 15}};
  int r = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j)
      for (int rep = 0; rep < 2; ++rep, ++r) {
        d.x(r, 0) = i;
        d.x(r, 1) = j;
        d.y(r) = cell[i][j] + (rep ? 0.5 : -0.5) * (1 + 0.1 * i);
      }
  const Analysis t1 = analyze(d, ModelKind::two_way, {}, SumOfSquares::sequential_type1);
  const Analysis t2 = analyze(d, ModelKind::two_way, {}, SumOfSquares::hierarchical_type2);
  const Analysis t3 = analyze(d, ModelKind::two_way, {}, SumOfSquares::partial_type3);
  for (std::size_t t = 0; t < 3; ++t) {
    EXPECT_NEAR(t1.terms[t].anova.ss, t3.terms[t].anova.ss, 1e-9);
    EXPECT_NEAR(t2.terms[t].anova.ss, t3.terms[t].anova.ss, 1e-9);
  }
  // Closed form for balanced data: SS_a = b·r Σ (ȳ_i.. − ȳ)² with b·r = 4 runs per level of a.
  const double grand = (10 + 12 + 14 + 19 + 11 + 15) / 6.0;
  double ss_a = 0;
  for (const auto& c : cell) ss_a += 4 * std::pow((c[0] + c[1]) / 2 - grand, 2);
  EXPECT_NEAR(t3.terms[0].anova.ss, ss_a, 1e-9);
  EXPECT_EQ(t3.terms[2].name, "ab");
  EXPECT_EQ(t3.terms[2].df, 2);
}

TEST(LeastSquares, BadInputIsRefusedWithOneLine) {
  Dataset d = grid_quadratic(0.1, 3);
  // Too few runs: the quadratic in two factors has 6 coefficients.
  Dataset few = d;
  few.x.conservativeResize(6, 2);
  few.y.conservativeResize(6);
  try {
    analyze(few, ModelKind::quadratic, ranges_from_data(few));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("expected at least 7 runs"), std::string::npos)
        << e.what();
  }
  // Singular: B is a linear function of A.
  Dataset singular = d;
  singular.x.col(1) = 2.0 * singular.x.col(0);
  try {
    analyze(singular, ModelKind::linear, ranges_from_data(singular));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("term B is not estimable"), std::string::npos) << e.what();
  }
  // A response that does not vary, a non-finite value.
  Dataset flat = d;
  flat.y.setConstant(3.0);
  EXPECT_THROW(analyze(flat, ModelKind::linear, ranges_from_data(flat)), InputError);
  Dataset nan = d;
  nan.y(2) = std::nan("");
  EXPECT_THROW(analyze(nan, ModelKind::linear, ranges_from_data(d)), InputError);
  // Two-way: not two factors, an empty cell.
  Dataset three = d;
  three.factor_names = {"A", "B", "C"};
  three.x.conservativeResize(d.x.rows(), 3);
  three.x.col(2).setZero();
  EXPECT_THROW(analyze(three, ModelKind::two_way, {}), InputError);
  Dataset gap = d;  // drop the A = +1, B = +1 corner
  gap.x.conservativeResize(8, 2);
  gap.y.conservativeResize(8);
  try {
    analyze(gap, ModelKind::two_way, {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no run at A = 30, B = 1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_model_kind("cubic"), InputError);
  EXPECT_THROW(parse_ss_type("4"), InputError);
}
