// `auger fem [CONFIG] [--loads RUN_DIR]`: stress in the blade under the uniform test load of
// [fem], or under the soil loads of a drilling run (its drill_loads.h5), mapped conservatively
// onto the FE surface by coupling/; with DEM loads also the Archard wear life of the blade.
// Runs unchanged under `mpirun -np K`: every rank solves its part; rank 0 alone prints and
// reports (the other ranks are made quiet and write the same summary into rank 0's folder).
// The coupling itself (reading the run, surfaces, maps) is coupling/drill_loads.hpp and
// coupling/analysis_maps.hpp; this file wires it to the FE solve.
#if defined(HAVE_AUGER_FEM) && defined(HAVE_AUGER_COUPLING)
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>

#include "apps/command.hpp"
#include "core/error.hpp"
#include "coupling/analysis_maps.hpp"
#include "coupling/drill_loads.hpp"
#include "coupling/force_map.hpp"
#include "coupling/settings.hpp"
#include "coupling/wear.hpp"
#include "fem/elasticity.hpp"
#include "meshes/auger.hpp"

namespace {

namespace cp = auger::coupling;

bool same_blade(const auger::fem::BladeGeometry& a, const auger::fem::BladeGeometry& b) {
  const auto close = [](double x, double y) {
    return std::abs(x - y) <= 1e-12 * std::max(1.0, std::abs(x));
  };
  return close(a.r_inner_m, b.r_inner_m) && close(a.r_outer_m, b.r_outer_m) &&
         close(a.pitch_m, b.pitch_m) && close(a.thickness_m, b.thickness_m) &&
         close(a.turns, b.turns);
}

/// The FE solution's cell stresses as the maps take them.
cp::StressField stress_field(const auger::fem::ElasticityResult& r, double yield_pa) {
  cp::StressField f;
  f.sample_points_1d = r.cell_sample_points_1d;
  f.yield_pa = yield_pa;
  f.required_safety_factor = r.required_safety_factor;
  for (const auto& c : r.cell_stress)
    f.cells.push_back({c.width_lo_m, c.width_hi_m, c.along_lo, c.along_hi, c.max_von_mises_pa,
                       c.at_m, c.samples_1d, c.sample_max_pa});
  return f;
}

nlohmann::json fem_run(auger::app::RunContext& ctx, const std::string& loads_dir) {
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
  nlohmann::json coupling_json;
  const cp::CouplingSettings c = cp::read_coupling(ctx.config);
  std::unique_ptr<cp::BladeLoads> dem;
  cp::DemFields dem_fields_of;
  // The helicoid of the blade in use (the maps' geometry).
  auger::meshes::HelicoidParam helicoid;
  if (!loads_dir.empty()) {
    dem = std::make_unique<cp::BladeLoads>(cp::read_blade_loads(loads_dir, c));
    const fem::BladeGeometry run_blade = fem::blade_geometry(dem->blade);
    if (!same_blade(std::get<fem::BladeGeometry>(p.shape), run_blade)) {
      spdlog::warn(
          "fem: the blade of [auger] differs from the one the run drilled with; using the run's");
    }
    p.shape = run_blade;
    p.pressure_pa = 0;  // the soil loads replace the uniform test load
    helicoid = dem->blade;
    dem_fields_of = cp::dem_fields(*dem, c.holes_per_run);
    if (!p.output_dir.empty()) {
      if (mpi.rank == 0) cp::write_dem_vtp(p.output_dir / "dem_loads.vtp", *dem, dem_fields_of);
      p.extra_pvd_files.push_back("dem_loads.vtp");
    }
  } else {
    helicoid = auger::meshes::read_auger(ctx.config).helicoid();
  }
  const auto& blade = std::get<fem::BladeGeometry>(p.shape);
  spdlog::info(
      "fem: blade r {}–{} mm, pitch {} mm, t {} mm, {} turns; Q{} on {} rank(s), {} Pa on the {} "
      "face",
      blade.r_inner_m * 1e3, blade.r_outer_m * 1e3, blade.pitch_m * 1e3, blade.thickness_m * 1e3,
      blade.turns, p.element_degree, mpi.size, p.pressure_pa,
      p.pressure_face == fem::Face::upper ? "upper" : "lower");
  fem::BladeModel model(p);
  if (dem) {
    const fem::FeSurface fs = model.loaded_surface();
    const cp::FeSurface surface{fs.nodes, fs.quads};
    const cp::ForceMapping m =
        cp::map_forces(dem->window, surface, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 1));
    const double f_scale = std::max(m.dem.force.norm(), 1e-300),
                 m_scale = std::max(m.dem.moment.norm(), 1e-300);
    const cp::WearLife life = cp::wear_life(dem->window, c.holes_per_run, c.wear_allowance_m);
    spdlog::info(
        "fem: {} window of {} flight triangles (peak torque {:.4g} N m at {:.3f} s): total force "
        "{:.4g} N, "
        "torque {:.4g} N m; mapped onto {} faces, farthest load point {:.3g} mm from the FE "
        "surface",
        dem->window_name, dem->triangles(), dem->choice.peak_torque_nm, dem->choice.peak_time_s,
        m.dem.force.norm(), m.dem_torque_nm, m.loaded_faces, m.max_projection_distance_m * 1e3);
    coupling_json = {
        {"loads_dir", loads_dir},
        {"load_window", dem->window_name},
        {"peak_torque_time_s", dem->choice.peak_time_s},
        {"blade_triangles", dem->triangles()},
        {"dem_force_n", {m.dem.force.x(), m.dem.force.y(), m.dem.force.z()}},
        {"dem_torque_nm", m.dem_torque_nm},
        {"mapped_force_rel_error", (m.fe.force - m.dem.force).norm() / f_scale},
        {"mapped_moment_rel_error", (m.fe.moment - m.dem.moment).norm() / m_scale},
        {"max_projection_distance_m", m.max_projection_distance_m},
        {"correction_ratio", m.correction_ratio},
        {"loaded_faces", m.loaded_faces},
        {"wear_max_depth_per_hole_m", life.max_depth_per_hole_m},
        {"wear_worst_triangle_centroid_m",
         life.worst_triangle >= 0 ? nlohmann::json{dem->window.centroid[life.worst_triangle].x(),
                                                   dem->window.centroid[life.worst_triangle].y(),
                                                   dem->window.centroid[life.worst_triangle].z()}
                                  : nlohmann::json(nullptr)},
        {"wear_worst_triangle_at_helix",
         life.worst_triangle >= 0
             ? cp::helix_json(dem->window.centroid[life.worst_triangle], dem->blade.pitch_m)
             : nlohmann::json(nullptr)},
        {"wear_allowance_m", c.wear_allowance_m},
        {"holes_to_wear_allowance", std::isfinite(life.holes_to_allowance)
                                        ? nlohmann::json(life.holes_to_allowance)
                                        : nlohmann::json(nullptr)},
    };
    model.set_nodal_forces(m.nodal_force);
  }
  const fem::ElasticityResult r = model.run();
  spdlog::info(
      "fem: {} DoFs, {} CG iterations, max von Mises {:.4g} MPa, max |u| {:.4g} mm, safety factor "
      "{:.3g}",
      r.dofs, r.solver_iterations, r.max_von_mises_pa * 1e-6, r.max_displacement_m * 1e3,
      r.safety_factor);
  // Maps of where stress (and with DEM loads wear and pressure) peak, drawn by rank 0.
  nlohmann::json maps = nlohmann::json::object();
  const auto maps_start = std::chrono::steady_clock::now();
  if (ctx.config.boolean("fem.write_maps") && mpi.rank == 0) {
    const std::string mesh_text =
        fmt::format("Q{} FE, {} cells, {} DoFs", p.element_degree, r.cells, r.dofs);
    std::string subtitle =
        fmt::format("uniform {:.4g} kPa on the {} face; {}", p.pressure_pa * 1e-3,
                    p.pressure_face == fem::Face::upper ? "upper" : "lower", mesh_text);
    if (dem) {
      std::filesystem::path run = std::filesystem::path(loads_dir).lexically_normal();
      if (run.filename().empty()) run = run.parent_path();
      subtitle = fmt::format("loads of run {}, {} window (torque {:.3g} N m at t = {:.3f} s); {}",
                             run.filename().string(), dem->window_name, dem->choice.peak_torque_nm,
                             dem->choice.peak_time_s, mesh_text);
    }
    maps = cp::write_stress_maps(ctx.out_dir, stress_field(r, p.steel.yield_strength_pa), helicoid,
                                 subtitle);
    if (dem) maps.update(cp::write_dem_maps(ctx.out_dir, *dem, dem_fields_of, subtitle));
  }
  const double maps_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - maps_start).count();
  nlohmann::json timings = nlohmann::json::object();
  for (const auto& [name, s] : r.timings_s) timings[name] = s;
  if (!maps.empty()) timings["maps"] = maps_s;
  nlohmann::json files = nlohmann::json::array();
  for (const auto& f : r.files) files.push_back(f.filename().string());
  for (const auto& [kind, m] : maps.items()) files.push_back(m["file"]);
  if (!p.extra_pvd_files.empty()) files.push_back("dem_loads.vtp");
  nlohmann::json j{
      {"dofs", r.dofs},
      {"cells", r.cells},
      {"ranks", r.ranks},
      {"max_von_mises_pa", r.max_von_mises_pa},
      {"max_von_mises_at_m",
       {r.max_von_mises_at.x(), r.max_von_mises_at.y(), r.max_von_mises_at.z()}},
      {"max_von_mises_at_helix", cp::helix_json(r.max_von_mises_at, blade.pitch_m)},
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
  if (!coupling_json.is_null()) j["coupling"] = coupling_json;
  if (!maps.empty()) j["maps"] = maps;
  if (!ctx.json && mpi.rank == 0)
    fmt::print(
        "blade: {} DoFs on {} rank(s); max von Mises {:.4g} MPa; max displacement {:.4g} mm; "
        "safety factor {:.3g} (required {:.3g})\n",
        r.dofs, r.ranks, r.max_von_mises_pa * 1e-6, r.max_displacement_m * 1e3, r.safety_factor,
        r.required_safety_factor);
  return j;
}
}  // namespace

AUGER_COMMAND("fem",
              "blade stress (deal.II FEM) under the uniform test load of [fem], or the loads of a "
              "drilling run",
              50, [](CLI::App& sub, auger::app::Leaves& leaves) {
                auto loads = std::make_shared<std::string>();
                sub.add_option(
                    "--loads", *loads,
                    "output folder of a drilling run: map its blade loads "
                    "([coupling] load_window) onto the blade and report stress and wear life");
                leaves.add(&sub, "fem",
                           [loads](auger::app::RunContext& ctx) { return fem_run(ctx, *loads); });
              });
#endif
