#pragma once
// ParaView output: .vtp particles and surface meshes, .pvd time series (VTK XML, via VTK 9).
// All files are written atomically (temporary name + rename).
#include <filesystem>
#include <string>
#include <tuple>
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
  std::vector<double> xyz;    // 3 n, m
  std::vector<Field> fields;  // per point
};
void write_vtp_points(const std::filesystem::path& path, const PointCloud& points);

/// A triangle surface with per-cell data (pressure, wear, force per triangle).
struct SurfaceMesh {
  std::vector<double> xyz;         // 3 v, m
  std::vector<int> triangles;      // 3 t, indices into the vertices
  std::vector<Field> cell_fields;  // per triangle
};
void write_vtp_mesh(const std::filesystem::path& path, const SurfaceMesh& mesh);

/// Read back what write_vtp_points / write_vtp_mesh wrote (with VTK's own XML reader): for tests
/// and for consumers of a run folder. Every point (cell) data array becomes a Field; a mesh's
/// non-triangle cells are refused. InputError naming the file when it is not a readable .vtp.
PointCloud read_vtp_points(const std::filesystem::path& path);
SurfaceMesh read_vtp_mesh(const std::filesystem::path& path);

/// A .pvd collection: add a file per time, rewrite the .pvd atomically after each add, so an
/// interrupted run leaves a valid series of what was written.
class PvdSeries {
 public:
  /// Starts an empty collection (written at once, so the folder holds a valid .pvd from the start).
  explicit PvdSeries(std::filesystem::path pvd_path);
  /// `file` relative to the .pvd's folder (e.g. "particles/p_000010.vtp"). Adding the same
  /// (time, part) again replaces that entry (a resumed run rewrites its last step).
  void add(double time_s, const std::string& file, int part = 0);
  std::size_t size() const { return entries_.size(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  void rewrite() const;
  std::filesystem::path path_;
  std::vector<std::tuple<double, int, std::string>> entries_;
};

}  // namespace auger::io
