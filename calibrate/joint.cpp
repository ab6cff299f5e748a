#include "calibrate/joint.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "calibrate/box_descent.hpp"
#include "core/error.hpp"

namespace auger::calibrate {
namespace {

double objective_of(const std::vector<JointTerm>& terms, const Eigen::VectorXd& x) {
  double j = 0;
  for (const auto& t : terms) {
    const double z = (t.model->predict_coded(x) - t.target) / t.sd;
    j += t.weight * z * z;
  }
  return j;
}

Eigen::VectorXd gradient_of(const std::vector<JointTerm>& terms, const Eigen::VectorXd& x) {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
  for (const auto& t : terms) {
    const double z = (t.model->predict_coded(x) - t.target) / t.sd;
    g += (2.0 * t.weight * z / t.sd) * t.model->gradient_coded(x);
  }
  return g;
}

/// The projected-gradient descent of box_descent.hpp on J from x0.
Eigen::VectorXd descend(const std::vector<JointTerm>& terms, const Eigen::VectorXd& x0,
                        int iterations) {
  BoxDescentOptions o;
  o.max_iterations = iterations;
  o.initial_step = 0.5;
  o.max_backtracks = 40;
  o.step_tolerance = 1e-13;
  o.gradient_tolerance = 1e-14;
  return box_descent(
      [&](const Eigen::VectorXd& x, Eigen::VectorXd* grad) {
        if (grad) *grad = gradient_of(terms, x);
        return objective_of(terms, x);
      },
      x0, o);
}

}  // namespace

JointPoint joint_at(const std::vector<JointTerm>& terms, const Eigen::VectorXd& coded) {
  JointPoint p;
  p.coded = coded;
  for (const auto& t : terms) {
    const double y = t.model->predict_coded(coded);
    p.predicted.push_back(y);
    p.misfit.push_back((y - t.target) / t.sd);
    p.objective += t.weight * p.misfit.back() * p.misfit.back();
  }
  return p;
}

JointPoint minimise_joint(const std::vector<JointTerm>& terms,
                          const std::vector<Eigen::VectorXd>& starts, const JointOptions& opt) {
  if (terms.empty()) throw RunError("calibrate: joint target without responses");
  const int d = static_cast<int>(terms.front().model->factors.size());
  for (const auto& t : terms)
    if (!t.model || static_cast<int>(t.model->factors.size()) != d || !(t.sd > 0) ||
        !(t.weight >= 0))
      throw RunError(
          "calibrate: joint target terms must share the factors and have sd > 0, weight >= 0");
  std::vector<Eigen::VectorXd> all{Eigen::VectorXd::Zero(d)};
  for (const auto& s : starts) all.push_back(project_to_box(s));
  std::mt19937_64 rng(opt.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < opt.random_starts; ++i) {
    Eigen::VectorXd x(d);
    for (int j = 0; j < d; ++j) x[j] = u(rng);
    all.push_back(x);
  }
  JointPoint best;
  bool have = false;
  for (const auto& s : all) {
    const JointPoint p = joint_at(terms, descend(terms, s, opt.max_iterations));
    // Lower J wins; within a relative 1e-9 (a flat valley: the targets met on a curve) the
    // point nearer the design centre, the better-supported prediction.
    const double tol = 1e-9 * std::max(1.0, best.objective);
    if (!have || p.objective < best.objective - tol ||
        (p.objective <= best.objective + tol && p.coded.norm() < best.coded.norm())) {
      best = p;
      have = true;
    }
  }
  return best;
}

std::vector<ParetoPoint> pareto_front(const std::vector<JointTerm>& terms,
                                      const std::vector<Eigen::VectorXd>& starts, int n,
                                      const JointOptions& opt) {
  if (terms.size() < 2 || n < 2)
    throw RunError("calibrate: a Pareto front needs two responses and two weights");
  std::vector<ParetoPoint> front;
  for (int k = 0; k < n; ++k) {
    const double lambda = static_cast<double>(k) / (n - 1);
    std::vector<JointTerm> t = terms;
    t[0].weight = lambda;
    t[1].weight = 1.0 - lambda;
    ParetoPoint p;
    p.lambda = lambda;
    // Reported with the terms' own weights (J of the calibration), the front's λ beside it.
    p.point = joint_at(terms, minimise_joint(t, starts, opt).coded);
    front.push_back(p);
  }
  return front;
}

bool all_met(const JointPoint& p) {
  return std::all_of(p.misfit.begin(), p.misfit.end(), [](double z) { return std::abs(z) <= 1.0; });
}

}  // namespace auger::calibrate
