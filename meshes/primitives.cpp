// Simple walls: plates, boxes and cylindrical bins, on structured grids so that neighbouring
// faces share their boundary vertices (conforming after welding).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "meshes/trimesh.hpp"

namespace auger::meshes {

namespace {
// Cells of at most h × h with h = max_edge / √2 keep the cell diagonal (the longest triangle
// edge of a right-angled split) within max_edge.
int cells_along(double length_m, double max_edge_m) {
  if (!(max_edge_m > 0) || !std::isfinite(max_edge_m)) return 1;
  const double h = max_edge_m / std::numbers::sqrt2;
  return std::max(1, static_cast<int>(std::ceil(length_m / h * (1.0 - 1e-12))));
}

double weld_tolerance(const TriMesh& m) {
  Eigen::Vector3d lo = m.vertices.front(), hi = lo;
  for (const auto& v : m.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return 1e-9 * (hi - lo).norm();
}
}  // namespace

TriMesh make_rectangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& u,
                       const Eigen::Vector3d& v, double max_edge_m) {
  TriMesh m;
  m.name = "rectangle";
  const int nu = cells_along(u.norm(), max_edge_m), nv = cells_along(v.norm(), max_edge_m);
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i)
      m.vertices.push_back(origin + (double(i) / nu) * u + (double(j) / nv) * v);
  auto id = [&](int i, int j) { return j * (nu + 1) + i; };
  // Split each cell along its shorter diagonal; corner order (u then v) gives normal u × v.
  const bool main_diagonal_shorter =
      (u / nu + v / nv).squaredNorm() <= (u / nu - v / nv).squaredNorm();
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const int a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if (main_diagonal_shorter) {
        m.triangles.push_back({a, b, c});
        m.triangles.push_back({a, c, d});
      } else {
        m.triangles.push_back({a, b, d});
        m.triangles.push_back({b, c, d});
      }
    }
  m.refine_to(max_edge_m);  // only acts on strongly skewed plates
  return m;
}

TriMesh make_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, bool open_top, bool inward,
                 double max_edge_m) {
  const Eigen::Vector3d d = hi - lo;
  const Eigen::Vector3d ex(d.x(), 0, 0), ey(0, d.y(), 0), ez(0, 0, d.z());
  // Each face as (origin, u, v) with u × v pointing out of the box.
  struct Face {
    Eigen::Vector3d o, u, v;
  };
  std::vector<Face> faces{
      {lo, ey, ex},       // z = lo (bottom), normal −z
      {lo, ex, ez},       // y = lo, normal −y
      {lo, ez, ey},       // x = lo, normal −x
      {lo + ex, ey, ez},  // x = hi, normal +x
      {lo + ey, ez, ex},  // y = hi, normal +y
  };
  if (!open_top) faces.push_back({lo + ez, ex, ey});  // z = hi (top), normal +z
  TriMesh box;
  box.name = open_top ? "bin" : "box";
  for (const auto& f : faces)
    box.append(inward ? make_rectangle(f.o, f.v, f.u, max_edge_m)
                      : make_rectangle(f.o, f.u, f.v, max_edge_m));
  box.weld(weld_tolerance(box));
  return box;
}

TriMesh make_cylinder_bin(double radius_m, double z0_m, double z1_m, int segments, bool bottom,
                          double max_edge_m) {
  constexpr int kMinSegments = 3;
  segments = std::max(segments, kMinSegments);
  TriMesh m;
  m.name = "cylinder_bin";
  const double height = z1_m - z0_m;
  const double chord = 2 * radius_m * std::sin(std::numbers::pi / segments);
  // Rows so that the cell diagonal sqrt(chord² + dz²) stays within max_edge where possible.
  int rows = 1;
  if (max_edge_m > 0 && std::isfinite(max_edge_m) && max_edge_m > chord) {
    rows = std::max(1, static_cast<int>(
                           std::ceil(height / std::sqrt(max_edge_m * max_edge_m - chord * chord))));
  } else if (max_edge_m > 0 && std::isfinite(max_edge_m)) {
    rows = cells_along(height, max_edge_m);
  }
  auto ring_point = [&](int j, double r, double z) {
    const double a = 2 * std::numbers::pi * (j % segments) / segments;
    return Eigen::Vector3d(r * std::cos(a), r * std::sin(a), z);
  };
  for (int i = 0; i <= rows; ++i)
    for (int j = 0; j < segments; ++j)
      m.vertices.push_back(ring_point(j, radius_m, z0_m + height * i / rows));
  auto side = [&](int i, int j) { return i * segments + (j % segments); };
  // Inward normals: seen from the axis the corners run counter-clockwise, i.e. clockwise from
  // outside: (j, i) → (j, i+1) → (j+1, i+1).
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < segments; ++j) {
      const int a = side(i, j), b = side(i, j + 1), c = side(i + 1, j + 1), d = side(i + 1, j);
      m.triangles.push_back({a, d, c});
      m.triangles.push_back({a, c, b});
    }
  if (bottom) {
    // Concentric rings with the side's segment count, a fan at the centre; normal +z (into the
    // bin).
    const int rings = std::max(1, cells_along(radius_m, max_edge_m));
    const int centre = static_cast<int>(m.vertices.size());
    m.vertices.emplace_back(0, 0, z0_m);
    std::vector<int> prev(segments, centre);
    for (int k = 1; k <= rings; ++k) {
      std::vector<int> ring(segments);
      for (int j = 0; j < segments; ++j) {
        if (k == rings) {
          ring[j] = side(0, j);
        } else {
          ring[j] = static_cast<int>(m.vertices.size());
          m.vertices.push_back(ring_point(j, radius_m * k / rings, z0_m));
        }
      }
      for (int j = 0; j < segments; ++j) {
        const int jn = (j + 1) % segments;
        if (k == 1) {
          m.triangles.push_back({centre, ring[j], ring[jn]});
        } else {
          m.triangles.push_back({prev[j], ring[j], ring[jn]});
          m.triangles.push_back({prev[j], ring[jn], prev[jn]});
        }
      }
      prev = ring;
    }
  }
  m.refine_to(max_edge_m);
  return m;
}

}  // namespace auger::meshes
