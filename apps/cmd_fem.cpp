// `auger fem [CONFIG]`: stress in the default blade under the uniform test load ([fem]).
// Runs unchanged under `mpirun -np K`: every rank solves its part; rank 0 alone prints and
// reports (the other ranks are made quiet and write the same summary into rank 0's folder).
#ifdef HAVE_AUGER_FEM
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>

#include "apps/command.hpp"
#include "fem/elasticity.hpp"

namespace {
nlohmann::json fem_run(auger::app::RunContext& ctx) {
  namespace fem = auger::fem;
  const fem::ParallelInfo mpi = fem::parallel_info();
  if (mpi.rank != 0) {
    ctx.json = false;
    ctx.quiet = true;
    spdlog::set_level(spdlog::level::warn);
  }
  // Rank 0's output folder for everyone (the default name holds a timestamp).
  const std::filesystem::path out = fem::broadcast_from_root(ctx.out_dir.string());
  if (mpi.rank != 0 && out != ctx.out_dir) {
    std::error_code ec;
    std::filesystem::remove(ctx.out_dir, ec);  // the empty folder make_context created
    ctx.out_dir = out;
  }
  fem::ElasticityParameters p = fem::read_parameters(ctx.config);
  if (ctx.config.boolean("fem.write_vtu")) p.output_dir = ctx.out_dir;
  const auto& blade = std::get<fem::BladeGeometry>(p.shape);
  spdlog::info("fem: blade r {}–{} mm, pitch {} mm, t {} mm, {} turns; Q{} on {} rank(s), {} Pa on the {} face",
               blade.r_inner_m * 1e3, blade.r_outer_m * 1e3, blade.pitch_m * 1e3, blade.thickness_m * 1e3,
               blade.turns, p.element_degree, mpi.size, p.pressure_pa,
               p.pressure_face == fem::Face::upper ? "upper" : "lower");
  const fem::ElasticityResult r = fem::solve_elasticity(p);
  spdlog::info("fem: {} DoFs, {} CG iterations, max von Mises {:.4g} MPa, max |u| {:.4g} mm, safety factor {:.3g}",
               r.dofs, r.solver_iterations, r.max_von_mises_pa * 1e-6, r.max_displacement_m * 1e3, r.safety_factor);
  nlohmann::json timings = nlohmann::json::object();
  for (const auto& [name, s] : r.timings_s) timings[name] = s;
  nlohmann::json files = nlohmann::json::array();
  for (const auto& f : r.files) files.push_back(f.filename().string());
  nlohmann::json j{
      {"dofs", r.dofs},
      {"cells", r.cells},
      {"ranks", r.ranks},
      {"max_von_mises_pa", r.max_von_mises_pa},
      {"max_von_mises_at_m", {r.max_von_mises_at.x(), r.max_von_mises_at.y(), r.max_von_mises_at.z()}},
      {"max_displacement_m", r.max_displacement_m},
      {"safety_factor", r.safety_factor},
      {"required_safety_factor", r.required_safety_factor},
      {"safety_factor_ok", r.safety_factor >= r.required_safety_factor},
      {"clamp_force_n", {r.clamp_force_n.x(), r.clamp_force_n.y(), r.clamp_force_n.z()}},
      {"cg_iterations", r.solver_iterations},
      {"cg_relative_residual", r.solver_residual},
      {"preconditioner", p.preconditioner},
      {"element_degree", p.element_degree},
      {"timings_s", timings},
      {"files", files},
  };
  if (!ctx.json && mpi.rank == 0)
    fmt::print("blade: {} DoFs on {} rank(s); max von Mises {:.4g} MPa; max displacement {:.4g} mm; "
               "safety factor {:.3g} (required {:.3g})\n",
               r.dofs, r.ranks, r.max_von_mises_pa * 1e-6, r.max_displacement_m * 1e3, r.safety_factor,
               r.required_safety_factor);
  return j;
}
}  // namespace

AUGER_COMMAND("fem", "blade stress (deal.II FEM) under the uniform test load of [fem]", 50,
              [](CLI::App& sub, auger::app::Leaves& leaves) { leaves.add(&sub, "fem", fem_run); });
#endif
