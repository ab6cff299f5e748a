// Ipopt through the TNLP adapter on problems with known optima and multipliers.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "optimize/ipopt_adapter.hpp"

namespace {
using namespace auger::optimize;
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Hock & Schittkowski problem 71 (Ipopt's hs071 example): f* = 17.0140173 at
/// x* = (1, 4.7429994, 3.8211503, 1.3794082).
class Hs071 final : public SmoothProblem {
 public:
  mutable int calls = 0;
  int n() const override { return 4; }
  int m() const override { return 2; }
  Eigen::VectorXd x_lower() const override { return Eigen::Vector4d::Constant(1.0); }
  Eigen::VectorXd x_upper() const override { return Eigen::Vector4d::Constant(5.0); }
  Eigen::VectorXd g_lower() const override { return Eigen::Vector2d(25.0, 40.0); }
  Eigen::VectorXd g_upper() const override { return Eigen::Vector2d(kInf, 40.0); }
  Eigen::VectorXd start() const override { return Eigen::Vector4d(1.0, 5.0, 5.0, 1.0); }
  SmoothValues evaluate(const Eigen::VectorXd& x) const override {
    ++calls;
    SmoothValues v;
    v.f = x(0) * x(3) * (x(0) + x(1) + x(2)) + x(2);
    v.grad_f = Eigen::Vector4d(x(3) * (2 * x(0) + x(1) + x(2)), x(0) * x(3), x(0) * x(3) + 1.0,
                               x(0) * (x(0) + x(1) + x(2)));
    v.g = Eigen::Vector2d(x.prod(), x.squaredNorm());
    v.jacobian.resize(2, 4);
    v.jacobian.row(0) << x(1) * x(2) * x(3), x(0) * x(2) * x(3), x(0) * x(1) * x(3),
        x(0) * x(1) * x(2);
    v.jacobian.row(1) = 2.0 * x.transpose();
    return v;
  }
};

TEST(IpoptAdapter, Hs071ReachesThePublishedOptimum) {
  Hs071 p;
  const IpoptResult r = solve_with_ipopt(p);
  ASSERT_TRUE(r.success) << r.status;
  EXPECT_EQ(r.status, "success");
  EXPECT_NEAR(r.objective, 17.014017, 1e-6);
  EXPECT_NEAR(r.x(0), 1.0, 1e-6);
  EXPECT_NEAR(r.x(1), 4.7429994, 1e-5);
  EXPECT_NEAR(r.x(2), 3.8211503, 1e-5);
  EXPECT_NEAR(r.x(3), 1.3794082, 1e-5);
  EXPECT_GT(r.iterations, 0);
  // x1 sits on its lower bound: its multiplier is positive, the others' vanish.
  EXPECT_GT(r.z_lower(0), 0.1);
  EXPECT_NEAR(r.z_upper(1), 0.0, 1e-6);
  // The product constraint is active at its lower bound: Ipopt's lambda is negative there.
  EXPECT_LT(r.lambda(0), 0.0);
  // The cache on new_x: one problem evaluation per distinct x, though Ipopt asks for f, grad f,
  // g and the Jacobian separately.
  EXPECT_EQ(r.evaluations, p.calls);
  EXPECT_LT(r.evaluations, 4 * (r.iterations + 1) + 20);
}

/// min x^2 + y^2  s.t.  g = 1 - x - y <= 0: optimum (1/2, 1/2), multiplier lambda = 1 from
/// grad f + lambda grad g = 0: (1, 1) - lambda (1, 1) = 0.
class ActiveHalfPlane final : public SmoothProblem {
 public:
  int n() const override { return 2; }
  int m() const override { return 1; }
  Eigen::VectorXd x_lower() const override { return Eigen::Vector2d::Constant(-10.0); }
  Eigen::VectorXd x_upper() const override { return Eigen::Vector2d::Constant(10.0); }
  Eigen::VectorXd g_lower() const override { return Eigen::VectorXd::Constant(1, -kInf); }
  Eigen::VectorXd g_upper() const override { return Eigen::VectorXd::Constant(1, 0.0); }
  Eigen::VectorXd start() const override { return Eigen::Vector2d(3.0, -1.0); }
  SmoothValues evaluate(const Eigen::VectorXd& x) const override {
    SmoothValues v;
    v.f = x.squaredNorm();
    v.grad_f = 2.0 * x;
    v.g = Eigen::VectorXd::Constant(1, 1.0 - x(0) - x(1));
    v.jacobian = Eigen::RowVector2d(-1.0, -1.0);
    return v;
  }
};

TEST(IpoptAdapter, ActiveInequalityHasTheAnalyticMultiplier) {
  const IpoptResult r = solve_with_ipopt(ActiveHalfPlane{});
  ASSERT_TRUE(r.success) << r.status;
  EXPECT_NEAR(r.x(0), 0.5, 1e-7);
  EXPECT_NEAR(r.x(1), 0.5, 1e-7);
  EXPECT_NEAR(r.objective, 0.5, 1e-7);
  EXPECT_NEAR(r.lambda(0), 1.0, 1e-6);
}

/// min (x - 2)^2 on [-1, 1]: x* = 1 on the upper bound, z_U = -f'(1) = 2.
class BoundActive final : public SmoothProblem {
 public:
  int n() const override { return 1; }
  int m() const override { return 0; }
  Eigen::VectorXd x_lower() const override { return Eigen::VectorXd::Constant(1, -1.0); }
  Eigen::VectorXd x_upper() const override { return Eigen::VectorXd::Constant(1, 1.0); }
  Eigen::VectorXd g_lower() const override { return Eigen::VectorXd(0); }
  Eigen::VectorXd g_upper() const override { return Eigen::VectorXd(0); }
  Eigen::VectorXd start() const override { return Eigen::VectorXd::Constant(1, 0.0); }
  SmoothValues evaluate(const Eigen::VectorXd& x) const override {
    SmoothValues v;
    v.f = (x(0) - 2.0) * (x(0) - 2.0);
    v.grad_f = Eigen::VectorXd::Constant(1, 2.0 * (x(0) - 2.0));
    v.g = Eigen::VectorXd(0);
    v.jacobian = Eigen::MatrixXd(0, 1);
    return v;
  }
};

TEST(IpoptAdapter, BoundMultiplierOfAnActiveUpperBound) {
  const IpoptResult r = solve_with_ipopt(BoundActive{});
  ASSERT_TRUE(r.success) << r.status;
  EXPECT_NEAR(r.x(0), 1.0, 1e-7);
  EXPECT_NEAR(r.z_upper(0), 2.0, 1e-6);
  EXPECT_NEAR(r.z_lower(0), 0.0, 1e-6);
}

/// x >= 2 and x <= 1 cannot both hold: Ipopt must say so, not claim success.
class Infeasible final : public SmoothProblem {
 public:
  int n() const override { return 1; }
  int m() const override { return 1; }
  Eigen::VectorXd x_lower() const override { return Eigen::VectorXd::Constant(1, -5.0); }
  Eigen::VectorXd x_upper() const override { return Eigen::VectorXd::Constant(1, 1.0); }
  Eigen::VectorXd g_lower() const override { return Eigen::VectorXd::Constant(1, 2.0); }
  Eigen::VectorXd g_upper() const override { return Eigen::VectorXd::Constant(1, kInf); }
  Eigen::VectorXd start() const override { return Eigen::VectorXd::Constant(1, 0.0); }
  SmoothValues evaluate(const Eigen::VectorXd& x) const override {
    SmoothValues v;
    v.f = x(0) * x(0);
    v.grad_f = Eigen::VectorXd::Constant(1, 2.0 * x(0));
    v.g = x;
    v.jacobian = Eigen::MatrixXd::Ones(1, 1);
    return v;
  }
};

TEST(IpoptAdapter, ReportsInfeasibility) {
  const IpoptResult r = solve_with_ipopt(Infeasible{});
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.status, "locally_infeasible");
}

}  // namespace
