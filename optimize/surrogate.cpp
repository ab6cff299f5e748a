#include "optimize/surrogate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/least_squares_fit.hpp"

namespace auger::optimize {

Surrogate::~Surrogate() = default;

void Surrogate::set_loo(Eigen::VectorXd residuals) {
  loo_residuals_ = std::move(residuals);
  loo_rmse_ =
      loo_residuals_.size() > 0
          ? std::sqrt(loo_residuals_.squaredNorm() / static_cast<double>(loo_residuals_.size()))
          : std::numeric_limits<double>::infinity();
  if (!std::isfinite(loo_rmse_)) loo_rmse_ = std::numeric_limits<double>::infinity();
}

// ---------------------------------------------------------------- quadratic response surface

int QuadraticSurface::terms(Basis basis, int d) {
  switch (basis) {
    case Basis::linear:
      return d + 1;
    case Basis::separable:
      return 2 * d + 1;
    case Basis::full:
      return (d + 1) * (d + 2) / 2;
  }
  return 0;
}

Eigen::RowVectorXd QuadraticSurface::features(const Eigen::VectorXd& z) const {
  Eigen::RowVectorXd f(terms(basis_, d_));
  int k = 0;
  f(k++) = 1.0;
  for (int i = 0; i < d_; ++i) f(k++) = z(i);
  if (basis_ == Basis::separable)
    for (int i = 0; i < d_; ++i) f(k++) = z(i) * z(i);
  if (basis_ == Basis::full)
    for (int i = 0; i < d_; ++i)
      for (int j = i; j < d_; ++j) f(k++) = z(i) * z(j);
  return f;
}

QuadraticSurface::QuadraticSurface(const Eigen::MatrixXd& u, const Eigen::VectorXd& y)
    : d_(static_cast<int>(u.cols())) {
  const auto n = static_cast<int>(u.rows());
  // Two residual degrees of freedom at least, so the fit is not an interpolation.
  constexpr int kResidualDof = 2;
  if (n >= terms(Basis::full, d_) + kResidualDof)
    basis_ = Basis::full;
  else if (n >= terms(Basis::separable, d_) + kResidualDof)
    basis_ = Basis::separable;
  else if (n >= terms(Basis::linear, d_) + kResidualDof)
    basis_ = Basis::linear;
  else
    throw std::invalid_argument(
        fmt::format("quadratic surface: {} points are too few for {} variables", n, d_));
  const int p = terms(basis_, d_);
  Eigen::MatrixXd x(n, p);
  for (int i = 0; i < n; ++i) x.row(i) = features((2.0 * u.row(i).transpose()).array() - 1.0);
  // Coefficients and leave-one-out residuals of the shared fit (core/least_squares_fit.hpp).
  constexpr double kRankTolerance = 1e-10, kLeverageOneTolerance = 1e-10;
  const LeastSquaresFit fit = fit_least_squares(x, y, kRankTolerance);
  beta_ = fit.coefficients;
  const Eigen::VectorXd loo = fit.loo_residuals(kLeverageOneTolerance);
  set_loo(loo);
}

double QuadraticSurface::predict(const Eigen::VectorXd& u) const {
  const Eigen::VectorXd z = (2.0 * u).array() - 1.0;
  return features(z).dot(beta_);
}

Eigen::VectorXd QuadraticSurface::gradient(const Eigen::VectorXd& u) const {
  const Eigen::VectorXd z = (2.0 * u).array() - 1.0;
  Eigen::VectorXd gz = Eigen::VectorXd::Zero(d_);
  int k = 1;
  for (int i = 0; i < d_; ++i) gz(i) += beta_(k++);
  if (basis_ == Basis::separable)
    for (int i = 0; i < d_; ++i) gz(i) += 2.0 * beta_(k++) * z(i);
  if (basis_ == Basis::full)
    for (int i = 0; i < d_; ++i)
      for (int j = i; j < d_; ++j) {
        const double b = beta_(k++);
        if (i == j) {
          gz(i) += 2.0 * b * z(i);
        } else {
          gz(i) += b * z(j);
          gz(j) += b * z(i);
        }
      }
  return 2.0 * gz;  // dz/du = 2
}

// ---------------------------------------------------------------- Gaussian process

namespace {
const double kSqrt5 = std::sqrt(5.0);
constexpr double kMinLengthScale = 0.02, kMaxLengthScale = 20.0;  // scaled units
constexpr double kMinNugget = 1e-10, kMaxNugget = 1.0;            // relative to signal variance

double scaled_distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                       const Eigen::VectorXd& l) {
  return ((a - b).array() / l.array()).matrix().norm();
}
}  // namespace

