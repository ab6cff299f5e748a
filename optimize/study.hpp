#pragma once
// The design study behind `auger optimize`: [optimize] of the config → design space and
// trust-region settings → run_trust_region → the summary object of CLI.md.
//
// Under `mpirun -np K` every rank calls run_study with its own evaluator: rank 0 runs the study
// and returns the summary; the other ranks evaluate the points rank 0 sends and return null.
#include <nlohmann/json.hpp>

#include "optimize/design.hpp"
#include "optimize/trust_region.hpp"

namespace auger {
class Config;
}

namespace auger::optimize {

/// Summary keys (CLI.md): `optimum` (design variable → value), `power_w`, `constraints`
/// (name → {value, limit, active}), `evaluations`, `ipopt_status`; and beside them `converged`,
/// `stop_reason`, `evaluations_new`, `evaluations_cached`, `evaluations_failed`, `rounds`,
/// `predicted_power_w`, `surrogates` (per output: chosen model and leave-one-out RMSE of each),
/// `ipopt_iterations`, `history` (one entry per trust-region round), `store`.
nlohmann::json run_study(const Config& cfg, Evaluator& evaluator, const StudyOptions& options);

/// The summary object of a finished study (run_study's result).
nlohmann::json study_summary(const DesignSpace& space, const std::vector<ConstraintSpec>& specs,
                             const StudyResult& result, double tolerance);

}  // namespace auger::optimize
