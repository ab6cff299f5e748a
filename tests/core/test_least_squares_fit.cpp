// core/least_squares_fit.hpp: the leverages of a straight-line fit in closed form, the
// leave-one-out residuals equal to refitting without the run, and no PRESS for a run the fit
// must pass through.
#include <gtest/gtest.h>

#include <cmath>

#include "core/least_squares_fit.hpp"

namespace auger {
namespace {

Eigen::MatrixXd line_matrix(const Eigen::VectorXd& t) {
  Eigen::MatrixXd x(t.size(), 2);
  x.col(0).setOnes();
  x.col(1) = t;
  return x;
}

TEST(LeastSquaresFit, StraightLineLeveragesAreTheClosedForm) {
  Eigen::VectorXd t(6), y(6);
  t << 0.0, 1.0, 2.0, 4.0, 7.0, 11.0;
  y << 1.1, 2.9, 5.2, 8.8, 15.1, 23.2;
  const LeastSquaresFit f = fit_least_squares(line_matrix(t), y);
  EXPECT_EQ(f.rank, 2);
  const double mean = t.mean();
  const double sxx = (t.array() - mean).square().sum();
  for (Eigen::Index i = 0; i < t.size(); ++i)
    EXPECT_NEAR(f.leverage(i), 1.0 / 6 + (t(i) - mean) * (t(i) - mean) / sxx, 1e-13) << i;
  const double slope = ((t.array() - mean) * (y.array() - y.mean())).sum() / sxx;
  EXPECT_NEAR(f.coefficients(1), slope, 1e-12);
  EXPECT_NEAR(f.coefficients(0), y.mean() - slope * mean, 1e-12);
  EXPECT_NEAR(f.residuals.sum(), 0.0, 1e-12);
}

TEST(LeastSquaresFit, LeaveOneOutResidualsEqualRefittingWithoutTheRun) {
  Eigen::VectorXd t(7), y(7);
  t << -1.0, -0.6, -0.1, 0.2, 0.5, 0.8, 1.0;
  y << 3.0, 1.9, 1.2, 1.1, 1.6, 2.4, 3.3;
  Eigen::MatrixXd x(7, 3);  // quadratic
  x.col(0).setOnes();
  x.col(1) = t;
  x.col(2) = t.array().square();
  const LeastSquaresFit f = fit_least_squares(x, y);
  const Eigen::VectorXd loo = f.loo_residuals(1e-10);
  double press = 0;
  for (Eigen::Index i = 0; i < 7; ++i) {
    Eigen::MatrixXd xi(6, 3);
    Eigen::VectorXd yi(6);
    for (Eigen::Index r = 0, k = 0; r < 7; ++r)
      if (r != i) {
        xi.row(k) = x.row(r);
        yi(k++) = y(r);
      }
    const double prediction = x.row(i).dot(fit_least_squares(xi, yi).coefficients);
    EXPECT_NEAR(loo(i), y(i) - prediction, 1e-10) << i;
    press += (y(i) - prediction) * (y(i) - prediction);
  }
  ASSERT_TRUE(f.press(1e-10));
  EXPECT_NEAR(*f.press(1e-10), press, 1e-10);
}

TEST(LeastSquaresFit, NoPressWhenTheFitMustPassThroughARun) {
  // The third column is an indicator of run 3 only: its leverage is 1.
  Eigen::MatrixXd x(5, 3);
  x << 1, 0, 0, 1, 1, 0, 1, 2, 0, 1, 3, 1, 1, 4, 0;
  Eigen::VectorXd y(5);
  y << 0.1, 1.0, 2.1, 9.0, 3.9;
  const LeastSquaresFit f = fit_least_squares(x, y);
  EXPECT_NEAR(f.leverage(3), 1.0, 1e-12);
  EXPECT_NEAR(f.residuals(3), 0.0, 1e-12);
  EXPECT_TRUE(std::isinf(f.loo_residuals(1e-9)(3)));
  EXPECT_FALSE(f.press(1e-9));
}

TEST(LeastSquaresFit, RankDeficientColumnsGiveTheMinimumNormSolution) {
  Eigen::MatrixXd x(4, 3);
  x << 1, 1, 2, 1, 2, 4, 1, 3, 6, 1, 4, 8;  // column 3 = 2 × column 2
  Eigen::VectorXd y(4);
  y << 1, 2, 3, 4;
  const LeastSquaresFit f = fit_least_squares(x, y);
  EXPECT_EQ(f.rank, 2);
  EXPECT_NEAR(f.residuals.norm(), 0.0, 1e-12);
  // y = t: slope 1 on t shared as 1/5 and 2/5 by the columns t and 2t (the least-norm split).
  EXPECT_NEAR(f.coefficients(1), 0.2, 1e-12);
  EXPECT_NEAR(f.coefficients(2), 0.4, 1e-12);
}

}  // namespace
}  // namespace auger
