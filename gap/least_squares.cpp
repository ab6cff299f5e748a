#include "gap/least_squares.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>

namespace auger::gap {

namespace {

double half_sum_sq(const std::vector<double>& r) {
  double s = 0.0;
  for (double v : r) s += v * v;
  return 0.5 * s;
}

struct Scaled {
  const ResidualFunction& r;
  const std::vector<double>& lo;
  const std::vector<double>& hi;
  int evaluations = 0;
  std::vector<double> to_x(const Eigen::VectorXd& u) const {
    std::vector<double> x(lo.size());
    for (std::size_t i = 0; i < x.size(); ++i)
      x[i] = lo[i] + std::clamp(u[Eigen::Index(i)], 0.0, 1.0) * (hi[i] - lo[i]);
    return x;
  }
  std::vector<double> eval(const Eigen::VectorXd& u) {
    ++evaluations;
    return r(to_x(u));
  }
};

/// One Levenberg-Marquardt run from u0 (scaled coordinates).
BoundedFit levenberg_marquardt(Scaled& f, Eigen::VectorXd u, const LeastSquaresOptions& o) {
  const Eigen::Index p = u.size();
  std::vector<double> r = f.eval(u);
  double cost = half_sum_sq(r);
  double lambda = 1e-2;
  int it = 0;
  for (; it < o.max_iterations && cost > 0.0; ++it) {
    const Eigen::Index m = static_cast<Eigen::Index>(r.size());
    Eigen::Map<const Eigen::VectorXd> rv(r.data(), m);
    Eigen::MatrixXd J(m, p);
    for (Eigen::Index j = 0; j < p; ++j) {
      // Step inward at an upper bound so the difference stays feasible.
      const double h = u[j] + o.fd_step <= 1.0 ? o.fd_step : -o.fd_step;
      Eigen::VectorXd up = u;
      up[j] += h;
      const std::vector<double> rj = f.eval(up);
      for (Eigen::Index i = 0; i < m; ++i) J(i, j) = (rj[std::size_t(i)] - r[std::size_t(i)]) / h;
    }
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * rv;
    bool improved = false;
    for (int tries = 0; tries < 12; ++tries) {
      Eigen::MatrixXd A = JtJ;
      for (Eigen::Index j = 0; j < p; ++j) A(j, j) += lambda * std::max(JtJ(j, j), 1e-12);
      const Eigen::VectorXd step = A.ldlt().solve(-g);
      Eigen::VectorXd trial = (u + step).cwiseMax(0.0).cwiseMin(1.0);  // projection on the box
      if ((trial - u).norm() < 1e-12) {
        lambda *= 10.0;
        continue;
      }
      std::vector<double> rt = f.eval(trial);
      const double ct = half_sum_sq(rt);
      if (ct < cost) {
        const double rel = (cost - ct) / std::max(cost, 1e-300);
        u = trial;
        r = std::move(rt);
        cost = ct;
        lambda = std::max(lambda / 3.0, 1e-9);
        improved = true;
        if (rel < o.tolerance) it = o.max_iterations;  // converged
        break;
      }
      lambda *= 4.0;
    }
    if (!improved) break;
  }
  BoundedFit fit;
  fit.x = f.to_x(u);
  fit.cost = cost;
  fit.iterations = it;
  return fit;
}

}  // namespace

BoundedFit bounded_least_squares(const ResidualFunction& r, const std::vector<double>& lower,
                                 const std::vector<double>& upper, const std::vector<double>& start,
                                 const LeastSquaresOptions& options) {
  Scaled f{r, lower, upper};
  const Eigen::Index p = static_cast<Eigen::Index>(lower.size());
  if (p == 0) {
    BoundedFit fit;
    fit.cost = half_sum_sq(r({}));
    fit.evaluations = 1;
    return fit;
  }
  // Starting grid: cell centres of a g^p grid on the unit box.
  std::vector<std::pair<double, Eigen::VectorXd>> candidates;
  const int g = std::max(options.grid_points_per_axis, 1);
  const bool has_start = start.size() == lower.size();
  Eigen::VectorXd u_start = Eigen::VectorXd::Constant(p, 0.5);
  if (has_start)
    for (Eigen::Index j = 0; j < p; ++j) {
      const double w = upper[std::size_t(j)] - lower[std::size_t(j)];
      u_start[j] =
          w > 0.0 ? std::clamp((start[std::size_t(j)] - lower[std::size_t(j)]) / w, 0.0, 1.0) : 0.0;
    }
  const Eigen::Index gridded =
      options.grid_dims < 0 || !has_start ? p : std::min<Eigen::Index>(options.grid_dims, p);
  std::size_t total = 1;
  for (Eigen::Index j = 0; j < gridded; ++j) total *= static_cast<std::size_t>(g);
  for (std::size_t k = 0; k < total; ++k) {
    Eigen::VectorXd u = u_start;
    std::size_t rest = k;
    for (Eigen::Index j = 0; j < gridded; ++j) {
      u[j] = (static_cast<double>(rest % static_cast<std::size_t>(g)) + 0.5) / g;
      rest /= static_cast<std::size_t>(g);
    }
    candidates.emplace_back(half_sum_sq(f.eval(u)), u);
  }
  if (has_start) candidates.emplace_back(half_sum_sq(f.eval(u_start)), u_start);
  std::sort(candidates.begin(), candidates.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  BoundedFit best;
  best.cost = INFINITY;
  const std::size_t n_starts = std::min<std::size_t>(
      candidates.size(), static_cast<std::size_t>(std::max(options.starts, 1)));
  int iterations = 0;
  for (std::size_t s = 0; s < n_starts; ++s) {
    BoundedFit fit = levenberg_marquardt(f, candidates[s].second, options);
    iterations += fit.iterations;
    if (fit.cost < best.cost) best = std::move(fit);
  }
  best.iterations = iterations;
  best.evaluations = f.evaluations;
  return best;
}

}  // namespace auger::gap
