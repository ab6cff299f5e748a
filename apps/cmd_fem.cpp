// `auger fem [CONFIG] [--loads RUN_DIR]`: stress in the blade under the uniform test load of
// [fem], or under the soil loads of a drilling run (its drill_loads.h5), mapped conservatively
// onto the FE surface by coupling/; with DEM loads also the Archard wear life of the blade.
// Runs unchanged under `mpirun -np K`: every rank solves its part; rank 0 alone prints and
// reports (the other ranks are made quiet and write the same summary into rank 0's folder).
#ifdef HAVE_AUGER_FEM
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <array>
#include <chrono>
#include <filesystem>
#include <memory>
#include <numbers>

#include "apps/command.hpp"
#include "core/error.hpp"
#include "fem/elasticity.hpp"
#ifdef HAVE_AUGER_COUPLING
#include "coupling/blade_map.hpp"
#include "coupling/force_map.hpp"
#include "coupling/load_window.hpp"
#include "coupling/settings.hpp"
#include "coupling/wear.hpp"
#include "io/hdf5.hpp"
#include "io/vtk.hpp"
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
  /// The flight triangles (FE frame), in the order of `window`; empty when the run's mesh could
  /// not be rebuilt from its config (the maps then draw tiles of each triangle's area).
  std::vector<std::array<Eigen::Vector3d, 3>> corners;
  std::vector<Eigen::Vector3d> normal;  // outward unit normals (estimated from the surface without corners)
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

/// Unit vectors of the helicoid at a point: normal (+z side), radial, and along the helix.
struct HelixFrame {
  Eigen::Vector3d normal, radial, along;
};
HelixFrame helix_frame(const auger::coupling::HelixPoint& h, double pitch_m) {
  const double c = pitch_m / (2.0 * std::numbers::pi), rho = std::hypot(h.r_m, c);
  const double ct = std::cos(h.theta_rad), st = std::sin(h.theta_rad);
  return {{c * st / rho, -c * ct / rho, h.r_m / rho}, {ct, st, 0}, {-h.r_m * st / rho, h.r_m * ct / rho, c / rho}};
}

