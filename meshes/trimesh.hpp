#pragma once
// Triangle surface meshes: the geometry every DEM wall and tool is made of (plain data).
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace auger::meshes {

struct TriMesh {
  std::vector<Eigen::Vector3d> vertices;  // m
  std::vector<std::array<int, 3>>
      triangles;  // indices into vertices, counter-clockwise seen from outside
  std::string name;

  std::size_t size() const { return triangles.size(); }
  Eigen::Vector3d normal(std::size_t t) const;  // unit, right-hand rule
  double area(std::size_t t) const;             // m²
  Eigen::Vector3d centroid(std::size_t t) const;
  /// Merge vertices closer than `tol_m`, so shared edges/vertices are shared indices.
  void weld(double tol_m = 1e-9);
  /// Append another mesh (its indices shifted).
  void append(const TriMesh& other);
  void transform(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation);
  /// Split triangles whose longest edge exceeds `max_edge_m` (large triangles bloat DEM contact
  /// candidate lists); keeps the mesh conforming.
  void refine_to(double max_edge_m);
  /// Every edge is shared by exactly two triangles with opposite orientation.
  bool is_watertight() const;
  /// Enclosed volume (divergence theorem), m³; meaningful when watertight.
  double volume() const;
};

/// STL in ASCII or binary (detected); `scale` converts the file's units to m.
/// InputError naming the file when it cannot be read or is malformed.
TriMesh read_stl(const std::filesystem::path& path, double scale = 1.0);
/// Binary STL, written atomically.
void write_stl(const std::filesystem::path& path, const TriMesh& mesh);

// ---- additions beyond the fixed interface (helpers other modules and tests use) ----

/// weld() that also says which triangles survive: element i is the index, before welding, of
/// triangle i after it (collapsed triangles are dropped). Keeps per-triangle tags in step.
std::vector<std::size_t> weld_tracked(TriMesh& mesh, double tol_m);
/// refine_to() that also gives, for every triangle after it, the index of the triangle it was
/// cut from (its own index when untouched). Refinement is longest-edge bisection.
std::vector<std::size_t> refine_tracked(TriMesh& mesh, double max_edge_m);
/// Edges used by exactly one triangle, each as (a, b) in that triangle's direction.
std::vector<std::array<int, 2>> boundary_edges(const TriMesh& mesh);
/// Sum of the triangle areas, m².
double surface_area(const TriMesh& mesh);
/// Longest triangle edge, m.
double longest_edge(const TriMesh& mesh);

/// Axis-aligned box [lo, hi]; `open_top` leaves out the +z face (a bin). Normals point inward
/// when `inward` (a container), outward otherwise (a solid).
TriMesh make_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, bool open_top, bool inward,
                 double max_edge_m);
/// Cylinder about +z from z0 to z1, radius r; `segments` around; optional bottom disc; open top.
/// Inward normals (a bin).
TriMesh make_cylinder_bin(double radius_m, double z0_m, double z1_m, int segments, bool bottom,
                          double max_edge_m);
/// A flat rectangle (plate) spanning `origin + s*u + t*v`, s,t in [0,1], normal u×v.
TriMesh make_rectangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& u,
                       const Eigen::Vector3d& v, double max_edge_m);

}  // namespace auger::meshes
