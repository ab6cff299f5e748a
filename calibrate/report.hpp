#pragma once
// ANOVA and designs as people read them: the Design-Expert table layout, summary JSON
// (the fixed keys of CLI.md `auger doe analyze`), and a design as CSV text.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "calibrate/design.hpp"
#include "calibrate/desirability.hpp"
#include "calibrate/regression.hpp"

namespace auger::calibrate {

/// The summary object: `terms` (name, coef_coded, coef_actual, ss, df, f, p, ...), `model`,
/// `residual`, `lack_of_fit`, `pure_error`, `cor_total` (ss, df, ms, f, p; null where undefined),
/// `r2`, `r2_adj`, `r2_pred`, `cv_pct`, `adeq_precision` and the rest of the fit statistics.
/// Multi-df (categorical) terms give coef_coded as the list of their effect coefficients and
/// coef_actual null.
nlohmann::json analysis_json(const Analysis& analysis);

/// The ANOVA table, fit statistics, coefficient table and final equations, laid out as
/// Design-Expert prints them.
std::string analysis_text(const Analysis& analysis);

/// Target-optimisation solutions: factor → actual value, coded values, predicted, desirability.
nlohmann::json solutions_json(const Analysis& analysis,
                              const std::vector<TargetSolution>& solutions);
std::string solutions_text(const Analysis& analysis, const std::vector<TargetSolution>& solutions);

/// CSV text: run, std_order, each factor in actual units, then each factor coded (`<name>_coded`).
std::string design_csv(const Design& design);

}  // namespace auger::calibrate
