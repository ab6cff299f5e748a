#pragma once
// The calibration workflow of the seed paper (§2.4–2.5) on a virtual test:
//   screening (Plackett–Burman, 12 runs over every factor, first-order model, ANOVA)
//   → path of steepest ascent/descent along the three most significant factors, towards the
//     target (Box–Wilson gradient path from the screening centre)
//   → Box–Behnken design around the path point closest to the target (quadratic model, ANOVA)
//   → target search on the response surface (every near-equivalent solution)
//   → validation runs at the chosen setting.
// The virtual test is a function (config, seed, response name) → response, so this library stays
// DEM-free; apps/cmd_calibrate.cpp wires it to the DEM repose and cone scenarios. Every finished
// run is stored at once (atomically) as <out>/runs/<hash of the parameter values, seed and
// response>.json; a calibration started again with the same output folder reads them back
// instead of running them again.
//
// Several responses (calibrate.responses, e.g. the repose angle and the cone index): every design
// point runs every response; the screening gets one ANOVA per response, the factors carried on
// are those with the largest Σ_i w_i |b_ij| / s_i (effect on the standardized misfits), the
// steepest path descends the joint objective J = Σ_i w_i ((y_i − t_i)/s_i)² (its gradient at the
// screening centre from the first-order models), the Box–Behnken design gets one quadratic per
// response and the joint target is the minimum of J on those surfaces (calibrate/joint.hpp), with
// the Pareto front of the first two responses (weight sweep) as the trade-off. A log-transformed
// response
// (`log`) is modelled as ln y with target ln t and uncertainty s/t (first-order, delta method).
// One response alone keeps the seed paper's workflow: desirability target search
// (desirability.hpp).
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "calibrate/design.hpp"
#include "calibrate/desirability.hpp"
#include "calibrate/regression.hpp"
#include "core/config.hpp"
#include "core/keyed_files.hpp"

namespace auger::calibrate {

/// One calibration factor: a numeric config key with its screening ranges.
struct CalibrationFactor {
  std::string name;                      // "A" … "G" (the paper's letters) or any short name
  std::string key;                       // config key it sets, e.g. "pairs.soil_soil.restitution"
  double low = 0, high = 1;              // working screening range (continues to the later stages)
  double paper_low = 0, paper_high = 1;  // the seed paper's Table 3 range (screened for comparison)
  double hold = 0;                       // value when not among the chosen factors (Table 10)
  double limit_low = 0, limit_high = 1;  // physical limits (steepest path and BBD stay inside)
  bool log_scale = false;                // designs and models in log10 of the value (limit_low > 0)

  /// The design coordinate of a value: log10(v) for a log-scale factor, v otherwise.
  double to_design(double v) const;
  double from_design(double u) const;
};

/// One response of the calibration.
struct ResponseSpec {
  std::string name = "repose_angle";  // "repose_angle" or "cone_index"
  std::string label = "angle";        // column heading in the report
  std::string unit = "°";
  double target = 35.55;     // physical units
  double uncertainty = 2.0;  // one sd of the target, physical units
  double weight = 1.0;
  bool log = false;  // model ln y
  std::vector<std::string>
      overrides;       // config assignments applied before its runs (calibrate.cone.set)
  std::string source;  // where the target comes from (report)

  double to_model(double y) const { return log ? std::log(y) : y; }
  double from_model(double z) const { return log ? std::exp(z) : z; }
  double target_model() const { return to_model(target); }
  double sd_model() const { return log ? uncertainty / target : uncertainty; }
  /// Store key: "" for the repose angle (the key of stores written before there were several
  /// responses, so they resume), otherwise the name and its overrides.
  std::string store_key() const;
};

struct WorkflowSettings {
  std::vector<CalibrationFactor> factors;
  std::vector<ResponseSpec> responses{ResponseSpec{}};  // the first is the primary one
  int seeds_per_point = 1;           // virtual tests per design point (their mean is the response)
  int parallel_runs = 2;             // runs at once
  int threads_per_run = 1;           // passed to the virtual test through RunRequest
  double significance = 0.05;        // screening: p below this is significant
  int chosen_factors = 3;            // factors carried into steepest path and Box–Behnken (3..5)
  int steepest_points = 4;           // points on the path, the start included
  double steepest_step_coded = 0.5;  // coded step of the factor with the largest effect
  int centre_points = 5;             // Box–Behnken centre runs
  int validation_runs = 3;
  bool screen_paper_ranges = true;
  std::uint64_t seed = 1;  // seed of the first virtual test of a point; the others follow
  int pareto_points = 21;  // weights of the trade-off sweep (several responses)
  // The cone-index response: the mean over these base depths (calibrate.cone.window_min_m,
  // window_max_m; read only when cone_index is a response).
  double cone_window_min_m = 0, cone_window_max_m = 0;

