#pragma once
// The design space of a study and the evaluator interface the study calls.
//
// A design vector x holds every variable in DesignSpace order, in physical units (rpm, m/s, m).
// The optimizer works on the free variables only, scaled to [0,1] (u = (x - lower)/(upper -
// lower)), so that trust-region radii, cache keys and surrogate length scales mean the same for
// every variable whatever its unit.
#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace auger {
class Config;
}

namespace auger::optimize {

struct DesignSpace {
  std::vector<std::string> names;
  Eigen::VectorXd lower, upper;
  std::vector<bool> fixed;
  Eigen::VectorXd fixed_value;  // used where fixed[i]; ignored elsewhere

  std::size_t size() const { return names.size(); }
  /// Number of free variables d (the dimension of the scaled space).
  int free_count() const;
  /// Indices of the free variables, in order.
  std::vector<int> free_indices() const;
  /// Scaled free coordinates u in [0,1]^d → full physical design vector.
  Eigen::VectorXd to_physical(const Eigen::VectorXd& u) const;
  /// Full physical vector → scaled free coordinates (not clamped).
  Eigen::VectorXd to_scaled(const Eigen::VectorXd& x) const;
  /// Throws std::invalid_argument when sizes disagree, lower >= upper for a free variable,
  /// or a fixed value lies outside its bounds.
  void check() const;
};

/// The five design variables of the auger study, read from [optimize.<name>] (lower, upper,
/// fixed, value). InputError when a range is empty or a fixed value lies outside it.
DesignSpace design_space_from_config(const Config& cfg);

/// Names of the study's design variables in the order of design_space_from_config.
const std::vector<std::string>& auger_design_variable_names();

/// One inequality constraint g(x) <= limit (e.g. "stress_pa" <= yield / safety factor).
struct ConstraintSpec {
  std::string name;
  double limit = 0.0;
  /// Size of a typical value, to make violations relative (|limit| if zero is passed).
  double scale = 0.0;
  double effective_scale() const;
};

/// One true evaluation. `x` is the full physical design vector.
struct Evaluation {
  Eigen::VectorXd x;
  double objective = 0.0;       // the study minimises this (power in W for the auger study)
  Eigen::VectorXd constraints;  // one value per ConstraintSpec, same order
  bool ok = false;              // false: the simulation failed; `error` says why
  std::string error;
  nlohmann::json extra = nlohmann::json::object();  // anything else worth keeping (loads, wear)
};

nlohmann::json to_json(const Evaluation& e);
Evaluation evaluation_from_json(const nlohmann::json& j);

/// The expensive, noisy simulator (DEM drilling → coupling → FEM → power and constraints).
/// evaluate() may be called from several threads at once when a study runs with threads > 1:
/// an implementation must then be thread-safe (or the study run with threads = 1).
/// It may throw; the study records the point as failed (ok = false) and does not retry it.
class Evaluator {
 public:
  virtual ~Evaluator();
  virtual Evaluation evaluate(const Eigen::VectorXd& x) = 0;
  /// The constraints evaluate() reports, in order.
  virtual std::vector<ConstraintSpec> constraints() const = 0;
  /// Name of the objective (used in the summary; the CLI's study minimises power).
  virtual std::string objective_name() const { return "power_w"; }
};

}  // namespace auger::optimize
