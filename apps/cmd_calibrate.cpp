// `auger calibrate [CONFIG]`: the seed paper's calibration workflow (calibrate/workflow.hpp) on
// the DEM virtual repose test (dem/scenario_repose.hpp). calibrate/ stays DEM-free; this file
// wires the two together.
#if defined(HAVE_AUGER_CALIBRATE) && defined(HAVE_AUGER_DEM)
#include <spdlog/spdlog.h>

#include "apps/command.hpp"
#include "calibrate/workflow.hpp"
#include "dem/scenario_repose.hpp"

namespace {

nlohmann::json calibrate(auger::app::RunContext& ctx) {
  using namespace auger;
  const calibrate::WorkflowSettings settings = calibrate::read_workflow_settings(ctx.config, ctx.seed);
  // One DEM repose run per call, without per-run files (the store keeps the result).
  const calibrate::VirtualTest repose = [](const calibrate::RunRequest& req) {
    const dem::ReposeRun r = dem::simulate_repose(*req.config, req.seed, req.threads, /*quiet=*/true);
    if (r.standing_face)
      spdlog::info("calibrate: seed {}: standing face ({:.1f}°, {:.0f} % flowed out)", req.seed, r.angle.angle_deg,
                   100 * r.outflow_fraction);
    return r.angle.angle_deg;
  };
  const calibrate::WorkflowResult result = calibrate::run_workflow(ctx.config, settings, repose, ctx.out_dir);
  return calibrate::workflow_json(settings, result);
}

}  // namespace

AUGER_COMMAND("calibrate", "calibrate the soil contact parameters on the virtual repose test", 30,
              [](CLI::App& sub, auger::app::Leaves& leaves) { leaves.add(&sub, "calibrate", calibrate); });
#endif