double matern52(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                const Eigen::VectorXd& length_scales) {
  // k(r) = (1 + sqrt5 r + 5 r^2 / 3) exp(-sqrt5 r)   (Rasmussen & Williams eq. 4.17, nu = 5/2)
  const double r = scaled_distance(a, b, length_scales);
  return (1.0 + kSqrt5 * r + 5.0 * r * r / 3.0) * std::exp(-kSqrt5 * r);
}

namespace {
/// The correlation matrix K of the points (rows of u): Matérn 5/2, with the nugget on the diagonal.
Eigen::MatrixXd correlation_matrix(const Eigen::MatrixXd& u, const GpHyperparameters& h) {
  const auto n = u.rows();
  Eigen::MatrixXd k(n, n);
  for (Eigen::Index a = 0; a < n; ++a) {
    k(a, a) = 1.0 + h.nugget;
    for (Eigen::Index b = a + 1; b < n; ++b)
      k(a, b) = k(b, a) = matern52(u.row(a).transpose(), u.row(b).transpose(), h.length_scales);
  }
  return k;
}
}  // namespace

GaussianProcess::GaussianProcess(const Eigen::MatrixXd& u, const Eigen::VectorXd& y,
                                 const GpHyperparameters& h)
    : u_(u) {
  if (u.rows() < 3) throw std::invalid_argument("gaussian process: need at least 3 points");
  y_mean_ = y.mean();
  y_std_ = std::sqrt((y.array() - y_mean_).square().sum() / static_cast<double>(y.size()));
  if (!(y_std_ > 0.0)) y_std_ = 1.0;  // a constant output: any scale will do
  ys_ = (y.array() - y_mean_) / y_std_;
  factor(h);
}

GaussianProcess::GaussianProcess(const Eigen::MatrixXd& u, const Eigen::VectorXd& y)
    : GaussianProcess(u, y, GpHyperparameters{Eigen::VectorXd::Constant(u.cols(), 0.3), 1e-6}) {
  const auto d = static_cast<int>(u.cols());
  // Grid over a common length scale and the nugget.
  const std::vector<double> lengths{0.05, 0.08, 0.12, 0.18, 0.27, 0.4,
                                    0.6,  0.9,  1.35, 2.0,  3.0,  5.0};
  const std::vector<double> nuggets{1e-8, 1e-6, 1e-4, 1e-3, 1e-2, 3e-2, 0.1, 0.3};
  GpHyperparameters best = hyper_;
  double best_ll = -std::numeric_limits<double>::infinity();
  for (double l : lengths)
    for (double g : nuggets) {
      const GpHyperparameters h{Eigen::VectorXd::Constant(d, l), g};
      const double ll = log_likelihood(h);
      if (ll > best_ll) {
        best_ll = ll;
        best = h;
      }
    }
  // Coordinate search in log space, one length scale at a time, then the nugget; steps shrink.
  for (double step : {2.0, std::sqrt(2.0), std::pow(2.0, 0.25), std::pow(2.0, 0.125)}) {
    bool improved = true;
    for (int pass = 0; pass < 4 && improved; ++pass) {
      improved = false;
      for (int k = 0; k <= d; ++k)
        for (double f : {step, 1.0 / step}) {
          GpHyperparameters h = best;
          if (k < d)
            h.length_scales(k) =
                std::clamp(h.length_scales(k) * f, kMinLengthScale, kMaxLengthScale);
          else
            h.nugget = std::clamp(h.nugget * f * f, kMinNugget, kMaxNugget);
          const double ll = log_likelihood(h);
          if (ll > best_ll + 1e-9) {
            best_ll = ll;
            best = h;
            improved = true;
          }
        }
    }
  }
  factor(best);
}

