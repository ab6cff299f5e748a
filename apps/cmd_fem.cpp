// `auger fem [CONFIG] [--loads RUN_DIR]`: stress in the blade under the uniform test load of
// [fem], or under the soil loads of a drilling run (its drill_loads.h5), mapped conservatively
// onto the FE surface by coupling/; with DEM loads also the Archard wear life of the blade.
// Runs unchanged under `mpirun -np K`: every rank solves its part; rank 0 alone prints and
// reports (the other ranks are made quiet and write the same summary into rank 0's folder).
#ifdef HAVE_AUGER_FEM
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <memory>

#include "apps/command.hpp"
#include "core/error.hpp"
#include "fem/elasticity.hpp"
#ifdef HAVE_AUGER_COUPLING
#include "coupling/force_map.hpp"
#include "coupling/load_window.hpp"
#include "coupling/settings.hpp"
#include "coupling/wear.hpp"
#include "io/hdf5.hpp"
#include "meshes/auger.hpp"
#define AUGER_FEM_DEM_LOADS 1
#endif

namespace {

#ifdef AUGER_FEM_DEM_LOADS
/// The blade's loads from a drilling run folder, in the FE frame, and what they came from.
struct DemLoads {
  auger::coupling::TriangleLoads window;
  auger::coupling::WindowChoice choice;
  auger::fem::BladeGeometry blade;  // the geometry the run drilled with
  double flight_z_start_m = 0;      // DEM frame (tip at z = 0) to FE frame (flight starts at z = 0)
  std::size_t blade_triangles = 0;
  std::string window_name;
};

std::vector<Eigen::Vector3d> vectors(const std::vector<double>& flat, const std::string& what,
                                     const std::filesystem::path& file) {
  if (flat.size() % 3 != 0) {
    throw auger::InputError(fmt::format("{}: dataset '{}' has {} values: expected 3 per triangle",
                                        file.string(), what, flat.size()));
  }
  std::vector<Eigen::Vector3d> out(flat.size() / 3);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = {flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]};
  return out;
}

/// Read `run_dir`/drill_loads.h5 (written by `auger run` with scenario.kind = "drill"): the
/// per-triangle force series on the auger in its own frame, kept for the flight triangles only.
DemLoads read_dem_loads(const std::filesystem::path& run_dir, const auger::Config& cfg) {
  namespace cp = auger::coupling;
  const std::filesystem::path file = run_dir / "drill_loads.h5";
  if (!std::filesystem::is_regular_file(file)) {
    throw auger::InputError(fmt::format("{}: --loads: no drill_loads.h5 in this folder: expected the output "
                                        "folder of a drilling run (auger run with scenario.kind = \"drill\")",
                                        run_dir.string()));
  }
  DemLoads d;
  // The FE blade must be the blade that drilled: take [auger] from the run's stored config.
  const auger::Config run_cfg =
      auger::Config::from_string(auger::io::read_string_attribute(file, "config_toml"), file.string());
  d.blade = auger::fem::read_blade(run_cfg);
  d.flight_z_start_m = auger::meshes::read_auger(run_cfg).helicoid().z_start_m;

  const auto centroid = vectors(auger::io::read_array(file, "triangles/centroid_m"), "triangles/centroid_m", file);
  const auto area = auger::io::read_array(file, "triangles/area_m2");
  const auto part = auger::io::read_array(file, "triangles/part");
  const auto wear = auger::io::read_array(file, "triangles/wear_volume_m3");
  const auto time = auger::io::read_array(file, "loads/time_s");
  const auto force = vectors(auger::io::read_array(file, "loads/force_n"), "loads/force_n", file);
  const std::size_t n = centroid.size();
  if (area.size() != n || part.size() != n || wear.size() != n || time.empty() || force.size() != n * time.size()) {
    throw auger::InputError(fmt::format("{}: per-triangle datasets disagree in size ({} triangles, {} samples, "
                                        "{} forces): expected one entry per triangle and sample",
                                        file.string(), n, time.size(), force.size()));
  }
  cp::LoadSeries s;
  s.time_s = time;
  s.force.resize(time.size());
  const Eigen::Vector3d shift(0, 0, d.flight_z_start_m);
  for (std::size_t tri = 0; tri < n; ++tri) {
    if (static_cast<int>(part[tri]) != auger::meshes::kFlight) continue;
    s.centroid.push_back(centroid[tri] - shift);
    s.area_m2.push_back(area[tri]);
    s.wear_volume_m3.push_back(wear[tri]);
    for (std::size_t k = 0; k < time.size(); ++k) s.force[k].push_back(force[k * n + tri]);
  }
  d.blade_triangles = s.centroid.size();
  if (d.blade_triangles == 0) {
    throw auger::InputError(fmt::format("{}: no flight triangles (part {}) in the run: expected a parametric auger",
                                        file.string(), auger::meshes::kFlight));
  }
  s.check();
  const cp::CouplingSettings c = cp::read_coupling(cfg);
  const Eigen::Vector3d axis_point = Eigen::Vector3d::Zero(), axis_dir(0, 0, 1);
  d.choice = cp::choose_window(s, axis_point, axis_dir, c.window_start_s, c.window_end_or_inf());
  d.window = cp::select_window(s, c.load_window, axis_point, axis_dir, c.window_start_s, c.window_end_or_inf());
  d.window_name = cp::to_string(c.load_window);
  return d;
}

