// `auger bench bed`: the peer soil-bed case of bench/peers (the built-in [bed] section), timed
// the same way as LAMMPS/LIGGGHTS report it: particles × timed steps / wall time of the timed
// phase. `auger bench drill`: the drilling phase of the drill case of the config (the default
// [drill] case: Ø80 mm auger, 200 rpm, 0.05 m/s, 80 mm deep in the Ø200 mm bed), the bed from the
// bed cache (made first when missing, timed apart), no output but the summary. Nothing but
// summary.json is written.
#ifdef HAVE_AUGER_DEM
#include <fmt/format.h>

#include "apps/command.hpp"
#include "dem/scenario_drill.hpp"
#include "dem/scenarios.hpp"

namespace {
nlohmann::json bench_bed(auger::app::RunContext& ctx) {
  auger::dem::ScenarioOptions opt;
  opt.threads = ctx.threads;
  opt.seed = ctx.seed;
  opt.quiet = ctx.quiet;
  const auto r = auger::dem::run_bed(auger::dem::read_bed(ctx.config), opt);
  if (!ctx.json)
    fmt::print(
        "auger    threads={} particles={} particle_steps_per_s={:.3e} bytes_per_particle={:.0f}\n",
        ctx.threads, r.particles, r.particle_steps_per_s, r.bytes_per_particle);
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
nlohmann::json bench_drill(auger::app::RunContext& ctx) {
  auger::dem::ScenarioOptions opt;
  opt.threads = ctx.threads;
  opt.seed = ctx.seed;
  opt.quiet = ctx.quiet;  // no out_dir: nothing is written but the summary
  const auto r = auger::dem::simulate_drill(auger::dem::read_drill(ctx.config), opt);
  nlohmann::json phases = nlohmann::json::object();
  for (int p = 0; p < auger::dem::kDrillPhases; ++p) {
    const auto& t = r.phases[static_cast<std::size_t>(p)];
    if (t.steps == 0) continue;
    phases[auger::dem::drill_phase_name(static_cast<auger::dem::DrillPhase>(p))] = {
        {"steps", t.steps},
        {"wall_s", t.wall_s},
        {"particle_steps_per_s",
         static_cast<double>(r.spheres) * static_cast<double>(t.steps) / t.wall_s}};
  }
  if (!ctx.json)
    fmt::print(
        "auger drill threads={} spheres={} steps={} wall_s={:.2f} particle_steps_per_s={:.3e} (bed "
        "{})\n",
        ctx.threads, r.spheres, r.steps, r.wall_s, r.particle_steps_per_s,
        r.bed_from_cache ? "from the cache" : fmt::format("made in {:.1f} s", r.bed_wall_s));
  return {{"particles", r.particles},
          {"spheres", r.spheres},
          {"steps", r.steps},
          {"time_step_s", r.time_step_s},
          {"particle_steps_per_s", r.particle_steps_per_s},
          {"drill_wall_s", r.wall_s},
          {"bed_wall_s", r.bed_wall_s},
          {"bed_from_cache", r.bed_from_cache},
          {"bed_csv", r.bed_csv.string()},
          {"phases", phases}};
}
}  // namespace

AUGER_COMMAND("bench",
              "whole-run benchmarks (bed: the peer soil-bed case; drill: the default drilling run)",
              70, [](CLI::App& sub, auger::app::Leaves& leaves) {
                sub.require_subcommand(1);
                CLI::App* bed =
                    sub.add_subcommand("bed", "the settled soil bed of bench/peers, timed phase");
                leaves.add(bed, "bench bed", bench_bed);
                CLI::App* drill = sub.add_subcommand(
                    "drill",
                    "the drilling phase of the [drill] case (bed from the cache), timed per phase");
                leaves.add(drill, "bench drill", bench_drill);
              });
#endif
