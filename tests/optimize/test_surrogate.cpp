// Surrogates: exactness, analytic gradients against finite differences, leave-one-out
// identities against brute-force refits, and the choice by cross-validation.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "optimize/latin_hypercube.hpp"
#include "optimize/surrogate.hpp"

namespace {
using namespace auger::optimize;

double quadratic_truth(const Eigen::VectorXd& u) {
  return 3.0 + 2.0 * u(0) - 1.5 * u(1) + 4.0 * u(0) * u(0) + 1.2 * u(0) * u(1) + 0.7 * u(1) * u(1);
}
double wavy_truth(const Eigen::VectorXd& u) {
  return std::sin(7.0 * u(0)) * std::cos(5.0 * u(1)) + u(0);
}

Eigen::VectorXd sample(const Eigen::MatrixXd& u, double (*f)(const Eigen::VectorXd&), double noise,
                       unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, noise);
  Eigen::VectorXd y(u.rows());
  for (Eigen::Index i = 0; i < u.rows(); ++i)
    y(i) = f(u.row(i).transpose()) + (noise > 0 ? n(rng) : 0.0);
  return y;
}

Eigen::VectorXd finite_difference(const Surrogate& s, const Eigen::VectorXd& u) {
  constexpr double h = 1e-6;
  Eigen::VectorXd g(u.size());
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    Eigen::VectorXd a = u, b = u;
    a(i) += h;
    b(i) -= h;
    g(i) = (s.predict(a) - s.predict(b)) / (2 * h);
  }
  return g;
}

TEST(QuadraticSurface, ReproducesAQuadraticExactly) {
  const Eigen::MatrixXd u = latin_hypercube(12, 2, 3);
  const QuadraticSurface q(u, sample(u, quadratic_truth, 0.0, 1));
  EXPECT_EQ(q.basis(), QuadraticSurface::Basis::full);
  const Eigen::Vector2d p(0.37, 0.81);
  EXPECT_NEAR(q.predict(p), quadratic_truth(p), 1e-10);
  EXPECT_LT(q.loo_rmse(), 1e-9);
  // d/du0 = 2 + 8 u0 + 1.2 u1, d/du1 = -1.5 + 1.2 u0 + 1.4 u1
  const Eigen::VectorXd g = q.gradient(p);
  EXPECT_NEAR(g(0), 2.0 + 8.0 * 0.37 + 1.2 * 0.81, 1e-9);
  EXPECT_NEAR(g(1), -1.5 + 1.2 * 0.37 + 1.4 * 0.81, 1e-9);
}

TEST(QuadraticSurface, PressResidualsEqualBruteForceLeaveOneOut) {
  const Eigen::MatrixXd u = latin_hypercube(10, 2, 4);
  const Eigen::VectorXd y = sample(u, wavy_truth, 0.0, 1);
  const QuadraticSurface q(u, y);
  for (Eigen::Index k = 0; k < u.rows(); ++k) {
    Eigen::MatrixXd uk(u.rows() - 1, 2);
    Eigen::VectorXd yk(u.rows() - 1);
    for (Eigen::Index i = 0, r = 0; i < u.rows(); ++i)
      if (i != k) {
        uk.row(r) = u.row(i);
        yk(r++) = y(i);
      }
    const QuadraticSurface qk(uk, yk);
    ASSERT_EQ(qk.basis(), q.basis());
    EXPECT_NEAR(q.loo_residuals()(k), y(k) - qk.predict(u.row(k).transpose()), 1e-9);
  }
}

TEST(QuadraticSurface, FallsBackToSmallerBasesWithFewPoints) {
  const Eigen::MatrixXd u = latin_hypercube(9, 3, 5);  // full quadratic in 3-D needs 10 + 2
  const QuadraticSurface q(u, Eigen::VectorXd::LinSpaced(9, 0.0, 1.0));
  EXPECT_EQ(q.basis(), QuadraticSurface::Basis::separable);
  const Eigen::MatrixXd few = latin_hypercube(6, 3, 5);
  EXPECT_EQ(QuadraticSurface(few, Eigen::VectorXd::LinSpaced(6, 0.0, 1.0)).basis(),
            QuadraticSurface::Basis::linear);
  EXPECT_THROW(QuadraticSurface(latin_hypercube(5, 3, 5), Eigen::VectorXd::Zero(5)),
               std::invalid_argument);
}

