#pragma once
// The calibration's one box-constrained minimiser: projected gradient descent with Armijo
// backtracking along the projection arc (Bertsekas 1976, "On the Goldstein–Levitin–Polyak
// gradient projection method"), in the coded design box −1..1. Used for the single-response
// target (desirability.cpp) and the joint target of several responses (joint.cpp); both have
// analytic gradients of their fitted polynomials.
//
// From x (projected into the box), each iteration tries y = P(x − s ∇f(x)) with s halved until
// f(y) ≤ f(x) − armijo · ∇f(x)·(x − y); the accepted step is doubled for the next iteration.
// It stops when no step is accepted, an accepted step moves less than `step_tolerance`, the
// gradient's norm is below `gradient_tolerance`, f ≤ `stop_at`, or after `max_iterations`.
#include <Eigen/Core>
#include <functional>
#include <limits>

namespace auger::calibrate {

struct BoxDescentOptions {
  int max_iterations = 400;
  double initial_step = 1.0;
  int max_backtracks = 60;
  double armijo = 1e-4;
  double step_tolerance = 1e-12;
  double gradient_tolerance = 0.0;
  double stop_at = -std::numeric_limits<double>::infinity();  // e.g. 0 for a squared shortfall
};

/// f(x) and, when `gradient` is not null, ∇f(x) into it.
using BoxObjective = std::function<double(const Eigen::VectorXd& x, Eigen::VectorXd* gradient)>;

/// x projected into the box −1..1.
Eigen::VectorXd project_to_box(Eigen::VectorXd x);

/// The end point of the descent from `start` (any point; it is projected first).
Eigen::VectorXd box_descent(const BoxObjective& f, Eigen::VectorXd start,
                            const BoxDescentOptions& options);

}  // namespace auger::calibrate
