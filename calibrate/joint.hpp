#pragma once
// Joint target of several fitted responses (calibrate with more than one response).
//
// Each response i has a fitted surface ŷ_i(x) (x coded, −1..1 box), a target t_i, an
// uncertainty s_i (one standard deviation of the target) and a weight w_i, all on the modelled
// scale (ln y for a log-transformed response). The standardized misfit is z_i = (ŷ_i − t_i)/s_i
// and the joint target is the weighted least squares
//     J(x) = Σ_i w_i z_i(x)²,
// minimised inside the box by a multi-start projected gradient descent (box_descent.hpp; analytic
// gradients of the polynomials, backtracking line search). J is a polynomial of degree four for
// quadratic surfaces, so it can have several local minima: every start is run and the lowest end
// point kept (ties: the one nearest the centre).
//
// The trade-off between the first two responses is the Pareto front of (|z_1|, |z_2|) over the
// box, traced by sweeping the weight λ in J_λ = λ z_1² + (1 − λ) z_2² (the other responses, if
// any, keep their weights). Both targets can be met when the joint optimum has |z_i| ≤ 1 for
// every response (each fitted value inside its target's one-sd band).
#include <Eigen/Dense>
#include <cstdint>
#include <string>
#include <vector>

#include "calibrate/regression.hpp"

namespace auger::calibrate {

/// One response of the joint target, on the modelled scale.
struct JointTerm {
  const Analysis* model = nullptr;
  double target = 0;
  double sd = 1;      // > 0
  double weight = 1;  // ≥ 0
};

struct JointOptions {
  int random_starts = 100;  // besides the centre and the extra starts given
  std::uint64_t seed = 1;
  int max_iterations = 400;
};

struct JointPoint {
  Eigen::VectorXd coded;
  std::vector<double> predicted;  // ŷ_i (modelled scale)
  std::vector<double> misfit;     // z_i
  double objective = 0;           // J
};

/// ŷ, z and J at a coded point.
JointPoint joint_at(const std::vector<JointTerm>& terms, const Eigen::VectorXd& coded);

/// The minimum of J in the coded box −1..1 (`starts`: extra start points, e.g. the design's).
JointPoint minimise_joint(const std::vector<JointTerm>& terms,
                          const std::vector<Eigen::VectorXd>& starts,
                          const JointOptions& options = {});

struct ParetoPoint {
  double lambda = 0;  // weight on response 0; 1 − lambda on response 1
  JointPoint point;
};

/// The front of responses 0 and 1: the minimum of J_λ for λ = 0, 1/(n−1), …, 1 (n ≥ 2 points).
std::vector<ParetoPoint> pareto_front(const std::vector<JointTerm>& terms,
                                      const std::vector<Eigen::VectorXd>& starts, int n,
                                      const JointOptions& options = {});

/// Whether every response's misfit is within its uncertainty (|z_i| ≤ 1).
bool all_met(const JointPoint& p);

}  // namespace auger::calibrate
