// Cost of the optimizer's own work per trust-region round (all of it is small next to one
// DEM + FEM evaluation, which takes minutes): the Gaussian-process fit (maximum likelihood),
// the quadratic surface, the maximin Latin hypercube and one Ipopt solve on a surrogate.
#include <benchmark/benchmark.h>

#include <cmath>

#include "optimize/ipopt_adapter.hpp"
#include "optimize/latin_hypercube.hpp"
#include "optimize/surrogate.hpp"

namespace {
using namespace auger::optimize;

Eigen::VectorXd response(const Eigen::MatrixXd& u) {
  Eigen::VectorXd y(u.rows());
  for (Eigen::Index i = 0; i < u.rows(); ++i)
    y(i) = std::exp(u(i, 0) - u(i, 1)) + std::sin(3.0 * u.row(i).sum()) + u.row(i).squaredNorm();
  return y;
}

void BM_GaussianProcessFit(benchmark::State& state) {
  const auto n = static_cast<int>(state.range(0));
  const Eigen::MatrixXd u = latin_hypercube(n, 5, 1);
  const Eigen::VectorXd y = response(u);
  for (auto _ : state) benchmark::DoNotOptimize(GaussianProcess(u, y).log_likelihood());
}
BENCHMARK(BM_GaussianProcessFit)->Arg(22)->Arg(40)->Arg(80)->Unit(benchmark::kMillisecond);

void BM_QuadraticSurfaceFit(benchmark::State& state) {
  const auto n = static_cast<int>(state.range(0));
  const Eigen::MatrixXd u = latin_hypercube(n, 5, 1);
  const Eigen::VectorXd y = response(u);
  for (auto _ : state) benchmark::DoNotOptimize(QuadraticSurface(u, y).loo_rmse());
}
BENCHMARK(BM_QuadraticSurfaceFit)->Arg(40)->Unit(benchmark::kMicrosecond);

void BM_MaximinLatinHypercube(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(latin_hypercube(22, 5, 7).sum());
}
BENCHMARK(BM_MaximinLatinHypercube)->Unit(benchmark::kMillisecond);

/// min GP(u) s.t. quadratic(u) <= median, u in [0,1]^5: a surrogate subproblem.
class SurrogateProblem final : public SmoothProblem {
 public:
  SurrogateProblem(const Surrogate& f, const Surrogate& g, double limit)
      : f_(f), g_(g), limit_(limit) {}
  int n() const override { return 5; }
  int m() const override { return 1; }
  Eigen::VectorXd x_lower() const override { return Eigen::VectorXd::Zero(5); }
  Eigen::VectorXd x_upper() const override { return Eigen::VectorXd::Ones(5); }
  Eigen::VectorXd g_lower() const override { return Eigen::VectorXd::Constant(1, -1e20); }
  Eigen::VectorXd g_upper() const override { return Eigen::VectorXd::Constant(1, limit_); }
  Eigen::VectorXd start() const override { return Eigen::VectorXd::Constant(5, 0.5); }
  SmoothValues evaluate(const Eigen::VectorXd& u) const override {
    return {f_.predict(u), f_.gradient(u), Eigen::VectorXd::Constant(1, g_.predict(u)),
            g_.gradient(u).transpose()};
  }

 private:
  const Surrogate &f_, &g_;
  double limit_;
};

void BM_IpoptOnSurrogate(benchmark::State& state) {
  const Eigen::MatrixXd u = latin_hypercube(40, 5, 3);
  const GaussianProcess f(u, response(u));
  Eigen::VectorXd c(40);
  for (int i = 0; i < 40; ++i) c(i) = u.row(i).sum();
  const QuadraticSurface g(u, c);
  const SurrogateProblem p(f, g, 2.0);
  int iterations = 0;
  for (auto _ : state) iterations = solve_with_ipopt(p).iterations;
  state.counters["ipopt_iterations"] = iterations;
}
BENCHMARK(BM_IpoptOnSurrogate)->Unit(benchmark::kMillisecond);

}  // namespace