TEST(QuadraticSurface, GradientMatchesFiniteDifferencesIn4D) {
  const Eigen::MatrixXd u = latin_hypercube(30, 4, 6);
  Eigen::VectorXd y(30);
  for (int i = 0; i < 30; ++i)
    y(i) = std::exp(u(i, 0) - u(i, 2)) + u(i, 1) * u(i, 3) + std::sin(3 * u(i, 1));
  const QuadraticSurface q(u, y);
  const Eigen::Vector4d p(0.2, 0.7, 0.45, 0.9);
  EXPECT_LT((q.gradient(p) - finite_difference(q, p)).norm(), 1e-6);
}

TEST(Matern52, ClosedFormValues) {
  const Eigen::VectorXd l = Eigen::VectorXd::Constant(1, 0.5);
  EXPECT_DOUBLE_EQ(
      matern52(Eigen::VectorXd::Constant(1, 0.2), Eigen::VectorXd::Constant(1, 0.2), l), 1.0);
  // r = 1: (1 + sqrt5 + 5/3) exp(-sqrt5) = 0.5239941088...
  EXPECT_NEAR(matern52(Eigen::VectorXd::Constant(1, 0.0), Eigen::VectorXd::Constant(1, 0.5), l),
              (1.0 + std::sqrt(5.0) + 5.0 / 3.0) * std::exp(-std::sqrt(5.0)), 1e-15);
}

TEST(GaussianProcess, GradientMatchesFiniteDifferences) {
  const Eigen::MatrixXd u = latin_hypercube(20, 3, 7);
  Eigen::VectorXd y(20);
  for (int i = 0; i < 20; ++i) y(i) = std::sin(4 * u(i, 0)) + u(i, 1) * u(i, 1) - 0.5 * u(i, 2);
  const GaussianProcess gp(u, y);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.3, 0.6, 0.1), Eigen::Vector3d(0.9, 0.05, 0.5)})
    EXPECT_LT((gp.gradient(p) - finite_difference(gp, p)).norm(),
              1e-5 * (1.0 + gp.gradient(p).norm()));
  // At a training point too (r = 0 there: the kernel's derivative must stay finite).
  const Eigen::VectorXd p0 = u.row(4).transpose();
  EXPECT_LT((gp.gradient(p0) - finite_difference(gp, p0)).norm(),
            1e-5 * (1.0 + gp.gradient(p0).norm()));
}

double smooth_truth(const Eigen::VectorXd& u) { return std::sin(2.0 * u(0)) + u(1) * u(1); }

TEST(GaussianProcess, InterpolatesNoiseFreeDataAndSmoothsNoisyData) {
  const Eigen::MatrixXd u = latin_hypercube(25, 2, 8);
  const GaussianProcess exact(u, sample(u, wavy_truth, 0.0, 1));
  EXPECT_LT(exact.hyperparameters().nugget, 1e-3);
  for (Eigen::Index i = 0; i < u.rows(); ++i)
    EXPECT_NEAR(exact.predict(u.row(i).transpose()), wavy_truth(u.row(i).transpose()), 2e-3);
  // A smooth function with noise sigma = 0.05: the fitted nugget (noise variance over the
  // fitted signal variance, which long length scales make large) must come out far above the
  // noise-free fit's, and the model must be closer to the truth than the noisy data are.
  const Eigen::MatrixXd v = latin_hypercube(30, 2, 9);
  const Eigen::VectorXd y = sample(v, smooth_truth, 0.05, 2);
  const GaussianProcess noisy(v, y);
  EXPECT_GT(noisy.hyperparameters().nugget, 1e-4);
  double model_err = 0.0, data_err = 0.0;
  for (Eigen::Index i = 0; i < v.rows(); ++i) {
    const double t = smooth_truth(v.row(i).transpose());
    model_err += std::pow(noisy.predict(v.row(i).transpose()) - t, 2);
    data_err += std::pow(y(i) - t, 2);
  }
  EXPECT_LT(model_err, 0.6 * data_err);
}

