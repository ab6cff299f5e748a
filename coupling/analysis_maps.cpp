#include "coupling/analysis_maps.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.hpp"
#include "coupling/blade_surface.hpp"
#include "coupling/wear.hpp"
#include "io/vtk.hpp"

namespace auger::coupling {

nlohmann::json helix_json(const Eigen::Vector3d& x, double pitch_m) {
  const HelixPoint h = helix_coordinates(x, pitch_m);
  return {{"r_m", h.r_m},
          {"theta_deg", h.theta_rad * 180.0 / std::numbers::pi},
          {"s_m", h.s_m},
          {"z_m", x.z()}};
}

/// Summary entry of one map: its file and the critical point drawn in it.
nlohmann::json map_json(const std::string& file, const BladeMap& map, const MapPeak& peak,
                        double pitch_m) {
  const MapPatch& q = map.patches[peak.patch];
  const HelixPoint h = helix_coordinates(q.at_m, pitch_m);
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
nlohmann::json write_stress_maps(const std::filesystem::path& dir, const StressField& r,
                                 const meshes::HelicoidParam& blade, const std::string& subtitle) {
  const double yield_pa = r.yield_pa;
  BladeMap stress;
  stress.title = "von Mises stress in the blade, unrolled (helix angle × radius)";
  stress.subtitle = subtitle;
  stress.x_lo = 0;
  stress.x_hi = 2.0 * std::numbers::pi * blade.turns;
  stress.panels.push_back(
      {"blade: weld to the shaft at r = r_shaft (bottom edge), rim at the top; largest value "
       "through the thickness",
       "r (mm)", blade.r_inner_m, blade.r_outer_m, 1e3});
  stress.value_label = "von Mises stress (MPa)";
  stress.value_unit = "MPa";
  stress.value_display_scale = 1e-6;
  // Each cell drawn as n × n tiles, one per in-plane Gauss–Lobatto position (tile edges half way
  // between the points), so the map resolves the gradient towards the weld within a cell.
  const std::vector<double>& xi = r.sample_points_1d;
  const int n = int(xi.size());
  std::vector<double> edge{0.0};
  for (int i = 0; i + 1 < n; ++i)
    edge.push_back(0.5 * (xi[std::size_t(i)] + xi[std::size_t(i + 1)]));
  edge.push_back(1.0);
  const double c = blade.pitch_m / (2.0 * std::numbers::pi);
  for (const auto& cell : r.cells) {
    if (cell.samples_1d != n || int(cell.sample_max_pa.size()) != n * n)
      throw RunError("fem maps: cell stress samples do not match the sample points");
    const double dr = cell.r_hi_m - cell.r_lo_m, dth = cell.theta_hi_rad - cell.theta_lo_rad;
    const HelixPoint peak = helix_coordinates(cell.at_m, blade.pitch_m);
    bool peak_given = false;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        MapPatch q;
        const double r0 = cell.r_lo_m + edge[std::size_t(i)] * dr,
                     r1 = cell.r_lo_m + edge[std::size_t(i + 1)] * dr;
        const double t0 = cell.theta_lo_rad + edge[std::size_t(j)] * dth,
                     t1 = cell.theta_lo_rad + edge[std::size_t(j + 1)] * dth;
        q.corners = {{t0, r0}, {t1, r0}, {t1, r1}, {t0, r1}};
        q.value = cell.sample_max_pa[std::size_t(i + n * j)];
        if (!peak_given && q.value == cell.max_von_mises_pa) {
          // The tile of the cell's maximum carries its exact point.
          q.mark = {peak.theta_rad, peak.r_m};
          q.at_m = cell.at_m;
          peak_given = true;
        } else {
          const double rr = cell.r_lo_m + xi[std::size_t(i)] * dr,
                       th = cell.theta_lo_rad + xi[std::size_t(j)] * dth;
          q.mark = {th, rr};
          q.at_m = {rr * std::cos(th), rr * std::sin(th), c * th};
        }
        stress.patches.push_back(std::move(q));
      }
  }
  BladeMap safety = stress;
  safety.title = fmt::format(
      "Safety factor yield / von Mises (yield {:.0f} MPa, required {:.3g}), blade unrolled",
      yield_pa * 1e-6, r.required_safety_factor);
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
  out["stress"] = map_json("stress_map.svg", stress,
                           write_blade_map(dir / "stress_map.svg", stress), blade.pitch_m);
  out["safety"] = map_json("safety_map.svg", safety,
                           write_blade_map(dir / "safety_map.svg", safety), blade.pitch_m);
  return out;
}

DemFields dem_fields(const BladeLoads& d, double holes_per_run) {
  DemFields f;
  const auto depth = wear_depth_m(d.window);
  for (std::size_t i = 0; i < d.window.size(); ++i) {
    f.wear_per_hole_m.push_back(depth[i] / holes_per_run);
    const double a = d.window.area_m2[i];
    f.pressure_pa.push_back(
        a > 0 && !d.normal.empty() ? std::abs(d.window.force[i].dot(d.normal[i])) / a : 0.0);
  }
  return f;
}

/// dem_loads.vtp: the flight triangles (FE frame) with the window force, pressure and wear, for
/// ParaView; their centroids as points when the run's mesh could not be rebuilt.
void write_dem_vtp(const std::filesystem::path& file, const BladeLoads& d, const DemFields& f) {
  io::SurfaceMesh m;
  io::Field wear{"wear_depth_per_hole_m", 1, f.wear_per_hole_m},
      vol{"wear_volume_m3", 1, d.window.wear_volume_m3},
      pressure{"normal_pressure_pa", 1, f.pressure_pa}, force{"force_n", 3, {}},
      area{"area_m2", 1, d.window.area_m2};
  if (d.corners.empty()) {
    io::PointCloud pc;
    for (std::size_t i = 0; i < d.window.size(); ++i) {
      const auto& x = d.window.centroid[i];
      pc.xyz.insert(pc.xyz.end(), {x.x(), x.y(), x.z()});
      force.values.insert(force.values.end(),
                          {d.window.force[i].x(), d.window.force[i].y(), d.window.force[i].z()});
    }
    pc.fields = {wear, vol, pressure, force, area};
    io::write_vtp_points(file, pc);
    return;
  }
  for (std::size_t i = 0; i < d.corners.size(); ++i) {
    for (const auto& v : d.corners[i]) m.xyz.insert(m.xyz.end(), {v.x(), v.y(), v.z()});
    const int base = int(3 * i);
    m.triangles.insert(m.triangles.end(), {base, base + 1, base + 2});
    force.values.insert(force.values.end(),
                        {d.window.force[i].x(), d.window.force[i].y(), d.window.force[i].z()});
  }
  m.cell_fields = {wear, vol, pressure, force};
  io::write_vtp_mesh(file, m);
}

/// wear_map.svg and pressure_map.svg: the DEM flight triangles on the unrolled blade, in three
/// panels: upper face (θ × r), lower face (θ × r), outer edge (θ × offset s through the thickness).
/// The flight's two end faces (θ = 0 and θ_end) are drawn in the upper-face panel, where they are
/// thin lines; the marker still finds them.
nlohmann::json write_dem_maps(const std::filesystem::path& dir, const BladeLoads& d,
                              const DemFields& f, const std::string& subtitle) {
  const auto& b = d.blade;
  const double c = b.pitch_m / (2.0 * std::numbers::pi);
  BladeMap wear;
  wear.subtitle = subtitle;
  wear.x_lo = 0;
  wear.x_hi = 2.0 * std::numbers::pi * b.turns;
  wear.panels = {
      {"upper face (lifts the soil), with the end faces", "r (mm)", b.r_inner_m, b.r_outer_m, 1e3},
      {"lower face", "r (mm)", b.r_inner_m, b.r_outer_m, 1e3},
      {"outer edge (rim)", "s (mm)", -0.5 * b.thickness_m, 0.5 * b.thickness_m, 1e3}};
  const bool exact = !d.corners.empty();
  for (std::size_t i = 0; i < d.window.size(); ++i) {
    const HelixPoint h = helix_coordinates(d.window.centroid[i], b.pitch_m);
    const HelixFrame e = helix_frame(h, b.pitch_m);
    const double rho = std::hypot(h.r_m, c);
    bool rim = false;
    MapPatch q;
    if (exact) {
      const double along_n = d.normal[i].dot(e.normal), along_r = d.normal[i].dot(e.radial);
      rim = std::abs(along_r) > std::max(0.5, std::abs(along_n)) &&
            h.r_m > 0.5 * (b.r_inner_m + b.r_outer_m);
      q.panel = rim              ? 2
                : along_n < -0.5 ? 1
                                 : 0;  // end faces (normal along the helix) with the upper face
      for (const auto& v : d.corners[i]) {
        const HelixPoint hv = helix_coordinates(v, b.pitch_m);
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
      q.corners = {{h.theta_rad - dx / 2, y - dy / 2},
                   {h.theta_rad + dx / 2, y - dy / 2},
                   {h.theta_rad + dx / 2, y + dy / 2},
                   {h.theta_rad - dx / 2, y + dy / 2}};
    }
    q.mark = {h.theta_rad, rim ? h.s_m : h.r_m};
    q.at_m = d.window.centroid[i];
    wear.patches.push_back(std::move(q));
  }
  for (std::size_t i = 0; i < wear.patches.size(); ++i)
    wear.patches[i].value = f.wear_per_hole_m[i];
  // A shallow run loads only the first part of the flight: draw θ up to a quarter past the last
  // loaded or worn triangle (in steps of 30°, at least 90°) and say so.
  double theta_loaded = 0;
  for (std::size_t i = 0; i < wear.patches.size(); ++i)
    if (f.wear_per_hole_m[i] > 0 || f.pressure_pa[i] > 0)
      for (const auto& corner : wear.patches[i].corners)
        theta_loaded = std::max(theta_loaded, corner.x());
  const double step = std::numbers::pi / 6;
  const double x_hi = std::max(3 * step, std::ceil(1.25 * theta_loaded / step) * step);
  if (x_hi < wear.x_hi) {
    const std::string note =
        fmt::format("; none beyond θ = {:.0f}° of {:.0f}°", theta_loaded * 180 / std::numbers::pi,
                    wear.x_hi * 180 / std::numbers::pi);
    wear.subtitle += note;
    wear.x_hi = x_hi;
  }
  BladeMap pressure = wear;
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
  pressure.title =
      fmt::format("Normal contact pressure |F·n|/A per DEM triangle ({} window), blade unrolled",
                  d.window_name);
  pressure.value_label = "normal pressure (kPa)";
  pressure.value_unit = "kPa";
  pressure.value_display_scale = 1e-3;
  nlohmann::json out;
  out["wear"] =
      map_json("wear_map.svg", wear, write_blade_map(dir / "wear_map.svg", wear), b.pitch_m);
  out["pressure"] = map_json("pressure_map.svg", pressure,
                             write_blade_map(dir / "pressure_map.svg", pressure), b.pitch_m);
  return out;
}

}  // namespace auger::coupling