  bool multi() const { return responses.size() > 1; }
};

/// The target and spread of a field reference in the seed paper's Table 1 layout (depth_cm, then
/// one column per repeat): mean and sample standard deviation of the repeats at `depth_cm`.
/// InputError naming `key` (the CSV setting) or `depth_key` when the file is missing or bad or
/// the depth is not one of its rows.
struct ReferenceRow {
  double depth_cm = 0, mean = 0, sd = 0;
  std::vector<double> repeats;
  std::vector<double> depths;  // every depth of the table
};
ReferenceRow read_reference_row(const std::filesystem::path& csv, double depth_cm,
                                const Config& cfg, std::string_view key,
                                std::string_view depth_key);

/// [calibrate] of the config; InputError naming the key otherwise.
WorkflowSettings read_workflow_settings(const Config& cfg, std::uint64_t seed);

/// What a virtual test receives: the full config with the factors (and the response's
/// overrides) set, its seed, and the response to measure (ResponseSpec::name).
struct RunRequest {
  const Config* config;
  std::uint64_t seed;
  int threads;
  std::string response = "repose_angle";
};
/// A run's result: the response (physical units) and the time step it ran with (0: unknown).
struct RunOutput {
  RunOutput(double v = 0, double dt = 0)
      : value(v), time_step_s(dt) {}  // NOLINT: a plain number converts
  double value;
  double time_step_s;
};
using VirtualTest = std::function<RunOutput(const RunRequest&)>;

/// Stored runs: one JSON file per (parameter values, seed), written atomically.
class RunStore {
 public:
  explicit RunStore(std::filesystem::path dir);
  /// File name for a parameter set, seed and response: FNV-1a 64 of
  /// "key=value;...;seed=N" (%.17g), with ";response=<key>" appended when `response` is not empty.
  static std::string hash(const std::map<std::string, double>& params, std::uint64_t seed,
                          const std::string& response = "");
  std::optional<double> find(const std::map<std::string, double>& params, std::uint64_t seed,
                             const std::string& response = "") const;
  /// The wall time the stored run took when it ran (0 when the file does not record it).
  std::optional<double> find_wall_s(const std::map<std::string, double>& params, std::uint64_t seed,
                                    const std::string& response = "") const;
  /// The time step the stored run used (0 when not recorded).
  std::optional<double> find_time_step_s(const std::map<std::string, double>& params,
                                         std::uint64_t seed,
                                         const std::string& response = "") const;
  void put(const std::map<std::string, double>& params, std::uint64_t seed, double response,
           double wall_s, const std::string& response_key = "", double time_step_s = 0) const;
  const std::filesystem::path& dir() const { return files_.dir(); }

 private:
  KeyedFiles files_;
};

/// One response of a stage: per-seed values (physical units) and the per-point mean on the
/// modelled scale (ln y for a log response: the geometric mean), with its model.
struct StageResponse {
  std::string name;
  std::vector<std::vector<double>> per_seed;  // runs × seeds
  Eigen::VectorXd response;                   // modelled scale
  std::optional<Analysis> analysis;
};

/// One stage's design (in design coordinates: log10 for log-scale factors) and responses.
struct StageResult {
  std::string name;
  Design design;
  std::vector<bool> log_factor;          // per design column
  std::vector<StageResponse> responses;  // in the order of WorkflowSettings::responses
  Eigen::MatrixXd physical() const;      // design values in physical units
};

/// Per response: the calibrated set's prediction, validation and cost.
struct ResponseResult {
  std::string name;
  double predicted = 0;            // physical units (back-transformed)
  double predicted_misfit = 0;     // (ŷ − t)/s on the modelled scale
  std::vector<double> validation;  // physical units
  double validation_mean = 0, validation_sd = 0;
  double validation_misfit = 0;          // of the validation mean, modelled scale
  double time_step_s = 0;                // of its validation runs
  double validation_wall_s = 0;          // sum of its validation runs' wall time
  std::vector<std::string> significant;  // screening p < significance
  bool surface_significant = false;
};

/// The trade-off of several responses (first two): the weight sweep on the fitted surfaces.
struct Tradeoff {
  struct Point {
    double lambda = 0;
    std::map<std::string, double> setting;  // factor name → physical value (chosen factors)
    std::vector<double> predicted;          // physical units, per response
    std::vector<double> misfit;             // modelled scale, per response
  };
  std::vector<Point> front;
  bool both_met = false;  // the joint optimum has every |z| ≤ 1
  std::string sentence;   // the conclusion in words
};

struct WorkflowResult {
  std::vector<StageResult> screening;    // working ranges, then the paper's (if screened)
  std::vector<std::string> chosen;       // factor names carried on
  std::vector<std::string> significant;  // screening p < significance (working ranges)
  StageResult steepest;
  int steepest_best = 0;  // row closest to the target
  StageResult box_behnken;
  std::vector<TargetSolution> solutions;     // one response: desirability search
  std::map<std::string, double> calibrated;  // factor name → value (chosen and held)
  double predicted = 0;                      // primary response (physical units)
  std::vector<double> validation;            // primary response
  double validation_mean = 0, relative_error_pct = 0;
  double validation_sd = 0;                // sample standard deviation of the validation runs
  std::vector<ResponseResult> responses;   // every response, in settings order
  std::optional<Tradeoff> tradeoff;        // several responses
  double joint_objective = 0;              // J at the calibrated set (fitted surfaces)
  std::vector<std::string> surface_plots;  // surface_<X>_<Y>.svg written beside the report
  int runs_executed = 0, runs_reused = 0;
  double wall_s = 0;       // this start of the calibration
  double runs_wall_s = 0;  // sum of every run's own wall time, stored ones included
  bool surface_significant =
      false;  // Box–Behnken model p < significance and lack of fit not (every response)
};

/// Run the whole workflow; stores runs under out_dir/runs and writes out_dir/report.md with the
/// SVG charts beside it. Throws what the virtual test throws (finished runs stay stored).
WorkflowResult run_workflow(const Config& base, const WorkflowSettings& settings,
                            const VirtualTest& test, const std::filesystem::path& out_dir);

/// summary.json keys (CLI.md: calibrated, predicted_angle_deg, validation_angles_deg,
/// relative_error_pct, when the repose angle is a response) plus the stage tables; with several
/// responses also `responses` (per response: target, uncertainty, predicted, misfit, validation,
/// time step, validation wall time) and `tradeoff`.
nlohmann::json workflow_json(const WorkflowSettings& settings, const WorkflowResult& result);

}  // namespace auger::calibrate
