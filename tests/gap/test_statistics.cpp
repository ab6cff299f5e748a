// Statistics of the diagnosis against closed forms and published tables, and the bounded
// Levenberg-Marquardt fit against known optima.
#include <gtest/gtest.h>

#include <cmath>

#include "gap/diagnosis.hpp"
#include "gap/least_squares.hpp"

using namespace auger::gap;

TEST(Statistics, TIntervalUsesStudentQuantile) {
  // n = 10: t(0.975, 9) = 2.262157 (any t table).
  const std::vector<double> x = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  // sample variance of 1..10 = 55/6
  EXPECT_NEAR(t_interval_half_width(x, 0.95), 2.262157 * std::sqrt(55.0 / 6.0) / std::sqrt(10.0),
              1e-5);
  EXPECT_TRUE(std::isnan(t_interval_half_width({1.0}, 0.95)));
  // n = 2: t(0.975, 1) = 12.7062.
  EXPECT_NEAR(t_interval_half_width({0.0, 2.0}, 0.95), 12.7062 * std::sqrt(2.0) / std::sqrt(2.0),
              1e-3);
}

TEST(Statistics, OneSidedPairedTest) {
  // mean 1, sd 1, n = 4: t = 2, df 3, one-sided p = 0.0697 (t table).
  const std::vector<double> d = {1 - std::sqrt(0.75), 1 + std::sqrt(0.75), 1 - std::sqrt(0.75),
                                 1 + std::sqrt(0.75)};
  EXPECT_NEAR(one_sided_p_greater(d), 0.06966, 1e-4);
  std::vector<double> neg = d;
  for (double& v : neg) v = -v;
  EXPECT_NEAR(one_sided_p_greater(neg), 1.0 - 0.06966, 1e-4);
}

TEST(Statistics, AiccPenalisesParameters) {
  // Hurvich & Tsai: n ln(SSE/n) + 2k + 2k(k+1)/(n-k-1).
  EXPECT_NEAR(aicc(2.0, 20, 2), 20 * std::log(0.1) + 4 + 12.0 / 17.0, 1e-12);
  EXPECT_LT(aicc(2.0, 20, 1), aicc(2.0, 20, 2));
  EXPECT_TRUE(std::isinf(aicc(1.0, 3, 2)));
}

TEST(BoundedLeastSquares, RecoversExponentialDecay) {
  // y = a exp(-b t) sampled without noise; a = 2.5, b = 1.3.
  std::vector<double> t, y;
  for (int i = 0; i < 30; ++i) {
    t.push_back(0.1 * i);
    y.push_back(2.5 * std::exp(-1.3 * t.back()));
  }
  auto r = [&](const std::vector<double>& p) {
    std::vector<double> res(t.size());
    for (std::size_t i = 0; i < t.size(); ++i) res[i] = p[0] * std::exp(-p[1] * t[i]) - y[i];
    return res;
  };
  const BoundedFit f = bounded_least_squares(r, {0.0, 0.0}, {10.0, 5.0});
  EXPECT_NEAR(f.x[0], 2.5, 1e-4);
  EXPECT_NEAR(f.x[1], 1.3, 1e-4);
  EXPECT_LT(f.cost, 1e-8);
}

TEST(BoundedLeastSquares, StopsAtAnActiveBound) {
  // min (x - 3)^2 + (y + 1)^2 on [0, 2] x [0, 1]: the corner (2, 0).
  auto r = [](const std::vector<double>& p) { return std::vector<double>{p[0] - 3.0, p[1] + 1.0}; };
  const BoundedFit f = bounded_least_squares(r, {0.0, 0.0}, {2.0, 1.0});
  EXPECT_NEAR(f.x[0], 2.0, 1e-9);
  EXPECT_NEAR(f.x[1], 0.0, 1e-9);
  EXPECT_NEAR(f.cost, 0.5 * (1.0 + 1.0), 1e-9);
}

TEST(BoundedLeastSquares, GridEscapesALocalMinimum) {
  // r = sin(5x) + 0.1 x - c has several local minima on [0, 3]; the global one is near x = 2.83
  // for c = 1.2 (sin(5x) = 1 at x = 0.314, 1.571, 2.827; 0.1 x makes the last one exact).
  auto r = [](const std::vector<double>& p) {
    return std::vector<double>{std::sin(5 * p[0]) + 0.1 * p[0] - 1.2828};
  };
  LeastSquaresOptions coarse;
  coarse.grid_points_per_axis =
      3;  // 0.5, 1.5, 2.5: LM from there ends in the local minimum at 1.57
  EXPECT_GT(bounded_least_squares(r, {0.0}, {3.0}, {}, coarse).cost, 1e-3);
  LeastSquaresOptions fine;
  fine.grid_points_per_axis = 9;  // a start within the basin of 2.83
  EXPECT_LT(bounded_least_squares(r, {0.0}, {3.0}, {}, fine).cost, 1e-6);
}
