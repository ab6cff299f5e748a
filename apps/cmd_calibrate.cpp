// `auger calibrate [CONFIG]`: the seed paper's calibration workflow (calibrate/workflow.hpp) on
// the DEM virtual repose test (dem/scenario_repose.hpp) and, with calibrate.responses containing
// "cone_index", the virtual cone penetrometer (dem/scenario_cone.hpp). calibrate/ stays DEM-free;
// this file wires the two together.
#if defined(HAVE_AUGER_CALIBRATE) && defined(HAVE_AUGER_DEM)
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "apps/command.hpp"
#include "calibrate/workflow.hpp"
#include "core/error.hpp"
#include "dem/scenario_cone.hpp"
#include "dem/scenario_repose.hpp"

namespace {

nlohmann::json calibrate(auger::app::RunContext& ctx) {
  using namespace auger;
  const calibrate::WorkflowSettings settings =
      calibrate::read_workflow_settings(ctx.config, ctx.seed);
  // One DEM run per call, without per-run files (the store keeps the result): the repose angle,
  // or the mean cone index over calibrate.cone.window_min_m … window_max_m of base depth (the
  // workflow has applied calibrate.cone.set to the request's config).
  // Each run's settings are read once from the config the workflow made for it.
  const calibrate::VirtualTest test =
      [&settings](const calibrate::RunRequest& req) -> calibrate::RunOutput {
    if (req.response == "cone_index") {
      dem::ScenarioOptions opt;
      opt.threads = req.threads;
      opt.seed = req.seed;
      opt.quiet = true;
      const dem::ConeResult r = dem::simulate_cone(dem::read_cone(*req.config), opt);
      const double lo = settings.cone_window_min_m;
      const double hi = settings.cone_window_max_m;
      double sum = 0;
      int n = 0;
      for (const auto& smp : r.samples)
        if (smp.base_depth_m >= lo - 1e-12 && smp.base_depth_m <= hi + 1e-12)
          sum += smp.cone_index_kpa, ++n;
      if (n == 0)
        throw RunError(
            fmt::format("calibrate: seed {}: no cone-index sample between base depths {} and {} m",
                        req.seed, lo, hi));
      return {sum / n, r.time_step_s};
    }
    const dem::ReposeRun r =
        dem::simulate_repose(dem::read_repose(*req.config), req.seed, req.threads, /*quiet=*/true);
    if (r.standing_face)
      spdlog::info("calibrate: seed {}: standing face ({:.1f}°, {:.0f} % flowed out)", req.seed,
                   r.angle.angle_deg, 100 * r.outflow_fraction);
    return {r.angle.angle_deg, r.time_step_s};
  };
  const calibrate::WorkflowResult result =
      calibrate::run_workflow(ctx.config, settings, test, ctx.out_dir);
  return calibrate::workflow_json(settings, result);
}

}  // namespace

AUGER_COMMAND(
    "calibrate",
    "calibrate the soil contact parameters on the virtual repose test (and the cone index)", 30,
    [](CLI::App& sub, auger::app::Leaves& leaves) { leaves.add(&sub, "calibrate", calibrate); });
#endif
