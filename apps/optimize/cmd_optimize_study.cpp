// `auger optimize` as run by the auger-optimize executable (apps/cmd_optimize.cpp hands over to
// it): the design study of optimize/ over DEM drilling + FEM blade evaluations run as child
// `auger` processes (optimize/drill_chain.hpp), or with --table the surrogate study on published
// runs (optimize/torque_table.hpp). Writes summary.json, evaluations.json (the resumable store),
// report.md and plots into the output folder.
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "apps/optimize_options.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "optimize/batch.hpp"
#include "optimize/child_process.hpp"
#include "optimize/drill_chain.hpp"
#include "optimize/report.hpp"
#include "optimize/study.hpp"
#include "optimize/torque_table.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

json table_study(auger::app::RunContext& ctx, const std::string& csv) {
  using namespace auger::optimize;
  TorqueTableOptions t;
  t.depth_m = ctx.config.positive("drill.depth_m");
  t.max_time_per_hole_s = ctx.config.positive("optimize.max_time_per_hole_s");
  const std::string kind = ctx.config.choice("optimize.surrogate", {"auto", "quadratic", "gp"});
  t.surrogate = kind == "quadratic" ? SurrogateKind::quadratic
                : kind == "gp"      ? SurrogateKind::gp
                                    : SurrogateKind::automatic;
  json s = optimize_torque_table(fs::path(csv), t);
  s["table"] = csv;
  write_table_report(ctx.out_dir, s);
  return s;
}

json drill_study(auger::app::RunContext& ctx) {
  using namespace auger::optimize;
  const auto t0 = std::chrono::steady_clock::now();
  DrillChainSettings s = drill_chain_settings_from_config(ctx.config);
  // Every child reads the study's effective config (the run seed included) from one file; a
  // second study in the same folder must be the same study, or its stored evaluations would lie.
  auger::Config effective = ctx.config;
  effective.set_number("run.seed", static_cast<double>(ctx.seed));
  const std::string toml = effective.to_toml();
  const fs::path config_file = fs::absolute(ctx.out_dir / "study_config.toml");
  if (fs::exists(config_file)) {
    if (read_text(config_file) != toml)
      throw auger::InputError(
          fmt::format("{}: this folder holds a study of another configuration or seed (its "
                      "study_config.toml differs); "
                      "resume it with the same config and --seed, or choose another --out",
                      ctx.out_dir.string()));
  } else if (mpi_rank() == 0) {
    auger::write_file_atomic(config_file, toml);
  }
  s.auger_exe = executable_directory() / "auger";
  if (!fs::exists(s.auger_exe))
    throw auger::RunError("optimize: " + s.auger_exe.string() +
                          " is missing (built beside auger-optimize)");
  s.config_file = config_file;
  s.work_dir = fs::absolute(ctx.out_dir / "evaluations");
  s.extra_dem_sets = {"output.paraview=false"};
  s.dem_threads = 1;
  s.write_vtu = false;
  DrillChainEvaluator evaluator(s);

  StudyOptions options;
  options.threads = ctx.threads;
  options.seed = ctx.seed;
  options.quiet = ctx.quiet;
  options.store = ctx.out_dir / "evaluations.json";
  json summary = run_study(ctx.config, evaluator, options);
  if (summary.is_null()) return json(json::value_t::discarded);  // an MPI worker rank
  if (summary.value("evaluations_failed", 0) == summary.value("evaluations", 0)) {
    std::string first = "none was run";
    std::ifstream in(options.store);
    if (in) {
      const json store = json::parse(in, nullptr, false);
      if (store.is_object() && !store.value("evaluations", json::array()).empty())
        first = store["evaluations"][0].value("error", std::string("?"));
    }
    throw auger::RunError(
        fmt::format("optimize: every evaluation failed (stored in {}); the first: {}",
                    options.store.string(), first));
  }
  summary["study_wall_s"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  summary["objective"] = s.objective;
  summary["evaluation_set"] = s.evaluation_sets;
  summary["hole_depth_m"] = s.hole_depth_m;
  summary["evaluation_depth_m"] = s.evaluation_depth_m;

  // The optimum again, with the full-fidelity chain (no optimize.evaluation reductions) and its
  // ParaView series: the answer is what the full model says at the optimum, not the surrogate.
  if (ctx.config.boolean("optimize.verify_optimum") && summary["power_w"].is_number()) {
    DrillChainSettings full = s;
    full.evaluation_sets.clear();
    full.evaluation_depth_m = s.hole_depth_m;
    full.extra_dem_sets.clear();
    full.work_dir = fs::absolute(ctx.out_dir / "optimum");
    full.dem_threads = ctx.threads;
    full.write_vtu = true;
    DrillChainEvaluator verifier(full);
    Eigen::VectorXd x(5);
    int i = 0;
    for (const auto& name : auger_design_variable_names())
      x(i++) = summary["optimum"][name].get<double>();
    summary["verified"] = verify_point(verifier, x, ctx.out_dir / "optimum" / "evaluation.json");
  }
  summary["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_study_report(ctx.out_dir, summary, options.store);
  return summary;
}

json optimize_run(auger::app::RunContext& ctx, const auger::app::OptimizeOptions& o) {
  return o.table.empty() ? drill_study(ctx) : table_study(ctx, o.table);
}

}  // namespace

AUGER_COMMAND("optimize", auger::app::kOptimizeHelp, 60,
              [](CLI::App& sub, auger::app::Leaves& leaves) {
                auger::app::setup_optimize_command(sub, leaves, optimize_run);
              });
