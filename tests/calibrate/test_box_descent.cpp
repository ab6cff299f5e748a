// calibrate/box_descent.hpp: the minimum of a convex quadratic inside the box, on its face when
// the unconstrained minimum lies outside, and the early stop at `stop_at`.
#include <gtest/gtest.h>

#include "calibrate/box_descent.hpp"

namespace auger::calibrate {
namespace {

/// f = Σ w_j (x_j − c_j)² with a coupling term, and its gradient.
BoxObjective bowl(Eigen::Vector2d c, int* calls = nullptr) {
  return [c, calls](const Eigen::VectorXd& x, Eigen::VectorXd* g) {
    if (calls) ++*calls;
    const Eigen::Vector2d d = x - c;
    if (g) *g = Eigen::Vector2d(2 * d(0) + 0.5 * d(1), 8 * d(1) + 0.5 * d(0));
    return d(0) * d(0) + 4 * d(1) * d(1) + 0.5 * d(0) * d(1);
  };
}

TEST(BoxDescent, FindsAnInteriorMinimum) {
  BoxDescentOptions o;
  const Eigen::VectorXd x = box_descent(bowl({0.3, -0.4}), Eigen::Vector2d(-0.9, 0.9), o);
  EXPECT_NEAR(x(0), 0.3, 1e-5);
  EXPECT_NEAR(x(1), -0.4, 1e-5);
}

TEST(BoxDescent, EndsOnTheFaceWhenTheMinimumIsOutside) {
  // Minimum at (2, 0.1): on the face x0 = 1 the best x1 solves 8 (x1 − 0.1) + 0.5 (1 − 2) = 0.
  BoxDescentOptions o;
  const Eigen::VectorXd x = box_descent(bowl({2.0, 0.1}), Eigen::Vector2d(0.0, 0.0), o);
  EXPECT_DOUBLE_EQ(x(0), 1.0);
  EXPECT_NEAR(x(1), 0.1 + 0.5 / 8, 1e-5);
  // A start outside the box is projected first.
  const Eigen::VectorXd y = box_descent(bowl({2.0, 0.1}), Eigen::Vector2d(5.0, -7.0), o);
  EXPECT_NEAR((x - y).norm(), 0.0, 1e-5);
}

TEST(BoxDescent, StopsOnceTheObjectiveReachesStopAt) {
  int calls_to_min = 0, calls_to_stop = 0;
  BoxDescentOptions o;
  box_descent(bowl({0.3, -0.4}, &calls_to_min), Eigen::Vector2d(-0.9, 0.9), o);
  o.stop_at = 0.5;
  const Eigen::VectorXd x =
      box_descent(bowl({0.3, -0.4}, &calls_to_stop), Eigen::Vector2d(-0.9, 0.9), o);
  EXPECT_LE(bowl({0.3, -0.4})(x, nullptr), 0.5);
  EXPECT_GT(bowl({0.3, -0.4})(x, nullptr), 1e-6);  // stopped early, not at the minimum
  EXPECT_LT(calls_to_stop, calls_to_min);
}

}  // namespace
}  // namespace auger::calibrate
