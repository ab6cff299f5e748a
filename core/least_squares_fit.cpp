#include "core/least_squares_fit.hpp"

#include <Eigen/SVD>
#include <limits>

namespace auger {

LeastSquaresFit fit_least_squares(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                                  double rank_tolerance) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(x, Eigen::ComputeThinU | Eigen::ComputeThinV);
  svd.setThreshold(rank_tolerance);
  LeastSquaresFit f;
  f.coefficients = svd.solve(y);
  f.rank = svd.rank();
  f.leverage = svd.matrixU().leftCols(f.rank).rowwise().squaredNorm();
  f.fitted = x * f.coefficients;
  f.residuals = y - f.fitted;
  return f;
}

Eigen::VectorXd LeastSquaresFit::loo_residuals(double tolerance) const {
  Eigen::VectorXd loo(residuals.size());
  for (Eigen::Index i = 0; i < residuals.size(); ++i) {
    const double one_minus_h = 1.0 - leverage(i);
    loo(i) = one_minus_h > tolerance ? residuals(i) / one_minus_h
                                     : std::numeric_limits<double>::infinity();
  }
  return loo;
}

std::optional<double> LeastSquaresFit::press(double tolerance) const {
  const Eigen::VectorXd loo = loo_residuals(tolerance);
  if (!loo.allFinite()) return std::nullopt;
  return loo.squaredNorm();
}

}  // namespace auger
