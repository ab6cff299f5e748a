#pragma once
// A smooth nonlinear program  min f(x)  s.t.  x_lo <= x <= x_hi,  g_lo <= g(x) <= g_hi,
// independent of any solver. ipopt_adapter.hpp solves it with Ipopt; the problem itself
// (surrogate optimum in a trust region, the torque-table study, tests) lives here.
#include <Eigen/Dense>

namespace auger::optimize {

/// Everything at one x: evaluated together so f, g and their derivatives share the work.
struct SmoothValues {
  double f = 0.0;
  Eigen::VectorXd grad_f;    // n
  Eigen::VectorXd g;         // m
  Eigen::MatrixXd jacobian;  // m x n, dense
};

class SmoothProblem {
 public:
  virtual ~SmoothProblem() = default;
  virtual int n() const = 0;
  virtual int m() const = 0;
  virtual Eigen::VectorXd x_lower() const = 0;
  virtual Eigen::VectorXd x_upper() const = 0;
  /// Constraint bounds; use +-infinity (or beyond +-1e19, Ipopt's default) for a one-sided one.
  virtual Eigen::VectorXd g_lower() const = 0;
  virtual Eigen::VectorXd g_upper() const = 0;
  virtual Eigen::VectorXd start() const = 0;
  virtual SmoothValues evaluate(const Eigen::VectorXd& x) const = 0;
};

}  // namespace auger::optimize
