// `auger gap --measured DIR [CONFIG]` and `auger gap selftest [--cases N] [CONFIG]`: sim-to-real
// gap diagnosis of measured drilling data against the DEM drilling scenario (CLI.md,
// gap/README.md). The DEM runs are cached per model in gap.run_cache_dir (keyed by the model
// config, the operating point and the effect settings; "" = OUT/dem-runs), so a rerun resumes and a
// second data set of the same rig reuses the baseline and surrogate runs. The summary reports the
// cost (runs, cache hits, wall time).
#if defined(HAVE_AUGER_GAP) && defined(HAVE_AUGER_DEM)
#include <spdlog/spdlog.h>

#include <chrono>
#include <memory>

#include "apps/command.hpp"
#include "core/error.hpp"
#include "gap/dem_simulator.hpp"
#include "gap/diagnosis.hpp"
#include "gap/measured.hpp"
#include "gap/surrogate.hpp"

namespace {

struct GapCli {
  std::string measured;
  int cases = 10;
};

std::filesystem::path run_cache_dir(const auger::app::RunContext& ctx) {
  const std::string dir = ctx.config.string("gap.run_cache_dir");
  return dir.empty() ? ctx.out_dir / "dem-runs" : std::filesystem::path(dir);
}

auger::gap::DemCaseSimulator make_simulator(const auger::app::RunContext& ctx) {
  return auger::gap::DemCaseSimulator(ctx.config, run_cache_dir(ctx), ctx.threads, ctx.seed,
                                      ctx.quiet);
}

nlohmann::json add_run_counts(nlohmann::json j, const auger::app::RunContext& ctx,
                              const auger::gap::DemCaseSimulator& sim,
                              const auger::gap::SurrogateSimulator* surrogate,
                              std::chrono::steady_clock::time_point t0) {
  j["dem_runs"] = sim.runs();
  j["dem_cache_hits"] = sim.cache_hits();
  j["dem_wall_s"] = sim.dem_wall_s();
  j["run_cache_dir"] = run_cache_dir(ctx).string();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  j["cost"]["dem_runs"] = sim.runs();
  j["cost"]["dem_cache_hits"] = sim.cache_hits();
  j["cost"]["dem_wall_s"] = sim.dem_wall_s();
  j["cost"]["wall_s"] = wall;
  j["cost"]["threads"] = ctx.threads;
  if (surrogate != nullptr)
    j["surrogate"] = {{"levels", surrogate->levels()},
                      {"node_records", surrogate->node_runs()},
                      {"exact_records", surrogate->exact_runs()},
                      {"interpolations", surrogate->interpolations()}};
  return j;
}

/// gap.surrogate.levels >= 2: the soil-effect fits interpolate a grid of DEM runs (surrogate.hpp).
std::unique_ptr<auger::gap::SurrogateSimulator> make_surrogate(const auger::app::RunContext& ctx,
                                                               auger::gap::DemCaseSimulator& sim,
                                                               const auger::gap::GapOptions& opts) {
  const auto levels = static_cast<int>(ctx.config.integer("gap.surrogate.levels", 0, 9));
  if (levels == 0) return nullptr;
  return std::make_unique<auger::gap::SurrogateSimulator>(sim, opts.effects, levels);
}

nlohmann::json run_diagnosis(auger::app::RunContext& ctx, const GapCli& cli) {
  if (cli.measured.empty())
    throw auger::InputError("auger gap: --measured DIR is required (or use `auger gap selftest`)");
  const auto t0 = std::chrono::steady_clock::now();
  const auto data = auger::gap::read_measured(cli.measured);
  auto opts = auger::gap::GapOptions::from_config(ctx.config);
  opts.report_dir = ctx.out_dir;
  auto sim = make_simulator(ctx);
  const auto surrogate = make_surrogate(ctx, sim, opts);
  spdlog::info("gap: {} measured cases from {}", data.cases.size(), cli.measured);
  nlohmann::json j = auger::gap::diagnose(
      data, surrogate ? static_cast<auger::gap::CaseSimulator&>(*surrogate) : sim, opts);
  j["measured"] = cli.measured;
  return add_run_counts(std::move(j), ctx, sim, surrogate.get(), t0);
}

nlohmann::json run_selftest(auger::app::RunContext& ctx, const GapCli& cli) {
  const auto t0 = std::chrono::steady_clock::now();
  auto opts = auger::gap::GapOptions::from_config(ctx.config);
  opts.report_dir = ctx.out_dir;
  auto sim = make_simulator(ctx);
  const auto surrogate = make_surrogate(ctx, sim, opts);
  nlohmann::json j =
      auger::gap::selftest(surrogate ? static_cast<auger::gap::CaseSimulator&>(*surrogate) : sim,
                           cli.cases, ctx.seed, opts);
  return add_run_counts(std::move(j), ctx, sim, surrogate.get(), t0);
}

}  // namespace

AUGER_COMMAND("gap", "sim-to-real gap diagnosis of measured drilling data against the DEM", 70,
              [](CLI::App& sub, auger::app::Leaves& leaves) {
                auto o = std::make_shared<GapCli>();
                sub.add_option(
                    "--measured", o->measured,
                    "folder with conditions.csv + <case>.csv time series, or scalars.csv");
                leaves.add(&sub, "gap",
                           [o](auger::app::RunContext& ctx) { return run_diagnosis(ctx, *o); });
                CLI::App* st = sub.add_subcommand(
                    "selftest", "blind self-test on DEM data with a withheld effect");
                st->add_option("--cases", o->cases, "generated cases (default 10)")
                    ->check(CLI::Range(2, 1000));
                leaves.add(st, "gap selftest",
                           [o](auger::app::RunContext& ctx) { return run_selftest(ctx, *o); });
              });
#endif
