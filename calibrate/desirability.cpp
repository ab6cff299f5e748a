// Multi-start target optimisation with Derringer–Suich desirability (desirability.hpp).
#include "calibrate/desirability.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "calibrate/box_descent.hpp"
#include "core/error.hpp"

namespace auger::calibrate {

namespace {

constexpr double kBoxLow = -1.0, kBoxHigh = 1.0;  // the design region in coded units
constexpr double kStepTol = 1e-12;                // stop when a projected step moves less than this

/// Squared distance of ŷ to the set where d = 1, and its gradient: smooth (C¹) and zero exactly
/// where the goal is met, so descent ends on the target surface when it is reachable and at the
/// closest reachable value when it is not.
double shortfall(const Analysis& a, const ResponseGoal& g, const Eigen::VectorXd& x,
                 Eigen::VectorXd* grad) {
  const double y = a.predict_coded(x);
  double r = 0;
  switch (g.goal) {
    case Goal::target:
      r = y - g.target;
      break;
    case Goal::maximize:
      r = std::min(0.0, y - g.upper);
      break;
    case Goal::minimize:
      r = std::max(0.0, y - g.lower);
      break;
  }
  if (grad) *grad = 2 * r * a.gradient_coded(x);
  return r * r;
}

Eigen::VectorXd descend(const Analysis& a, const ResponseGoal& g, const Eigen::VectorXd& x,
                        int max_iterations) {
  BoxDescentOptions o;
  o.max_iterations = max_iterations;
  o.initial_step = 1.0;
  o.max_backtracks = 60;
  o.step_tolerance = kStepTol;
  o.stop_at = 0.0;  // the shortfall is zero on the target surface
  return box_descent(
      [&](const Eigen::VectorXd& y, Eigen::VectorXd* grad) { return shortfall(a, g, y, grad); }, x,
      o);
}

double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace

ResponseGoal target_goal(const Analysis& a, double target) {
  ResponseGoal g;
  g.goal = Goal::target;
  g.target = target;
  g.lower = a.y.minCoeff();
  g.upper = a.y.maxCoeff();
  if (!(target > g.lower && target < g.upper))
    throw InputError(
        fmt::format("target {} = {}: expected a value inside the observed range {} .. {}",
                    a.response, target, g.lower, g.upper));
  return g;
}

double desirability(const ResponseGoal& g, double y) {
  switch (g.goal) {
    case Goal::target:
      if (y < g.lower || y > g.upper) return 0.0;
      if (y <= g.target) return std::pow((y - g.lower) / (g.target - g.lower), g.weight_low);
      return std::pow((g.upper - y) / (g.upper - g.target), g.weight_high);
    case Goal::maximize:
      if (y <= g.lower) return 0.0;
      if (y >= g.upper) return 1.0;
      return std::pow((y - g.lower) / (g.upper - g.lower), g.weight_low);
    case Goal::minimize:
      if (y >= g.upper) return 0.0;
      if (y <= g.lower) return 1.0;
      return std::pow((g.upper - y) / (g.upper - g.lower), g.weight_high);
  }
  return 0.0;
}

std::vector<TargetSolution> optimise_target(const Analysis& a, const ResponseGoal& goal,
                                            const TargetSearchOptions& opt) {
  if (a.kind == ModelKind::two_way)
    throw InputError(
        "target optimisation: the twoway model has categorical factors: expected a polynomial "
        "model");
  const auto k = static_cast<Eigen::Index>(a.factors.size());
  std::vector<Eigen::VectorXd> starts;
  for (Eigen::Index i = 0; i < a.x_coded.rows(); ++i)
    starts.push_back(project_to_box(a.x_coded.row(i).transpose()));
  std::mt19937_64 rng(opt.seed);
  for (int s = 0; s < opt.random_starts; ++s) {
    Eigen::VectorXd x(k);
    for (Eigen::Index j = 0; j < k; ++j) x(j) = kBoxLow + (kBoxHigh - kBoxLow) * uniform01(rng);
    starts.push_back(x);
  }
  std::vector<TargetSolution> ends;
  for (const auto& s : starts) {
    TargetSolution sol;
    sol.coded = descend(a, goal, s, opt.max_iterations);
    sol.predicted = a.predict_coded(sol.coded);
    sol.desirability = desirability(goal, sol.predicted);
    sol.actual.resize(k);
    for (Eigen::Index j = 0; j < k; ++j)
      sol.actual(j) = a.factors[static_cast<std::size_t>(j)].to_actual(sol.coded(j));
    ends.push_back(std::move(sol));
  }
  std::vector<TargetSolution> out;
  if (ends.empty()) return out;
  double best = 0;
  for (const auto& e : ends) best = std::max(best, e.desirability);
  // Near-equivalent solutions, nearest to the design centre first (the best-supported
  // predictions), merged when closer than the cluster radius.
  std::vector<TargetSolution> near;
  for (auto& e : ends)
    if (e.desirability >= best - opt.tolerance) near.push_back(std::move(e));
  std::stable_sort(near.begin(), near.end(), [](const TargetSolution& p, const TargetSolution& q) {
    return p.coded.norm() < q.coded.norm();
  });
  for (auto& e : near) {
    const bool distinct = std::none_of(out.begin(), out.end(), [&](const TargetSolution& o) {
      return (o.coded - e.coded).norm() < opt.cluster_radius_coded;
    });
    if (distinct) out.push_back(std::move(e));
    if (static_cast<int>(out.size()) >= opt.max_solutions) break;
  }
  return out;
}

}  // namespace auger::calibrate
