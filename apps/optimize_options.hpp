#pragma once
// The options of `auger optimize`, shared by the `auger` front (apps/cmd_optimize.cpp, which hands
// the command line on to the auger-optimize executable) and auger-optimize itself
// (apps/optimize/cmd_optimize_study.cpp), so both parse exactly the same command line.
#include <memory>
#include <string>

#include "apps/command.hpp"

namespace auger::app {

struct OptimizeOptions {
  std::string table;  // --table CSV: the seed paper's Table 11 form instead of DEM + FEM runs
};

inline void setup_optimize_command(
    CLI::App& sub, Leaves& leaves,
    const std::function<nlohmann::json(RunContext&, const OptimizeOptions&)>& run) {
  auto o = std::make_shared<OptimizeOptions>();
  sub.add_option("--table", o->table,
                 "optimise on measured or published runs instead (CSV with speed_rpm, feed_m_s, "
                 "max_torque_nm, "
                 "e.g. the seed paper's data/seed-paper/table11_torque_runs.csv)")
      ->check(CLI::ExistingFile);
  leaves.add(&sub, "optimize", [o, run](RunContext& ctx) { return run(ctx, *o); });
}

inline constexpr const char* kOptimizeHelp =
    "design study: speed, feed and blade geometry for minimum power under stress, wear and time "
    "limits";

}  // namespace auger::app
