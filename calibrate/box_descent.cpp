#include "calibrate/box_descent.hpp"

namespace auger::calibrate {

namespace {
constexpr double kBoxLow = -1.0, kBoxHigh = 1.0;  // the design region in coded units
}

Eigen::VectorXd project_to_box(Eigen::VectorXd x) { return x.cwiseMax(kBoxLow).cwiseMin(kBoxHigh); }

Eigen::VectorXd box_descent(const BoxObjective& f, Eigen::VectorXd start,
                            const BoxDescentOptions& opt) {
  Eigen::VectorXd x = project_to_box(std::move(start));
  Eigen::VectorXd grad;
  double fx = f(x, &grad);
  double step = opt.initial_step;
  for (int it = 0; it < opt.max_iterations && fx > opt.stop_at; ++it) {
    if (grad.norm() < opt.gradient_tolerance) break;
    bool moved = false;
    for (int back = 0; back < opt.max_backtracks; ++back) {
      const Eigen::VectorXd trial = project_to_box(x - step * grad);
      const double ft = f(trial, nullptr);
      if (ft <= fx - opt.armijo * grad.dot(x - trial)) {
        moved = (trial - x).norm() > opt.step_tolerance;
        x = trial;
        fx = ft;
        f(x, &grad);
        step *= 2;  // try a longer step next time
        break;
      }
      step *= 0.5;
    }
    if (!moved) break;
  }
  return x;
}

}  // namespace auger::calibrate