/// Which surface of the flight solid a DEM triangle lies on, from the helix coordinates of its
/// centroid: the faces lie at |s| ≈ t/2 (a chord of the curved face at most the chord tolerance
/// inside), the rim and the end faces near the mid-surface (|s| < t/4).
enum class SurfaceKind { upper, lower, rim, end };
SurfaceKind surface_kind(const auger::coupling::HelixPoint& h, const auger::fem::BladeGeometry& b) {
  if (h.s_m >= 0.25 * b.thickness_m) return SurfaceKind::upper;
  if (h.s_m <= -0.25 * b.thickness_m) return SurfaceKind::lower;
  return h.r_m > 0.5 * (b.r_inner_m + b.r_outer_m) && h.theta_rad > 0.02 &&
                 h.theta_rad < 2.0 * std::numbers::pi * b.turns - 0.02
             ? SurfaceKind::rim
             : SurfaceKind::end;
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
  // The triangles themselves (for the maps and the .vtp): the run's auger mesh rebuilt from its
  // config, accepted when every centroid matches the stored one.
  {
    const auger::meshes::AugerMesh parts = auger::meshes::load_auger_parts(run_cfg);
    bool same = parts.mesh.size() == n;
    for (std::size_t tri = 0; same && tri < n; ++tri) same = (parts.mesh.centroid(tri) - centroid[tri]).norm() <= 1e-9;
    if (same) {
      for (std::size_t tri = 0; tri < n; ++tri) {
        if (static_cast<int>(part[tri]) != auger::meshes::kFlight) continue;
        const auto& t = parts.mesh.triangles[tri];
        d.corners.push_back({parts.mesh.vertices[std::size_t(t[0])] - shift, parts.mesh.vertices[std::size_t(t[1])] - shift,
                             parts.mesh.vertices[std::size_t(t[2])] - shift});
        d.normal.push_back(parts.mesh.normal(tri));
      }
    } else {
      // A run made before a change of the mesh builder: only centroids and areas are known. The
      // maps then draw each triangle as a tile of its area around its centroid, and the normals
      // are those of the surface it lies on (upper/lower face, rim, end face).
      spdlog::warn("fem: {}: the auger mesh rebuilt from the run's config ({} triangles) is not the run's ({}); "
                   "wear and pressure maps draw tiles of each triangle's area at its centroid",
                   file.string(), parts.mesh.size(), n);
      for (const auto& x : s.centroid) {
        const auger::coupling::HelixPoint h = auger::coupling::helix_coordinates(x, d.blade.pitch_m);
        const HelixFrame e = helix_frame(h, d.blade.pitch_m);
        const SurfaceKind k = surface_kind(h, d.blade);
        d.normal.push_back(k == SurfaceKind::upper   ? e.normal
                           : k == SurfaceKind::lower ? Eigen::Vector3d(-e.normal)
                           : k == SurfaceKind::rim   ? e.radial
                           : h.theta_rad < std::numbers::pi * d.blade.turns ? Eigen::Vector3d(-e.along)
                                                                            : e.along);
      }
    }
  }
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

#ifdef HAVE_AUGER_COUPLING
namespace cp = auger::coupling;

/// A point of the blade in helix coordinates (r, θ unwrapped from the flight start, offset s).
nlohmann::json helix_json(const Eigen::Vector3d& x, double pitch_m) {
  const cp::HelixPoint h = cp::helix_coordinates(x, pitch_m);
  return {{"r_m", h.r_m}, {"theta_deg", h.theta_rad * 180.0 / std::numbers::pi}, {"s_m", h.s_m}, {"z_m", x.z()}};
}

/// Summary entry of one map: its file and the critical point drawn in it.
nlohmann::json map_json(const std::string& file, const cp::BladeMap& map, const cp::MapPeak& peak, double pitch_m) {
  const cp::MapPatch& q = map.patches[peak.patch];
  const cp::HelixPoint h = cp::helix_coordinates(q.at_m, pitch_m);
  return {{"file", file},
          {"value", peak.value},
          {"at_m", {q.at_m.x(), q.at_m.y(), q.at_m.z()}},
          {"r_m", h.r_m},
          {"theta_deg", h.theta_rad * 180.0 / std::numbers::pi},
          {"z_m", q.at_m.z()},
          {"surface", map.panels[std::size_t(q.panel)].title},
          {"label", peak.label}};
}

/// stress_map.svg and safety_map.svg: the FE cells on the unrolled blade (θ × r), each coloured
/// by its largest von Mises stress through the thickness (the .vtu's cell value).
nlohmann::json write_stress_maps(const std::filesystem::path& dir, const auger::fem::ElasticityResult& r,
                                 const auger::fem::BladeGeometry& blade, double yield_pa, const std::string& subtitle) {
  cp::BladeMap stress;
  stress.title = "von Mises stress in the blade, unrolled (helix angle × radius)";
  stress.subtitle = subtitle;
  stress.x_lo = 0;
  stress.x_hi = 2.0 * std::numbers::pi * blade.turns;
  stress.panels.push_back({"blade: weld to the shaft at r = r_shaft (bottom edge), rim at the top; largest value through the thickness", "r (mm)", blade.r_inner_m,
                           blade.r_outer_m, 1e3});
  stress.value_label = "von Mises stress (MPa)";
  stress.value_unit = "MPa";
  stress.value_display_scale = 1e-6;
  // Each cell drawn as n × n tiles, one per in-plane Gauss–Lobatto position (tile edges half way
  // between the points), so the map resolves the gradient towards the weld within a cell.
  const std::vector<double>& xi = r.cell_sample_points_1d;
  const int n = int(xi.size());
  std::vector<double> edge{0.0};
  for (int i = 0; i + 1 < n; ++i) edge.push_back(0.5 * (xi[std::size_t(i)] + xi[std::size_t(i + 1)]));
  edge.push_back(1.0);
  const double c = blade.pitch_m / (2.0 * std::numbers::pi);
  for (const auto& cell : r.cell_stress) {
    if (cell.samples_1d != n || int(cell.sample_max_pa.size()) != n * n)
      throw auger::RunError("fem maps: cell stress samples do not match the sample points");
    const double dr = cell.width_hi_m - cell.width_lo_m, dth = cell.along_hi - cell.along_lo;
    const cp::HelixPoint peak = cp::helix_coordinates(cell.at_m, blade.pitch_m);
    bool peak_given = false;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        cp::MapPatch q;
        const double r0 = cell.width_lo_m + edge[std::size_t(i)] * dr, r1 = cell.width_lo_m + edge[std::size_t(i + 1)] * dr;
        const double t0 = cell.along_lo + edge[std::size_t(j)] * dth, t1 = cell.along_lo + edge[std::size_t(j + 1)] * dth;
        q.corners = {{t0, r0}, {t1, r0}, {t1, r1}, {t0, r1}};
        q.value = cell.sample_max_pa[std::size_t(i + n * j)];
        if (!peak_given && q.value == cell.max_von_mises_pa) {
          // The tile of the cell's maximum carries its exact point.
          q.mark = {peak.theta_rad, peak.r_m};
          q.at_m = cell.at_m;
          peak_given = true;
        } else {
          const double rr = cell.width_lo_m + xi[std::size_t(i)] * dr, th = cell.along_lo + xi[std::size_t(j)] * dth;
          q.mark = {th, rr};
          q.at_m = {rr * std::cos(th), rr * std::sin(th), c * th};
        }
        stress.patches.push_back(std::move(q));
      }
  }
  cp::BladeMap safety = stress;
  safety.title = fmt::format("Safety factor yield / von Mises (yield {:.0f} MPa, required {:.3g}), blade unrolled", yield_pa * 1e-6,
                             r.required_safety_factor);
  safety.value_label = "safety factor (-)";
  safety.value_unit = "";
  safety.value_display_scale = 1;
  safety.mark_minimum = true;
  double sf_min = std::numeric_limits<double>::infinity();
  for (auto& q : safety.patches) {
    q.value = q.value > 0 ? std::min(yield_pa / q.value, 1e6) : 1e6;
    sf_min = std::min(sf_min, q.value);
  }
  // Colour the range that matters: from the smallest factor to 3 × max(required, smallest).
  safety.colour_hi = 3.0 * std::max(r.required_safety_factor, sf_min);
  nlohmann::json out;
  out["stress"] = map_json("stress_map.svg", stress, cp::write_blade_map(dir / "stress_map.svg", stress), blade.pitch_m);
  out["safety"] = map_json("safety_map.svg", safety, cp::write_blade_map(dir / "safety_map.svg", safety), blade.pitch_m);
  return out;
}
#endif

