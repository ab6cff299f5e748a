#include "meshes/cone.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.hpp"

namespace auger::meshes {

double ConeGeometry::height_m() const {
  return 0.5 * base_diameter_m / std::tan(0.5 * included_angle_deg * std::numbers::pi / 180.0);
}

double ConeGeometry::base_area_m2() const {
  return 0.25 * std::numbers::pi * base_diameter_m * base_diameter_m;
}

namespace {

/// Appends the surface of revolution between rings (r0, z0) and (r1, z1) with `n` segments and
/// `rows` rows. The triangle normals are θ̂ × (profile direction ring 0 → ring 1): a profile
/// going up gives normals pointing away from the axis.
void add_band(TriMesh& m, std::vector<int>& part, int tag, double r0, double z0, double r1,
              double z1, int n, int rows) {
  const int base = static_cast<int>(m.vertices.size());
  for (int i = 0; i <= rows; ++i) {
    const double s = static_cast<double>(i) / rows;
    const double r = r0 + s * (r1 - r0), z = z0 + s * (z1 - z0);
    for (int j = 0; j < n; ++j) {
      const double a = 2 * std::numbers::pi * j / n;
      m.vertices.emplace_back(r * std::cos(a), r * std::sin(a), z);
    }
  }
  auto v = [&](int i, int j) { return base + i * n + (j % n); };
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < n; ++j) {
      m.triangles.push_back({v(i, j), v(i, j + 1), v(i + 1, j + 1)});
      m.triangles.push_back({v(i, j), v(i + 1, j + 1), v(i + 1, j)});
      part.push_back(tag);
      part.push_back(tag);
    }
}

}  // namespace

ConeMesh make_cone_penetrometer(const ConeGeometry& g) {
  if (!(g.base_diameter_m > 0) || !(g.shaft_length_m > 0) || !(g.max_edge_m > 0))
    throw InputError(
        fmt::format("cone: base diameter {} m, shaft length {} m, max edge {} m: expected > 0",
                    g.base_diameter_m, g.shaft_length_m, g.max_edge_m));
  if (!(g.included_angle_deg > 0 && g.included_angle_deg < 180))
    throw InputError(
        fmt::format("cone: included angle {}°: expected in (0, 180)", g.included_angle_deg));
  if (!(g.shaft_diameter_m > 0 && g.shaft_diameter_m < g.base_diameter_m))
    throw InputError(fmt::format("cone: shaft diameter {} m: expected in (0, base diameter {} m)",
                                 g.shaft_diameter_m, g.base_diameter_m));
  const double R = 0.5 * g.base_diameter_m, r = 0.5 * g.shaft_diameter_m, h = g.height_m();
  const double top = h + g.shaft_length_m;
  const int n = std::max(12, static_cast<int>(std::ceil(2 * std::numbers::pi * R / g.max_edge_m)));
  const double slant = std::hypot(R, h);
  const int cone_rows = std::max(2, static_cast<int>(std::ceil(slant / g.max_edge_m)));
  const int shaft_rows = std::max(1, static_cast<int>(std::ceil(g.shaft_length_m / g.max_edge_m)));
  const int annulus_rows = std::max(1, static_cast<int>(std::ceil((R - r) / g.max_edge_m)));
  ConeMesh out;
  TriMesh& m = out.mesh;
  m.name = "cone";
  // Tip: a fan from the apex to the first ring (no degenerate triangles at r = 0).
  m.vertices.emplace_back(0.0, 0.0, 0.0);
  const double r_first = R / cone_rows, z_first = h / cone_rows;
  for (int j = 0; j < n; ++j) {
    const double a = 2 * std::numbers::pi * j / n;
    m.vertices.emplace_back(r_first * std::cos(a), r_first * std::sin(a), z_first);
  }
  for (int j = 0; j < n; ++j) {
    // Seen from below-outside, apex → ring j+1 → ring j is counter-clockwise (normal outward-down).
    m.triangles.push_back({0, 1 + (j + 1) % n, 1 + j});
    out.part.push_back(kConePart);
  }
  // Lateral surface, profile going up and outward from the first ring to the base: add_band's
  // normal θ̂ × profile points outward and down.
  add_band(m, out.part, kConePart, r_first, z_first, R, h, n, cone_rows - 1);
  // Base annulus facing +z: profile going inward (R → r) at constant z.
  add_band(m, out.part, kConePart, R, h, r, h, n, annulus_rows);
  // Shaft: profile going up, normals away from the axis.
  add_band(m, out.part, kShaftPart, r, h, r, top, n, shaft_rows);
  // Top cap facing +z: rings stepping inward (normal θ̂ × (−r̂) = +z), then a fan at the centre,
  // so no edge is longer than max_edge.
  const int cap_rows = std::max(1, static_cast<int>(std::ceil(r / g.max_edge_m)));
  const double r_cap = r / cap_rows;
  if (cap_rows > 1) add_band(m, out.part, kShaftPart, r, top, r_cap, top, n, cap_rows - 1);
  const int centre = static_cast<int>(m.vertices.size());
  m.vertices.emplace_back(0.0, 0.0, top);
  const int ring = static_cast<int>(m.vertices.size());
  for (int j = 0; j < n; ++j) {
    const double a = 2 * std::numbers::pi * j / n;
    m.vertices.emplace_back(r_cap * std::cos(a), r_cap * std::sin(a), top);
  }
  for (int j = 0; j < n; ++j) {
    m.triangles.push_back({centre, ring + j, ring + (j + 1) % n});
    out.part.push_back(kShaftPart);
  }
  // Shared rings are duplicated vertices: weld, keeping the tags in step with the survivors.
  const std::vector<std::size_t> kept = weld_tracked(m, 1e-9 * std::max(1.0, top));
  std::vector<int> part(kept.size());
  for (std::size_t t = 0; t < kept.size(); ++t) part[t] = out.part[kept[t]];
  out.part = std::move(part);
  return out;
}

}  // namespace auger::meshes