bool same_blade(const auger::fem::BladeGeometry& a, const auger::fem::BladeGeometry& b) {
  const auto close = [](double x, double y) { return std::abs(x - y) <= 1e-12 * std::max(1.0, std::abs(x)); };
  return close(a.r_inner_m, b.r_inner_m) && close(a.r_outer_m, b.r_outer_m) && close(a.pitch_m, b.pitch_m) &&
         close(a.thickness_m, b.thickness_m) && close(a.turns, b.turns);
}
#endif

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
#ifdef AUGER_FEM_DEM_LOADS
  std::unique_ptr<DemLoads> dem;
  if (!loads_dir.empty()) {
    dem = std::make_unique<DemLoads>(read_dem_loads(loads_dir, ctx.config));
    if (!same_blade(std::get<fem::BladeGeometry>(p.shape), dem->blade)) {
      spdlog::warn("fem: the blade of [auger] differs from the one the run drilled with; using the run's");
    }
    p.shape = dem->blade;
    p.pressure_pa = 0;  // the soil loads replace the uniform test load
  }
#else
  if (!loads_dir.empty()) throw auger::InputError("--loads: this build has no coupling module");
#endif
  const auto& blade = std::get<fem::BladeGeometry>(p.shape);
  spdlog::info("fem: blade r {}–{} mm, pitch {} mm, t {} mm, {} turns; Q{} on {} rank(s), {} Pa on the {} face",
               blade.r_inner_m * 1e3, blade.r_outer_m * 1e3, blade.pitch_m * 1e3, blade.thickness_m * 1e3,
               blade.turns, p.element_degree, mpi.size, p.pressure_pa,
               p.pressure_face == fem::Face::upper ? "upper" : "lower");
  fem::BladeModel model(p);
#ifdef AUGER_FEM_DEM_LOADS
  if (dem) {
    namespace cp = auger::coupling;
    const fem::FeSurface fs = model.loaded_surface();
    const cp::FeSurface surface{fs.nodes, fs.quads};
    const cp::ForceMapping m = cp::map_forces(dem->window, surface, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 1));
    const double f_scale = std::max(m.dem.force.norm(), 1e-300), m_scale = std::max(m.dem.moment.norm(), 1e-300);
    const cp::CouplingSettings c = cp::read_coupling(ctx.config);
    const cp::WearLife life = cp::wear_life(dem->window, c.holes_per_run, c.wear_allowance_m);
    spdlog::info("fem: {} window of {} flight triangles (peak torque {:.4g} N m at {:.3f} s): total force {:.4g} N, "
                 "torque {:.4g} N m; mapped onto {} faces, farthest load point {:.3g} mm from the FE surface",
                 dem->window_name, dem->blade_triangles, dem->choice.peak_torque_nm, dem->choice.peak_time_s,
                 m.dem.force.norm(), m.dem_torque_nm, m.loaded_faces, m.max_projection_distance_m * 1e3);
    coupling_json = {
        {"loads_dir", loads_dir},
        {"load_window", dem->window_name},
        {"peak_torque_time_s", dem->choice.peak_time_s},
        {"blade_triangles", dem->blade_triangles},
        {"dem_force_n", {m.dem.force.x(), m.dem.force.y(), m.dem.force.z()}},
        {"dem_torque_nm", m.dem_torque_nm},
        {"mapped_force_rel_error", (m.fe.force - m.dem.force).norm() / f_scale},
        {"mapped_moment_rel_error", (m.fe.moment - m.dem.moment).norm() / m_scale},
        {"max_projection_distance_m", m.max_projection_distance_m},
        {"correction_ratio", m.correction_ratio},
        {"loaded_faces", m.loaded_faces},
        {"wear_max_depth_per_hole_m", life.max_depth_per_hole_m},
        {"wear_worst_triangle_centroid_m",
         life.worst_triangle >= 0
             ? nlohmann::json{dem->window.centroid[life.worst_triangle].x(), dem->window.centroid[life.worst_triangle].y(),
                              dem->window.centroid[life.worst_triangle].z()}
             : nlohmann::json(nullptr)},
        {"wear_allowance_m", c.wear_allowance_m},
        {"holes_to_wear_allowance", std::isfinite(life.holes_to_allowance) ? nlohmann::json(life.holes_to_allowance)
                                                                          : nlohmann::json(nullptr)},
    };
    model.set_nodal_forces(m.nodal_force);
  }
#endif
  const fem::ElasticityResult r = model.run();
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
  if (!coupling_json.is_null()) j["coupling"] = coupling_json;
  if (!ctx.json && mpi.rank == 0)
    fmt::print("blade: {} DoFs on {} rank(s); max von Mises {:.4g} MPa; max displacement {:.4g} mm; "
               "safety factor {:.3g} (required {:.3g})\n",
               r.dofs, r.ranks, r.max_von_mises_pa * 1e-6, r.max_displacement_m * 1e3, r.safety_factor,
               r.required_safety_factor);
  return j;
}
}  // namespace

AUGER_COMMAND("fem", "blade stress (deal.II FEM) under the uniform test load of [fem], or the loads of a drilling run", 50,
              [](CLI::App& sub, auger::app::Leaves& leaves) {
                auto loads = std::make_shared<std::string>();
                sub.add_option("--loads", *loads, "output folder of a drilling run: map its blade loads "
                               "([coupling] load_window) onto the blade and report stress and wear life");
                leaves.add(&sub, "fem", [loads](auger::app::RunContext& ctx) { return fem_run(ctx, *loads); });
              });
#endif
