#pragma once
// Surrogate models of one scalar output over scaled coordinates u in [0,1]^d, with analytic
// gradients (Ipopt needs them), and their leave-one-out cross-validation error.
//
// - QuadraticSurface: least-squares response surface in centred coordinates z = 2u - 1. It uses
//   the richest of full quadratic (1, z_i, z_i z_j), separable quadratic (1, z_i, z_i^2) and
//   linear (1, z_i) that leaves at least two residual degrees of freedom. Leave-one-out
//   residuals by the PRESS identity e_i / (1 - h_ii) (Myers & Montgomery, Response Surface
//   Methodology, sec. 2.7), exact for least squares.
// - GaussianProcess: ordinary kriging with a Matérn 5/2 kernel with one length scale per
//   variable (ARD) and a nugget for noise; constant mean and signal variance profiled out of the
//   likelihood (Rasmussen & Williams 2006, eq. 2.30; Forrester, Sóbester & Keane 2008, sec. 2.4);
//   hyperparameters by maximum concentrated marginal likelihood: a grid over a common length
//   scale and the nugget, then coordinate search per variable. Leave-one-out residuals by the
//   closed form [K^-1 (y - mu)]_i / [K^-1]_ii (Rasmussen & Williams eq. 5.12) at the fitted
//   hyperparameters.
#include <Eigen/Dense>
#include <memory>
#include <string>

namespace auger::optimize {

class Surrogate {
 public:
  virtual ~Surrogate();
  virtual double predict(const Eigen::VectorXd& u) const = 0;
  /// d predict / d u.
  virtual Eigen::VectorXd gradient(const Eigen::VectorXd& u) const = 0;
  virtual std::string kind() const = 0;
  /// Root mean square of the leave-one-out residuals, in the output's units.
  double loo_rmse() const { return loo_rmse_; }
  const Eigen::VectorXd& loo_residuals() const { return loo_residuals_; }

 protected:
  void set_loo(Eigen::VectorXd residuals);

 private:
  Eigen::VectorXd loo_residuals_;
  double loo_rmse_ = 0.0;
};

class QuadraticSurface final : public Surrogate {
 public:
  enum class Basis { linear, separable, full };
  /// Rows of `u` are points; needs at least d + 3 points (linear with two residual dof).
  QuadraticSurface(const Eigen::MatrixXd& u, const Eigen::VectorXd& y);
  double predict(const Eigen::VectorXd& u) const override;
  Eigen::VectorXd gradient(const Eigen::VectorXd& u) const override;
  std::string kind() const override { return "quadratic"; }
  Basis basis() const { return basis_; }
  /// Coefficients in the order of the basis (constant, linear, then squares / products).
  const Eigen::VectorXd& coefficients() const { return beta_; }
  /// Number of basis terms for d variables.
  static int terms(Basis basis, int d);

 private:
  Eigen::RowVectorXd features(const Eigen::VectorXd& z) const;
  int d_;
  Basis basis_;
  Eigen::VectorXd beta_;
};

struct GpHyperparameters {
  Eigen::VectorXd length_scales;  // scaled units, one per variable
  double nugget = 1e-6;           // noise variance / signal variance
};

class GaussianProcess final : public Surrogate {
 public:
  /// Fit by maximum likelihood. Needs at least 3 points.
  GaussianProcess(const Eigen::MatrixXd& u, const Eigen::VectorXd& y);
  /// Fixed hyperparameters (tests).
  GaussianProcess(const Eigen::MatrixXd& u, const Eigen::VectorXd& y, const GpHyperparameters& h);
  double predict(const Eigen::VectorXd& u) const override;
  Eigen::VectorXd gradient(const Eigen::VectorXd& u) const override;
  std::string kind() const override { return "gp"; }
  const GpHyperparameters& hyperparameters() const { return hyper_; }
  /// The concentrated log marginal likelihood at the fitted hyperparameters (standardised y).
  double log_likelihood() const { return log_likelihood_; }
  /// Same, at any hyperparameters (for tests and the search); -inf when K is not positive definite.
  double log_likelihood(const GpHyperparameters& h) const;

 private:
  void factor(const GpHyperparameters& h);
  Eigen::MatrixXd u_;
  Eigen::VectorXd ys_;  // standardised outputs
  double y_mean_ = 0.0, y_std_ = 1.0;
  GpHyperparameters hyper_;
  double mu_ = 0.0;        // constant mean (standardised units)
  Eigen::VectorXd alpha_;  // K^-1 (ys - mu)
  double log_likelihood_ = 0.0;
};

/// Matérn 5/2 correlation of two points with ARD length scales (1 at zero distance).
double matern52(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                const Eigen::VectorXd& length_scales);

enum class SurrogateKind { automatic, quadratic, gp };
SurrogateKind surrogate_kind_from_string(const std::string& s);  // "auto", "quadratic", "gp"

struct SurrogateFit {
  std::shared_ptr<const Surrogate> model;
  double loo_rmse_quadratic = -1.0;  // -1: not fitted (too few points or not asked for)
  double loo_rmse_gp = -1.0;
  std::string chosen;
};

/// Fit the model(s) `kind` asks for and keep the one with the smaller leave-one-out error.
SurrogateFit fit_surrogate(const Eigen::MatrixXd& u, const Eigen::VectorXd& y, SurrogateKind kind);

}  // namespace auger::optimize