TEST(GaussianProcess, LeaveOneOutClosedFormEqualsRefitWithFixedHyperparameters) {
  const Eigen::MatrixXd u = latin_hypercube(12, 2, 9);
  const Eigen::VectorXd y = sample(u, wavy_truth, 0.02, 3);
  const GaussianProcess gp(u, y);
  // The closed form holds for fixed hyperparameters and a fixed mean; refit without point k
  // and compare with y_k - prediction, using the same hyperparameters. The constant mean is
  // re-estimated by the refit, so agreement is to a small tolerance, not to rounding.
  double max_diff = 0.0, scale = 0.0;
  for (Eigen::Index k = 0; k < u.rows(); ++k) {
    Eigen::MatrixXd uk(u.rows() - 1, 2);
    Eigen::VectorXd yk(u.rows() - 1);
    for (Eigen::Index i = 0, r = 0; i < u.rows(); ++i)
      if (i != k) {
        uk.row(r) = u.row(i);
        yk(r++) = y(i);
      }
    const GaussianProcess gk(uk, yk, gp.hyperparameters());
    const double brute = y(k) - gk.predict(u.row(k).transpose());
    max_diff = std::max(max_diff, std::abs(brute - gp.loo_residuals()(k)));
    scale = std::max(scale, std::abs(brute));
  }
  EXPECT_LT(max_diff, 0.25 * scale);
}

TEST(GaussianProcess, MaximumLikelihoodBeatsItsNeighbours) {
  const Eigen::MatrixXd u = latin_hypercube(20, 2, 10);
  const GaussianProcess gp(u, sample(u, wavy_truth, 0.01, 4));
  const double best = gp.log_likelihood();
  for (int k = 0; k < 2; ++k)
    for (double f : {0.7, 1.4}) {
      GpHyperparameters h = gp.hyperparameters();
      h.length_scales(k) *= f;
      if (h.length_scales(k) > 20.0)
        continue;  // beyond the search's upper bound (a flat direction)
      EXPECT_LE(gp.log_likelihood(h), best + 1e-9);
    }
  for (double f : {0.3, 3.0}) {
    GpHyperparameters h = gp.hyperparameters();
    h.nugget *= f;
    EXPECT_LE(gp.log_likelihood(h), best + 1e-6);  // flat near the nugget's lower bound
  }
}

TEST(SurrogateChoice, QuadraticDataPicksTheResponseSurface) {
  const Eigen::MatrixXd u = latin_hypercube(20, 2, 11);
  const SurrogateFit fit =
      fit_surrogate(u, sample(u, quadratic_truth, 0.01, 5), SurrogateKind::automatic);
  EXPECT_EQ(fit.chosen, "quadratic");
  EXPECT_GT(fit.loo_rmse_gp, 0.0);
  EXPECT_LE(fit.loo_rmse_quadratic, fit.loo_rmse_gp);
  EXPECT_LT(fit.loo_rmse_quadratic, 0.02);  // about the noise, 0.01
}

TEST(SurrogateChoice, WavyDataPicksTheGaussianProcess) {
  const Eigen::MatrixXd u = latin_hypercube(30, 2, 12);
  const SurrogateFit fit =
      fit_surrogate(u, sample(u, wavy_truth, 0.0, 6), SurrogateKind::automatic);
  EXPECT_EQ(fit.chosen, "gp");
  EXPECT_LT(fit.loo_rmse_gp, 0.5 * fit.loo_rmse_quadratic);
}

TEST(SurrogateChoice, ForcedKindsFitOnlyThatModel) {
  const Eigen::MatrixXd u = latin_hypercube(15, 2, 13);
  const Eigen::VectorXd y = sample(u, wavy_truth, 0.0, 7);
  const SurrogateFit q = fit_surrogate(u, y, SurrogateKind::quadratic);
  EXPECT_EQ(q.chosen, "quadratic");
  EXPECT_EQ(q.loo_rmse_gp, -1.0);
  const SurrogateFit g = fit_surrogate(u, y, SurrogateKind::gp);
  EXPECT_EQ(g.chosen, "gp");
  EXPECT_EQ(g.loo_rmse_quadratic, -1.0);
  EXPECT_THROW(surrogate_kind_from_string("kriging"), std::invalid_argument);
}

}  // namespace
