// `auger run [CONFIG]`: one DEM scenario, dispatched on scenario.kind (CLI.md).
#ifdef HAVE_AUGER_DEM
#include "apps/command.hpp"
#include "dem/scenarios.hpp"

namespace {
nlohmann::json run(auger::app::RunContext& ctx) {
  auger::dem::ScenarioOptions opt;
  opt.threads = ctx.threads;
  opt.seed = ctx.seed;
  opt.quiet = ctx.quiet;
  opt.out_dir = ctx.out_dir;
  return auger::dem::run_scenario(ctx.config, opt);
}
}  // namespace

AUGER_COMMAND("run", "run one DEM scenario (scenario.kind: bed, impact, repose, drill, cone)", 10,
              [](CLI::App& sub, auger::app::Leaves& leaves) { leaves.add(&sub, "run", run); });
#endif