double GaussianProcess::log_likelihood(const GpHyperparameters& h) const {
  const auto n = u_.rows();
  const Eigen::MatrixXd k = correlation_matrix(u_, h);
  Eigen::LLT<Eigen::MatrixXd> llt(k);
  if (llt.info() != Eigen::Success) return -std::numeric_limits<double>::infinity();
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(n);
  const Eigen::VectorXd kinv1 = llt.solve(ones), kinvy = llt.solve(ys_);
  const double mu = ones.dot(kinvy) / ones.dot(kinv1);
  const Eigen::VectorXd r = ys_.array() - mu;
  const double sigma2 = r.dot(llt.solve(r)) / static_cast<double>(n);
  if (!(sigma2 > 0.0)) return -std::numeric_limits<double>::infinity();
  const double log_det = 2.0 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
  // Concentrated log likelihood, constants dropped: -n/2 log sigma^2 - 1/2 log|K|.
  return -0.5 * static_cast<double>(n) * std::log(sigma2) - 0.5 * log_det;
}

void GaussianProcess::factor(const GpHyperparameters& h) {
  hyper_ = h;
  const auto n = u_.rows();
  const Eigen::MatrixXd k = correlation_matrix(u_, h);
  Eigen::LLT<Eigen::MatrixXd> llt(k);
  if (llt.info() != Eigen::Success)
    throw std::runtime_error("gaussian process: covariance matrix is not positive definite");
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(n);
  mu_ = ones.dot(llt.solve(ys_)) / ones.dot(llt.solve(ones));
  alpha_ = llt.solve((ys_.array() - mu_).matrix());
  log_likelihood_ = log_likelihood(h);
  const Eigen::MatrixXd kinv = llt.solve(Eigen::MatrixXd::Identity(n, n));
  set_loo(y_std_ * (alpha_.array() / kinv.diagonal().array()).matrix());
}

double GaussianProcess::predict(const Eigen::VectorXd& u) const {
  double s = mu_;
  for (Eigen::Index a = 0; a < u_.rows(); ++a)
    s += alpha_(a) * matern52(u, u_.row(a).transpose(), hyper_.length_scales);
  return y_mean_ + y_std_ * s;
}

Eigen::VectorXd GaussianProcess::gradient(const Eigen::VectorXd& u) const {
  // dk/du_k = -(5/3) (1 + sqrt5 r) exp(-sqrt5 r) (u_k - u'_k) / l_k^2: smooth at r = 0.
  const Eigen::ArrayXd inv_l2 = hyper_.length_scales.array().square().inverse();
  Eigen::VectorXd g = Eigen::VectorXd::Zero(u.size());
  for (Eigen::Index a = 0; a < u_.rows(); ++a) {
    const Eigen::VectorXd diff = u - u_.row(a).transpose();
    const double r = scaled_distance(u, u_.row(a).transpose(), hyper_.length_scales);
    const double c = -(5.0 / 3.0) * (1.0 + kSqrt5 * r) * std::exp(-kSqrt5 * r);
    g += alpha_(a) * c * (diff.array() * inv_l2).matrix();
  }
  return y_std_ * g;
}

// ---------------------------------------------------------------- choice by cross-validation

SurrogateKind surrogate_kind_from_string(const std::string& s) {
  if (s == "auto") return SurrogateKind::automatic;
  if (s == "quadratic") return SurrogateKind::quadratic;
  if (s == "gp") return SurrogateKind::gp;
  throw std::invalid_argument("surrogate kind \"" + s + "\": expected auto, quadratic or gp");
}

SurrogateFit fit_surrogate(const Eigen::MatrixXd& u, const Eigen::VectorXd& y, SurrogateKind kind) {
  SurrogateFit fit;
  std::shared_ptr<const Surrogate> quad, gp;
  const int d = static_cast<int>(u.cols());
  if (kind != SurrogateKind::gp &&
      u.rows() >= QuadraticSurface::terms(QuadraticSurface::Basis::linear, d) + 2) {
    quad = std::make_shared<QuadraticSurface>(u, y);
    fit.loo_rmse_quadratic = quad->loo_rmse();
  }
  if (kind != SurrogateKind::quadratic && u.rows() >= 3) {
    gp = std::make_shared<GaussianProcess>(u, y);
    fit.loo_rmse_gp = gp->loo_rmse();
  }
  if (quad && (!gp || quad->loo_rmse() <= gp->loo_rmse()))
    fit.model = quad;
  else if (gp)
    fit.model = gp;
  else
    throw std::invalid_argument(
        fmt::format("surrogate: {} points are too few for {} variables", u.rows(), d));
  fit.chosen = fit.model->kind();
  return fit;
}

}  // namespace auger::optimize
