#pragma once
// ParaView output: .vtp particles and surface meshes, .pvd time series (VTK XML, via VTK 9).
// All files are written atomically (temporary name + rename).
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace auger::io {

/// Named per-point (or per-cell) data: `components` is 1 (scalar) or 3 (vector).
struct Field {
  std::string name;
  int components = 1;
  std::vector<double> values;  // size = count * components
};

/// Particles as VTK points (vertices), with point data (radius, velocity, clump id, ...).
struct PointCloud {
  std::vector<double> xyz;     // 3 n, m
  std::vector<Field> fields;   // per point
};
void write_vtp_points(const std::filesystem::path& path, const PointCloud& points);

/// A triangle surface with per-cell data (pressure, wear, force per triangle).
struct SurfaceMesh {
  std::vector<double> xyz;            // 3 v, m
  std::vector<int> triangles;         // 3 t, indices into the vertices
  std::vector<Field> cell_fields;     // per triangle
};
void write_vtp_mesh(const std::filesystem::path& path, const SurfaceMesh& mesh);

/// A .pvd collection: add a file per time, rewrite the .pvd atomically after each add, so an
/// interrupted run leaves a valid series of what was written.
class PvdSeries {
 public:
  explicit PvdSeries(std::filesystem::path pvd_path);
  /// `file` relative to the .pvd's folder (e.g. "particles/p_000010.vtp").
  void add(double time_s, const std::string& file, int part = 0);
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::vector<std::tuple<double, int, std::string>> entries_;
};

}  // namespace auger::io
