// `auger bench bed`: the peer soil-bed case of bench/peers (the built-in [bed] section), timed
// the same way as LAMMPS/LIGGGHTS report it: particles × timed steps / wall time of the timed
// phase. Nothing but summary.json is written.
#ifdef HAVE_AUGER_DEM
#include <fmt/format.h>

#include "apps/command.hpp"
#include "dem/scenarios.hpp"

namespace {
nlohmann::json bench_bed(auger::app::RunContext& ctx) {
  auger::dem::ScenarioOptions opt;
  opt.threads = ctx.threads;
  opt.seed = ctx.seed;
  opt.quiet = ctx.quiet;
  const auto r = auger::dem::run_bed(ctx.config, opt);
  if (!ctx.json)
    fmt::print("auger    threads={} particles={} particle_steps_per_s={:.3e} bytes_per_particle={:.0f}\n", ctx.threads,
               r.particles, r.particle_steps_per_s, r.bytes_per_particle);
  return {{"particles", r.particles},
          {"steps", r.timed_steps},
          {"settle_steps", r.settle_steps},
          {"particle_steps_per_s", r.particle_steps_per_s},
          {"timed_wall_s", r.timed_wall_s},
          {"settle_wall_s", r.settle_wall_s},
          {"bytes_per_particle", r.bytes_per_particle},
          {"mean_contacts", r.mean_contacts},
          {"neighbor_rebuilds", r.rebuilds}};
}
}  // namespace

AUGER_COMMAND("bench", "whole-run benchmarks (bed: the peer soil-bed case)", 70,
              [](CLI::App& sub, auger::app::Leaves& leaves) {
                sub.require_subcommand(1);
                CLI::App* bed = sub.add_subcommand("bed", "the settled soil bed of bench/peers, timed phase");
                leaves.add(bed, "bench bed", bench_bed);
              });
#endif
