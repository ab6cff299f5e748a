#include "coupling/drill_loads.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "core/config.hpp"
#include "core/drill_loads_file.hpp"
#include "core/error.hpp"
#include "coupling/blade_surface.hpp"
#include "io/hdf5.hpp"
#include "meshes/auger.hpp"

namespace auger::coupling {
namespace {

namespace dl = drill_loads;

/// A match of a rebuilt mesh's centroid with a stored one, m.
constexpr double kSameCentroid_m = 1e-9;

std::vector<Eigen::Vector3d> vectors(const std::vector<double>& flat, const char* what,
                                     const std::filesystem::path& file) {
  if (flat.size() % 3 != 0) {
    throw InputError(fmt::format("{}: dataset '{}' has {} values: expected 3 per triangle",
                                 file.string(), what, flat.size()));
  }
  std::vector<Eigen::Vector3d> out(flat.size() / 3);
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = {flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]};
  return out;
}

}  // namespace

DrillLoadsFile read_drill_loads_file(const std::filesystem::path& file) {
  DrillLoadsFile f;
  f.path = file;
  f.config_toml = io::read_string_attribute(file, dl::kConfigAttribute);
  f.centroid = vectors(io::read_array(file, dl::kCentroid), dl::kCentroid, file);
  f.area_m2 = io::read_array(file, dl::kArea);
  for (double p : io::read_array(file, dl::kPart)) f.part.push_back(static_cast<int>(p));
  f.wear_volume_m3 = io::read_array(file, dl::kWearVolume);
  f.time_s = io::read_array(file, dl::kTime);
  f.force = vectors(io::read_array(file, dl::kForce), dl::kForce, file);
  const std::size_t n = f.centroid.size();
  if (f.area_m2.size() != n || f.part.size() != n || f.wear_volume_m3.size() != n ||
      f.time_s.empty() || f.force.size() != n * f.time_s.size()) {
    throw InputError(
        fmt::format("{}: per-triangle datasets disagree in size ({} triangles, {} samples, "
                    "{} forces): expected one entry per triangle and sample",
                    file.string(), n, f.time_s.size(), f.force.size()));
  }
  if (io::has_dataset(file,
                      dl::kVertices)) {  // files written before the corners were stored lack them
    const auto v = vectors(io::read_array(file, dl::kVertices), dl::kVertices, file);
    if (v.size() != 3 * n) {
      throw InputError(fmt::format("{}: dataset '{}' has {} corners: expected 3 per triangle ({})",
                                   file.string(), dl::kVertices, v.size(), 3 * n));
    }
    f.corners.resize(n);
    for (std::size_t t = 0; t < n; ++t) f.corners[t] = {v[3 * t], v[3 * t + 1], v[3 * t + 2]};
  }
  return f;
}

BladeLoads blade_loads(const DrillLoadsFile& f, const CouplingSettings& settings) {
  BladeLoads d;
  // The FE blade must be the blade that drilled: [auger] from the run's stored config.
  const Config run_cfg = Config::from_string(f.config_toml, f.path.string());
  const meshes::AugerGeometry auger = meshes::read_auger(run_cfg);
  d.blade = auger.helicoid();
  const std::size_t n = f.triangles();
  const std::size_t samples = f.time_s.size();
  LoadSeries& s = d.series;
  s.time_s = f.time_s;
  s.force.resize(samples);
  const Eigen::Vector3d shift(0, 0, d.blade.z_start_m);
  for (std::size_t tri = 0; tri < n; ++tri) {
    if (f.part[tri] != meshes::kFlight) continue;
    s.centroid.push_back(f.centroid[tri] - shift);
    s.area_m2.push_back(f.area_m2[tri]);
    s.wear_volume_m3.push_back(f.wear_volume_m3[tri]);
    for (std::size_t k = 0; k < samples; ++k) s.force[k].push_back(f.force[k * n + tri]);
  }
  if (s.centroid.empty()) {
    throw InputError(
        fmt::format("{}: no flight triangles (part {}) in the run: expected a parametric auger",
                    f.path.string(), static_cast<int>(meshes::kFlight)));
  }

  // The triangles themselves (for the maps and the .vtp): stored in the file, or the run's auger
  // mesh rebuilt from its config, accepted when every centroid matches the stored one.
  meshes::TriMesh mesh;
  if (!f.corners.empty()) {
    d.corners_source = "stored";
    for (std::size_t tri = 0; tri < n; ++tri) {
      const int base = static_cast<int>(mesh.vertices.size());
      for (const auto& v : f.corners[tri]) mesh.vertices.push_back(v);
      mesh.triangles.push_back({base, base + 1, base + 2});
    }
  } else {
    meshes::AugerMesh parts = meshes::load_auger_parts(auger);
    bool same = parts.mesh.size() == n;
    for (std::size_t tri = 0; same && tri < n; ++tri)
      same = (parts.mesh.centroid(tri) - f.centroid[tri]).norm() <= kSameCentroid_m;
    if (same) {
      d.corners_source = "rebuilt";
      mesh = std::move(parts.mesh);
    } else {
      // A run made before a change of the mesh builder: only centroids and areas are known. The
      // maps then draw each triangle as a tile of its area around its centroid, and the normals
      // are those of the surface it lies on (upper/lower face, rim, end face).
      d.corners_source = "none";
      spdlog::warn(
          "fem: {}: the auger mesh rebuilt from the run's config ({} triangles) is not the run's "
          "({}); "
          "wear and pressure maps draw tiles of each triangle's area at its centroid",
          f.path.string(), parts.mesh.size(), n);
      for (const auto& x : s.centroid)
        d.normal.push_back(surface_normal(helix_coordinates(x, d.blade.pitch_m), d.blade));
    }
  }
  if (d.corners_source != "none") {
    for (std::size_t tri = 0; tri < n; ++tri) {
      if (f.part[tri] != meshes::kFlight) continue;
      const auto& t = mesh.triangles[tri];
      d.corners.push_back({mesh.vertices[std::size_t(t[0])] - shift,
                           mesh.vertices[std::size_t(t[1])] - shift,
                           mesh.vertices[std::size_t(t[2])] - shift});
      d.normal.push_back(mesh.normal(tri));
    }
  }
  s.check();
  const Eigen::Vector3d axis_point = Eigen::Vector3d::Zero(), axis_dir(0, 0, 1);
  d.choice =
      choose_window(s, axis_point, axis_dir, settings.window_start_s, settings.window_end_or_inf());
  d.window = select_window(s, settings.load_window, axis_point, axis_dir, settings.window_start_s,
                           settings.window_end_or_inf());
  d.window_name = to_string(settings.load_window);
  return d;
}

BladeLoads read_blade_loads(const std::filesystem::path& run_dir,
                            const CouplingSettings& settings) {
  const std::filesystem::path file = run_dir / dl::kFileName;
  if (!std::filesystem::is_regular_file(file)) {
    throw InputError(fmt::format(
        "{}: --loads: no {} in this folder: expected the output folder of a drilling run "
        "(auger run with scenario.kind = \"drill\")",
        run_dir.string(), dl::kFileName));
  }
  return blade_loads(read_drill_loads_file(file), settings);
}

}  // namespace auger::coupling
