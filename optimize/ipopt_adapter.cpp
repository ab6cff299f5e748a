#include "optimize/ipopt_adapter.hpp"

#include <algorithm>
#include <cmath>
#include <coin/IpIpoptApplication.hpp>
#include <coin/IpSolveStatistics.hpp>
#include <coin/IpTNLP.hpp>
#include <limits>
#include <optional>
#include <stdexcept>

namespace auger::optimize {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// Ipopt treats bounds beyond +-1e19 as absent (option nlp_lower/upper_bound_inf).
constexpr double kIpoptInfinity = 1e19;
double finite_bound(double b) { return std::clamp(b, -kIpoptInfinity, kIpoptInfinity); }

/// Translates Ipopt's TNLP calls to a SmoothProblem; nothing else.
class SmoothProblemTnlp final : public Ipopt::TNLP {
 public:
  SmoothProblemTnlp(const SmoothProblem& problem, IpoptResult& result)
      : p_(problem), result_(result) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& style) override {
    n = p_.n();
    m = p_.m();
    nnz_jac_g = n * m;  // dense Jacobian
    nnz_h_lag = 0;      // limited-memory quasi-Newton Hessian
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    const Eigen::VectorXd xl = p_.x_lower(), xu = p_.x_upper(), gl = p_.g_lower(),
                          gu = p_.g_upper();
    for (Index i = 0; i < n; ++i) {
      x_l[i] = finite_bound(xl(i));
      x_u[i] = finite_bound(xu(i));
    }
    for (Index j = 0; j < m; ++j) {
      g_l[j] = finite_bound(gl(j));
      g_u[j] = finite_bound(gu(j));
    }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index,
                          bool init_lambda, Number*) override {
    if (init_z || init_lambda || !init_x) return false;  // only a primal start is offered
    const Eigen::VectorXd s = p_.start();
    for (Index i = 0; i < n; ++i) x[i] = s(i);
    return true;
  }

  bool eval_f(Index n, const Number* x, bool new_x, Number& f) override {
    f = at(n, x, new_x).f;
    return std::isfinite(f);
  }
  bool eval_grad_f(Index n, const Number* x, bool new_x, Number* grad) override {
    const auto& v = at(n, x, new_x);
    for (Index i = 0; i < n; ++i) grad[i] = v.grad_f(i);
    return v.grad_f.allFinite();
  }
  bool eval_g(Index n, const Number* x, bool new_x, Index m, Number* g) override {
    const auto& v = at(n, x, new_x);
    for (Index j = 0; j < m; ++j) g[j] = v.g(j);
    return v.g.allFinite();
  }
  bool eval_jac_g(Index n, const Number* x, bool new_x, Index m, Index, Index* row, Index* col,
                  Number* values) override {
    if (values == nullptr) {  // structure: dense, row major
      for (Index j = 0; j < m; ++j)
        for (Index i = 0; i < n; ++i) {
          row[j * n + i] = j;
          col[j * n + i] = i;
        }
      return true;
    }
    const auto& v = at(n, x, new_x);
    for (Index j = 0; j < m; ++j)
      for (Index i = 0; i < n; ++i) values[j * n + i] = v.jacobian(j, i);
    return v.jacobian.allFinite();
  }

  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* z_l,
                         const Number* z_u, Index m, const Number* g, const Number* lambda,
                         Number obj, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    result_.status_code = static_cast<int>(status);
    result_.x = Eigen::Map<const Eigen::VectorXd>(x, n);
    result_.z_lower = Eigen::Map<const Eigen::VectorXd>(z_l, n);
    result_.z_upper = Eigen::Map<const Eigen::VectorXd>(z_u, n);
    result_.g = Eigen::Map<const Eigen::VectorXd>(g, m);
    result_.lambda = Eigen::Map<const Eigen::VectorXd>(lambda, m);
    result_.objective = obj;
  }

 private:
  // The cache of hs071's advice: one problem evaluation per new x, shared by f, g and derivatives.
  const SmoothValues& at(Index n, const Number* x, bool new_x) {
    if (new_x || !cached_) {
      cached_ = p_.evaluate(Eigen::Map<const Eigen::VectorXd>(x, n));
      ++result_.evaluations;
    }
    return *cached_;
  }

  const SmoothProblem& p_;
  IpoptResult& result_;
  std::optional<SmoothValues> cached_;
};

}  // namespace

std::string ipopt_status_name(int code) {
  switch (static_cast<Ipopt::SolverReturn>(code)) {
    case Ipopt::SUCCESS:
      return "success";
    case Ipopt::MAXITER_EXCEEDED:
      return "max_iterations";
    case Ipopt::CPUTIME_EXCEEDED:
      return "cpu_time_exceeded";
    case Ipopt::STOP_AT_TINY_STEP:
      return "tiny_step";
    case Ipopt::STOP_AT_ACCEPTABLE_POINT:
      return "acceptable";
    case Ipopt::LOCAL_INFEASIBILITY:
      return "locally_infeasible";
    case Ipopt::USER_REQUESTED_STOP:
      return "user_stop";
    case Ipopt::FEASIBLE_POINT_FOUND:
      return "feasible_point_found";
    case Ipopt::DIVERGING_ITERATES:
      return "diverging_iterates";
    case Ipopt::RESTORATION_FAILURE:
      return "restoration_failure";
    case Ipopt::ERROR_IN_STEP_COMPUTATION:
      return "error_in_step_computation";
    case Ipopt::INVALID_NUMBER_DETECTED:
      return "invalid_number";
    case Ipopt::TOO_FEW_DEGREES_OF_FREEDOM:
      return "too_few_degrees_of_freedom";
    case Ipopt::INVALID_OPTION:
      return "invalid_option";
    case Ipopt::OUT_OF_MEMORY:
      return "out_of_memory";
    case Ipopt::INTERNAL_ERROR:
      return "internal_error";
    case Ipopt::UNASSIGNED:
      return "unassigned";
  }
  return "unknown";
}

IpoptResult solve_with_ipopt(const SmoothProblem& problem, const IpoptSettings& settings) {
  IpoptResult result;
  result.status_code = static_cast<int>(Ipopt::UNASSIGNED);
  Ipopt::SmartPtr<Ipopt::TNLP> tnlp = new SmoothProblemTnlp(problem, result);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetStringValue("sb", "yes");  // no banner
  app->Options()->SetIntegerValue("print_level", settings.print_level);
  app->Options()->SetNumericValue("tol", settings.tolerance);
  app->Options()->SetIntegerValue("max_iter", settings.max_iterations);
  app->Options()->SetStringValue("hessian_approximation", "limited-memory");
  if (app->Initialize() != Ipopt::Solve_Succeeded)
    throw std::runtime_error("Ipopt failed to initialise");
  app->OptimizeTNLP(tnlp);
  if (Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics(); Ipopt::IsValid(stats))
    result.iterations = stats->IterationCount();
  result.status = ipopt_status_name(result.status_code);
  result.success = result.status_code == static_cast<int>(Ipopt::SUCCESS) ||
                   result.status_code == static_cast<int>(Ipopt::STOP_AT_ACCEPTABLE_POINT);
  return result;
}

}  // namespace auger::optimize