#ifdef AUGER_FEM_DEM_LOADS
/// Per-triangle fields of the DEM window: wear depth per hole (m) and normal pressure |F·n|/A (Pa).
struct DemFields {
  std::vector<double> wear_per_hole_m, pressure_pa;
};
DemFields dem_fields(const DemLoads& d, double holes_per_run) {
  DemFields f;
  const auto depth = cp::wear_depth_m(d.window);
  for (std::size_t i = 0; i < d.window.size(); ++i) {
    f.wear_per_hole_m.push_back(depth[i] / holes_per_run);
    const double a = d.window.area_m2[i];
    f.pressure_pa.push_back(a > 0 && !d.normal.empty() ? std::abs(d.window.force[i].dot(d.normal[i])) / a : 0.0);
  }
  return f;
}

/// dem_loads.vtp: the flight triangles (FE frame) with the window force, pressure and wear, for
/// ParaView; their centroids as points when the run's mesh could not be rebuilt.
void write_dem_vtp(const std::filesystem::path& file, const DemLoads& d, const DemFields& f) {
  auger::io::SurfaceMesh m;
  auger::io::Field wear{"wear_depth_per_hole_m", 1, f.wear_per_hole_m}, vol{"wear_volume_m3", 1, d.window.wear_volume_m3},
      pressure{"normal_pressure_pa", 1, f.pressure_pa}, force{"force_n", 3, {}}, area{"area_m2", 1, d.window.area_m2};
  if (d.corners.empty()) {
    auger::io::PointCloud pc;
    for (std::size_t i = 0; i < d.window.size(); ++i) {
      const auto& x = d.window.centroid[i];
      pc.xyz.insert(pc.xyz.end(), {x.x(), x.y(), x.z()});
      force.values.insert(force.values.end(), {d.window.force[i].x(), d.window.force[i].y(), d.window.force[i].z()});
    }
    pc.fields = {wear, vol, pressure, force, area};
    auger::io::write_vtp_points(file, pc);
    return;
  }
  for (std::size_t i = 0; i < d.corners.size(); ++i) {
    for (const auto& v : d.corners[i]) m.xyz.insert(m.xyz.end(), {v.x(), v.y(), v.z()});
    const int base = int(3 * i);
    m.triangles.insert(m.triangles.end(), {base, base + 1, base + 2});
    force.values.insert(force.values.end(), {d.window.force[i].x(), d.window.force[i].y(), d.window.force[i].z()});
  }
  m.cell_fields = {wear, vol, pressure, force};
  auger::io::write_vtp_mesh(file, m);
}

