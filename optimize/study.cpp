#include "optimize/study.hpp"

#include <spdlog/spdlog.h>

#include <cmath>

#include "core/config.hpp"
#include "optimize/batch.hpp"

namespace auger::optimize {

nlohmann::json study_summary(const DesignSpace& space, const std::vector<ConstraintSpec>& specs,
                             const StudyResult& r, double tolerance) {
  nlohmann::json s;
  nlohmann::json optimum = nlohmann::json::object();
  for (std::size_t i = 0; i < space.size(); ++i)
    optimum[space.names[i]] = r.optimum.x.size() > 0
                                  ? nlohmann::json(r.optimum.x(static_cast<Eigen::Index>(i)))
                                  : nlohmann::json();
  s["optimum"] = optimum;
  const bool have = r.optimum.ok;
  s["power_w"] = have ? nlohmann::json(r.optimum.objective) : nlohmann::json();
  nlohmann::json cons = nlohmann::json::object();
  for (std::size_t j = 0; j < specs.size(); ++j) {
    const auto jj = static_cast<Eigen::Index>(j);
    const double value = have ? r.optimum.constraints(jj) : std::nan("");
    // Active: the slack is within the study's tolerance of the constraint's scale.
    const bool active = have && (specs[j].limit - value) <= tolerance * specs[j].effective_scale();
    // Ipopt's multiplier of the constraint in the last surrogate solve, in the scaled units of
    // that subproblem (objective / its scale per constraint / its scale): how much the scaled
    // objective would fall per unit of relaxed scaled constraint.
    const bool have_lambda = r.last_ipopt.lambda.size() == static_cast<Eigen::Index>(specs.size());
    cons[specs[j].name] = {
        {"value", have ? nlohmann::json(value) : nlohmann::json()},
        {"limit", specs[j].limit},
        {"active", active},
        {"multiplier", have_lambda ? nlohmann::json(r.last_ipopt.lambda(jj)) : nlohmann::json()}};
  }
  s["constraints"] = cons;
  // Free variables whose optimum lies on a bound of the design space (within 1e-6 of the range).
  nlohmann::json bounds = nlohmann::json::array();
  if (r.optimum.x.size() == static_cast<Eigen::Index>(space.size())) {
    for (std::size_t i = 0; i < space.size(); ++i) {
      const auto ii = static_cast<Eigen::Index>(i);
      if (space.fixed[i]) continue;
      const double range = space.upper(ii) - space.lower(ii);
      if (r.optimum.x(ii) - space.lower(ii) <= 1e-6 * range)
        bounds.push_back(space.names[i] + " lower");
      if (space.upper(ii) - r.optimum.x(ii) <= 1e-6 * range)
        bounds.push_back(space.names[i] + " upper");
    }
  }
  s["active_bounds"] = bounds;
  s["evaluations"] = r.evaluations;
  s["ipopt_status"] = r.last_ipopt.status;
  s["ipopt_iterations"] = r.last_ipopt.iterations;
  s["converged"] = r.converged;
  s["stop_reason"] = r.stop_reason;
  s["evaluations_new"] = r.evaluations_new;
  s["evaluations_cached"] = r.evaluations_cached;
  s["evaluations_failed"] = r.evaluations_failed;
  s["rounds"] = r.rounds;
  s["trust_radius_final"] = r.final_radius;
  s["predicted_power_w"] = r.predicted_objective;
  s["surrogates"] = r.surrogates;
  s["history"] = r.history;
  return s;
}

nlohmann::json run_study(const Config& cfg, Evaluator& evaluator, const StudyOptions& options) {
  const DesignSpace space = design_space_from_config(cfg);
  const TrustRegionSettings settings = trust_region_settings_from_config(cfg, options.seed);
  if (mpi_size() > 1) spdlog::info("optimize: MPI rank {} of {}", mpi_rank(), mpi_size());
  if (mpi_size() > 1 && mpi_rank() != 0) {
    serve_evaluations(evaluator);
    return nullptr;
  }
  // Workers must be released however the study ends.
  struct StopWorkers {
    ~StopWorkers() { stop_workers(); }
  } stop_guard;
  const StudyResult result = run_trust_region(space, evaluator, settings, options);
  nlohmann::json s = study_summary(space, evaluator.constraints(), result, settings.tolerance);
  s["store"] = options.store.string();
  return s;
}

}  // namespace auger::optimize
