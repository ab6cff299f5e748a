#pragma once
// The calibration workflow of the seed paper (§2.4–2.5) on a virtual test:
//   screening (Plackett–Burman, 12 runs over every factor, first-order model, ANOVA)
//   → path of steepest ascent/descent along the three most significant factors, towards the
//     target (Box–Wilson gradient path from the screening centre)
//   → Box–Behnken design around the path point closest to the target (quadratic model, ANOVA)
//   → target search on the response surface (every near-equivalent solution)
//   → validation runs at the chosen setting.
// The virtual test is a function (config, seed) → response, so this library stays DEM-free;
// apps/cmd_calibrate.cpp wires it to the DEM repose scenario. Every finished run is stored at
// once (atomically) as <out>/runs/<hash of the parameter values and seed>.json; a calibration
// started again with the same output folder reads them back instead of running them again.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibrate/design.hpp"
#include "calibrate/desirability.hpp"
#include "calibrate/regression.hpp"
#include "core/config.hpp"

namespace auger::calibrate {

/// One calibration factor: a numeric config key with its screening ranges.
struct CalibrationFactor {
  std::string name;                  // "A" … "G" (the paper's letters) or any short name
  std::string key;                   // config key it sets, e.g. "pairs.soil_soil.restitution"
  double low = 0, high = 1;          // working screening range (continues to the later stages)
  double paper_low = 0, paper_high = 1;  // the seed paper's Table 3 range (screened for comparison)
  double hold = 0;                   // value when not among the chosen factors (Table 10)
  double limit_low = 0, limit_high = 1;  // physical limits (steepest path and BBD stay inside)
};

struct WorkflowSettings {
  std::vector<CalibrationFactor> factors;
  double target = 35.55;       // response to reach (measured repose angle, deg)
  int seeds_per_point = 1;     // virtual tests per design point (their mean is the response)
  int parallel_runs = 2;       // runs at once
  int threads_per_run = 1;     // passed to the virtual test through RunRequest
  double significance = 0.05;  // screening: p below this is significant
  int chosen_factors = 3;      // factors carried into steepest path and Box–Behnken (3..5)
  int steepest_points = 4;     // points on the path, the start included
  double steepest_step_coded = 0.5;  // coded step of the factor with the largest effect
  int centre_points = 5;       // Box–Behnken centre runs
  int validation_runs = 3;
  bool screen_paper_ranges = true;
  std::uint64_t seed = 1;      // seed of the first virtual test of a point; the others follow
};

/// [calibrate] of the config; InputError naming the key otherwise.
WorkflowSettings read_workflow_settings(const Config& cfg, std::uint64_t seed);

/// What a virtual test receives: the full config with the factors set, and its seed.
struct RunRequest {
  const Config* config;
  std::uint64_t seed;
  int threads;
};
using VirtualTest = std::function<double(const RunRequest&)>;

/// Stored runs: one JSON file per (parameter values, seed), written atomically.
class RunStore {
 public:
  explicit RunStore(std::filesystem::path dir);
  /// File name for a parameter set and seed: FNV-1a 64 of "key=value;...;seed=N" (%.17g).
  static std::string hash(const std::map<std::string, double>& params, std::uint64_t seed);
  std::optional<double> find(const std::map<std::string, double>& params, std::uint64_t seed) const;
  /// The wall time the stored run took when it ran (0 when the file does not record it).
  std::optional<double> find_wall_s(const std::map<std::string, double>& params, std::uint64_t seed) const;
  void put(const std::map<std::string, double>& params, std::uint64_t seed, double response, double wall_s) const;
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
};

/// One stage's design and responses (means over the seeds of each point).
struct StageResult {
  std::string name;
  Design design;
  std::vector<std::vector<double>> per_seed;  // runs × seeds
  Eigen::VectorXd response;
  std::optional<Analysis> analysis;
};

struct WorkflowResult {
  std::vector<StageResult> screening;        // working ranges, then the paper's (if screened)
  std::vector<std::string> chosen;           // factor names carried on
  std::vector<std::string> significant;      // screening p < significance (working ranges)
  StageResult steepest;
  int steepest_best = 0;                     // row closest to the target
  StageResult box_behnken;
  std::vector<TargetSolution> solutions;
  std::map<std::string, double> calibrated;  // factor name → value (chosen and held)
  double predicted = 0;
  std::vector<double> validation;
  double validation_mean = 0, relative_error_pct = 0;
  double validation_sd = 0;                  // sample standard deviation of the validation runs
  std::vector<std::string> surface_plots;    // surface_<X>_<Y>.svg written beside the report
  int runs_executed = 0, runs_reused = 0;
  double wall_s = 0;                         // this start of the calibration
  double runs_wall_s = 0;                    // sum of every run's own wall time, stored ones included
  bool surface_significant = false;          // Box–Behnken model p < significance and lack of fit not
};

/// Run the whole workflow; stores runs under out_dir/runs and writes out_dir/report.md with the
/// SVG charts beside it. Throws what the virtual test throws (finished runs stay stored).
WorkflowResult run_workflow(const Config& base, const WorkflowSettings& settings, const VirtualTest& test,
                            const std::filesystem::path& out_dir);

/// summary.json keys (CLI.md: calibrated, predicted_angle_deg, validation_angles_deg,
/// relative_error_pct) plus the stage tables.
nlohmann::json workflow_json(const WorkflowSettings& settings, const WorkflowResult& result);

}  // namespace auger::calibrate