/// wear_map.svg and pressure_map.svg: the DEM flight triangles on the unrolled blade, in three
/// panels: upper face (θ × r), lower face (θ × r), outer edge (θ × offset s through the thickness).
/// The flight's two end faces (θ = 0 and θ_end) are drawn in the upper-face panel, where they are
/// thin lines; the marker still finds them.
nlohmann::json write_dem_maps(const std::filesystem::path& dir, const DemLoads& d, const DemFields& f,
                              const std::string& subtitle) {
  const auto& b = d.blade;
  const double c = b.pitch_m / (2.0 * std::numbers::pi);
  cp::BladeMap wear;
  wear.subtitle = subtitle;
  wear.x_lo = 0;
  wear.x_hi = 2.0 * std::numbers::pi * b.turns;
  wear.panels = {{"upper face (lifts the soil), with the end faces", "r (mm)", b.r_inner_m, b.r_outer_m, 1e3},
                 {"lower face", "r (mm)", b.r_inner_m, b.r_outer_m, 1e3},
                 {"outer edge (rim)", "s (mm)", -0.5 * b.thickness_m, 0.5 * b.thickness_m, 1e3}};
  const bool exact = !d.corners.empty();
  for (std::size_t i = 0; i < d.window.size(); ++i) {
    const cp::HelixPoint h = cp::helix_coordinates(d.window.centroid[i], b.pitch_m);
    const HelixFrame e = helix_frame(h, b.pitch_m);
    const double rho = std::hypot(h.r_m, c);
    bool rim = false;
    cp::MapPatch q;
    if (exact) {
      const double along_n = d.normal[i].dot(e.normal), along_r = d.normal[i].dot(e.radial);
      rim = std::abs(along_r) > std::max(0.5, std::abs(along_n)) && h.r_m > 0.5 * (b.r_inner_m + b.r_outer_m);
      q.panel = rim ? 2 : along_n < -0.5 ? 1 : 0;  // end faces (normal along the helix) with the upper face
      for (const auto& v : d.corners[i]) {
        const cp::HelixPoint hv = cp::helix_coordinates(v, b.pitch_m);
        q.corners.emplace_back(hv.theta_rad, rim ? hv.s_m : hv.r_m);
      }
    } else {
      // A tile of the triangle's area around its centroid (a square on the surface).
      const SurfaceKind k = surface_kind(h, b);
      rim = k == SurfaceKind::rim;
      q.panel = rim ? 2 : k == SurfaceKind::lower ? 1 : 0;
      const double a = std::sqrt(d.window.area_m2[i]);
      const double dy = rim ? std::min(a, b.thickness_m) : a;
      const double dx = rim ? d.window.area_m2[i] / (h.r_m * dy) : a / rho;
      const double y = rim ? h.s_m : h.r_m;
      q.corners = {{h.theta_rad - dx / 2, y - dy / 2}, {h.theta_rad + dx / 2, y - dy / 2},
                   {h.theta_rad + dx / 2, y + dy / 2}, {h.theta_rad - dx / 2, y + dy / 2}};
    }
    q.mark = {h.theta_rad, rim ? h.s_m : h.r_m};
    q.at_m = d.window.centroid[i];
    wear.patches.push_back(std::move(q));
  }
  for (std::size_t i = 0; i < wear.patches.size(); ++i) wear.patches[i].value = f.wear_per_hole_m[i];
  // A shallow run loads only the first part of the flight: draw θ up to a quarter past the last
  // loaded or worn triangle (in steps of 30°, at least 90°) and say so.
  double theta_loaded = 0;
  for (std::size_t i = 0; i < wear.patches.size(); ++i)
    if (f.wear_per_hole_m[i] > 0 || f.pressure_pa[i] > 0)
      for (const auto& corner : wear.patches[i].corners) theta_loaded = std::max(theta_loaded, corner.x());
  const double step = std::numbers::pi / 6;
  const double x_hi = std::max(3 * step, std::ceil(1.25 * theta_loaded / step) * step);
  if (x_hi < wear.x_hi) {
    const std::string note = fmt::format("; none beyond θ = {:.0f}° of {:.0f}°", theta_loaded * 180 / std::numbers::pi,
                                         wear.x_hi * 180 / std::numbers::pi);
    wear.subtitle += note;
    wear.x_hi = x_hi;
  }
  cp::BladeMap pressure = wear;
  double wmax = 0;
  for (std::size_t i = 0; i < wear.patches.size(); ++i) {
    pressure.patches[i].value = f.pressure_pa[i];
    wmax = std::max(wmax, f.wear_per_hole_m[i]);
  }
  // Wear depths are tiny: label them in the unit that gives ordinary numbers.
  const bool nano = wmax < 1e-6, micro = !nano && wmax < 1e-3;
  wear.value_unit = nano ? "nm" : micro ? "µm" : "mm";
  wear.value_display_scale = nano ? 1e9 : micro ? 1e6 : 1e3;
  wear.title = "Archard wear depth per hole, per DEM triangle, blade unrolled";
  wear.value_label = fmt::format("wear depth per hole ({})", wear.value_unit);
  pressure.title = fmt::format("Normal contact pressure |F·n|/A per DEM triangle ({} window), blade unrolled",
                               d.window_name);
  pressure.value_label = "normal pressure (kPa)";
  pressure.value_unit = "kPa";
  pressure.value_display_scale = 1e-3;
  nlohmann::json out;
  out["wear"] = map_json("wear_map.svg", wear, cp::write_blade_map(dir / "wear_map.svg", wear), b.pitch_m);
  out["pressure"] = map_json("pressure_map.svg", pressure, cp::write_blade_map(dir / "pressure_map.svg", pressure), b.pitch_m);
  return out;
}
#endif

