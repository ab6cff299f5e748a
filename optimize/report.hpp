#pragma once
// The readable side of a design study: report.md and SVG plots in the study's output folder.
//   convergence.svg      objective of every evaluation in order, and the best feasible so far
//   power_vs_<var>.svg   objective against each design variable that varied (feasible, infeasible,
//                        optimum), i.e. the objective over the design space, one axis at a time
//   constraints.svg      each constraint as value / limit per evaluation (≤ 1 holds)
//   trust_region.svg     trust-region radius and predicted vs evaluated objective per round
#include <filesystem>
#include <nlohmann/json.hpp>

namespace auger::optimize {

/// `summary` is the study summary (study.hpp, plus `verified` and timing keys of the command);
/// `store` the evaluations.json of the study.
void write_study_report(const std::filesystem::path& out_dir, const nlohmann::json& summary,
                        const std::filesystem::path& store);

/// report.md of `auger optimize --table` (torque_table.hpp summary).
void write_table_report(const std::filesystem::path& out_dir, const nlohmann::json& summary);

}  // namespace auger::optimize
