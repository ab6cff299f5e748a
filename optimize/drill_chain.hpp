#pragma once
// The evaluator of `auger optimize`: one design point = one DEM drilling run (`auger run`,
// scenario.kind = "drill") and one blade analysis under its loads (`auger fem --loads`), each a
// child process of the study (optimize/child_process.hpp says why), read back from their
// summary.json files.
//
// Outputs of a point x = (speed_rpm, feed_m_s, pitch_m, blade_thickness_m, outer_diameter_m):
//   objective  optimize.objective: "mean_power"      mean of M ω + Fy v with the tip in the soil, W
//                                  "peak_power"      the seed paper's M_max n / 9550, in W
//                                  "energy_per_hole" mean power × hole depth / feed, J
//   constraints  stress_pa             ≤ fem.yield_strength_pa / fem.required_safety_factor
//                wear_depth_per_hole_m ≤ coupling.wear_allowance_m / optimize.required_holes
//                time_per_hole_s       ≤ optimize.max_time_per_hole_s  (hole depth / feed
//                                        + drill.dwell_s + withdraw time, when configured)
// The hole is drill.depth_m of the study's config; the evaluations may drill a cheaper, reduced
// case (optimize.evaluation.set, e.g. a shallower hole in coarser soil): their wear per run is
// then scaled to one full hole by coupling.holes_per_run = evaluation depth / hole depth.
#include <atomic>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include "optimize/design.hpp"

namespace auger {
class Config;
}

namespace auger::optimize {

struct DrillChainSettings {
  std::filesystem::path auger_exe;    // the `auger` executable the children run
  std::filesystem::path config_file;  // the study's effective config (TOML), read by every child
  std::filesystem::path work_dir;     // one sub-folder per evaluation
  std::vector<std::string> evaluation_sets;  // optimize.evaluation.set (reduced fidelity)
  std::vector<std::string> extra_dem_sets;   // e.g. output.paraview=false for study points
  std::string objective = "mean_power";
  double hole_depth_m = 0.08;        // drill.depth_m of the study config
  double evaluation_depth_m = 0.08;  // drill.depth_m after optimize.evaluation.set
  double stress_limit_pa = 0.0;      // yield / required safety factor
  double wear_limit_m = 0.0;         // allowance / required holes, per hole
  double time_limit_s = 0.0;
  double extra_time_per_hole_s =
      0.0;                 // drill.dwell_s + the withdraw (drill.withdraw_m_s) of one hole
  int dem_threads = 1;     // --threads of each child
  bool write_vtu = false;  // the blade's ParaView files (fem.write_vtu) of each point
};

/// Read and check the study settings (InputError naming the key on bad input). The evaluation
/// overrides are checked by loading the config with them.
DrillChainSettings drill_chain_settings_from_config(const Config& cfg);

class DrillChainEvaluator final : public Evaluator {
 public:
  explicit DrillChainEvaluator(DrillChainSettings s);
  Evaluation evaluate(const Eigen::VectorXd& x) override;
  std::vector<ConstraintSpec> constraints() const override;
  std::string objective_name() const override { return settings_.objective; }
  /// The config overrides (`section.key=value`) that put design point x into a run.
  static std::vector<std::string> design_sets(const Eigen::VectorXd& x);
  /// The folder of point x under work_dir (readable and unique: values plus a short hash). The
  /// runs write into `<folder>.partial`, which is renamed to the folder when both have ended, so
  /// a folder under its final name is always complete (a killed study leaves only `.partial`
  /// folders, which the next evaluation of the point removes first).
  std::filesystem::path point_dir(const Eigen::VectorXd& x) const;
  const DrillChainSettings& settings() const { return settings_; }

 private:
  DrillChainSettings settings_;
  std::mutex bed_mutex_;  // the first DEM run makes the shared settled bed; the others wait
  std::atomic<bool> bed_ready_{false};  // read without the lock by every evaluating thread
};

/// Evaluate x once with `evaluator` and keep the result in `cache_file` (JSON, atomic); a later
/// call with the same x reads it back (a resumed study does not redo its verification). Returns
/// the evaluation with each constraint's value, limit and whether it holds, and `all_satisfied`.
nlohmann::json verify_point(DrillChainEvaluator& evaluator, const Eigen::VectorXd& x,
                            const std::filesystem::path& cache_file);

}  // namespace auger::optimize
