#pragma once
// Solve a SmoothProblem with Ipopt (interior point; limited-memory BFGS Hessian, so only first
// derivatives are needed). The TNLP adapter in ipopt_adapter.cpp only translates Ipopt's calls
// to the problem and caches the problem's evaluation on new_x, as Ipopt's hs071 example does.
#include <Eigen/Dense>
#include <string>

#include "optimize/smooth_problem.hpp"

namespace auger::optimize {

struct IpoptSettings {
  double tolerance = 1e-8;   // Ipopt "tol"
  int max_iterations = 500;  // Ipopt "max_iter"
  int print_level = 0;       // 0 silent .. 12
};

/// Multipliers carry Ipopt's signs: at a solution  grad f + J^T lambda - z_lower + z_upper = 0
/// with z_lower, z_upper >= 0, so lambda_j > 0 where g_j sits on its upper bound and
/// lambda_j < 0 where it sits on its lower bound.
struct IpoptResult {
  int status_code = 0;   // Ipopt::SolverReturn (0 = SUCCESS)
  std::string status;    // "success", "acceptable", "max_iterations", ... (see ipopt_status_name)
  bool success = false;  // SUCCESS or STOP_AT_ACCEPTABLE_POINT
  Eigen::VectorXd x, g, lambda, z_lower, z_upper;
  double objective = 0.0;
  int iterations = 0;
  int evaluations = 0;  // calls of SmoothProblem::evaluate (cache misses)
};

IpoptResult solve_with_ipopt(const SmoothProblem& problem, const IpoptSettings& settings = {});

/// Text for an Ipopt::SolverReturn code.
std::string ipopt_status_name(int code);

}  // namespace auger::optimize