#ifndef HAVE_AUGER_COUPLING
nlohmann::json helix_json(const Eigen::Vector3d&, double) { return nullptr; }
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
  DemFields dem_fields_of;
  if (!loads_dir.empty()) {
    dem = std::make_unique<DemLoads>(read_dem_loads(loads_dir, ctx.config));
    if (!same_blade(std::get<fem::BladeGeometry>(p.shape), dem->blade)) {
      spdlog::warn("fem: the blade of [auger] differs from the one the run drilled with; using the run's");
    }
    p.shape = dem->blade;
    p.pressure_pa = 0;  // the soil loads replace the uniform test load
    dem_fields_of = dem_fields(*dem, auger::coupling::read_coupling(ctx.config).holes_per_run);
    if (!p.output_dir.empty()) {
      if (mpi.rank == 0) write_dem_vtp(p.output_dir / "dem_loads.vtp", *dem, dem_fields_of);
      p.extra_pvd_files.push_back("dem_loads.vtp");
    }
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
        {"wear_worst_triangle_at_helix", life.worst_triangle >= 0
                                             ? helix_json(dem->window.centroid[life.worst_triangle], dem->blade.pitch_m)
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
  // Maps of where stress (and with DEM loads wear and pressure) peak, drawn by rank 0.
  nlohmann::json maps = nlohmann::json::object();
  const auto maps_start = std::chrono::steady_clock::now();
#ifdef HAVE_AUGER_COUPLING
  if (ctx.config.boolean("fem.write_maps") && mpi.rank == 0) {
    const std::string mesh_text = fmt::format("Q{} FE, {} cells, {} DoFs", p.element_degree, r.cells, r.dofs);
    std::string subtitle = fmt::format("uniform {:.4g} kPa on the {} face; {}", p.pressure_pa * 1e-3,
                                       p.pressure_face == fem::Face::upper ? "upper" : "lower", mesh_text);
#ifdef AUGER_FEM_DEM_LOADS
    if (dem) {
      std::filesystem::path run = std::filesystem::path(loads_dir).lexically_normal();
      if (run.filename().empty()) run = run.parent_path();
      subtitle = fmt::format("loads of run {}, {} window (torque {:.3g} N m at t = {:.3f} s); {}", run.filename().string(),
                             dem->window_name, dem->choice.peak_torque_nm, dem->choice.peak_time_s, mesh_text);
    }
#endif
    maps = write_stress_maps(ctx.out_dir, r, blade, p.steel.yield_strength_pa, subtitle);
#ifdef AUGER_FEM_DEM_LOADS
    if (dem) maps.update(write_dem_maps(ctx.out_dir, *dem, dem_fields_of, subtitle));
#endif
  }
#endif
  const double maps_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - maps_start).count();
  nlohmann::json timings = nlohmann::json::object();
  for (const auto& [name, s] : r.timings_s) timings[name] = s;
  if (!maps.empty()) timings["maps"] = maps_s;
  nlohmann::json files = nlohmann::json::array();
  for (const auto& f : r.files) files.push_back(f.filename().string());
  for (const auto& [kind, m] : maps.items()) files.push_back(m["file"]);
#ifdef AUGER_FEM_DEM_LOADS
  if (!p.extra_pvd_files.empty()) files.push_back("dem_loads.vtp");
#endif
  nlohmann::json j{
      {"dofs", r.dofs},
      {"cells", r.cells},
      {"ranks", r.ranks},
      {"max_von_mises_pa", r.max_von_mises_pa},
      {"max_von_mises_at_m", {r.max_von_mises_at.x(), r.max_von_mises_at.y(), r.max_von_mises_at.z()}},
      {"max_von_mises_at_helix", helix_json(r.max_von_mises_at, blade.pitch_m)},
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
