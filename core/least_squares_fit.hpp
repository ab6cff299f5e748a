#pragma once
// The project's one linear least-squares fit with its leave-one-out residuals, shared by the
// calibration's response surfaces (calibrate/regression.cpp: ANOVA, PRESS, predicted R²) and
// the design study's quadratic surrogate (optimize/surrogate.cpp).
//
// y ≈ X b by the SVD of X (Eigen::JacobiSVD, singular values below `rank_tolerance` times the
// largest treated as zero, so a rank-deficient X gives the minimum-norm solution). The hat
// matrix H = X (XᵀX)⁺ Xᵀ has the diagonal h_ii = Σ_k U_ik² over the kept singular vectors, and
// the leave-one-out residual of run i is e_i / (1 − h_ii) exactly (the PRESS identity; Myers &
// Montgomery, Response Surface Methodology, sec. 2.7). PRESS = Σ (e_i / (1 − h_ii))².
#include <Eigen/Core>
#include <optional>

namespace auger {

struct LeastSquaresFit {
  Eigen::VectorXd coefficients;  // b
  Eigen::VectorXd fitted;        // X b
  Eigen::VectorXd residuals;     // y − X b
  Eigen::VectorXd leverage;      // h_ii
  Eigen::Index rank = 0;

  /// e_i / (1 − h_ii); +infinity where 1 − h_ii ≤ tolerance (a run the fit passes through).
  Eigen::VectorXd loo_residuals(double tolerance) const;
  /// Σ of the squared leave-one-out residuals; none when some 1 − h_ii ≤ tolerance.
  std::optional<double> press(double tolerance) const;
};

LeastSquaresFit fit_least_squares(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                                  double rank_tolerance = 1e-10);

}  // namespace auger
