// TriMesh geometry: normals, areas, welding, conforming refinement, closure and volume.
#include "meshes/trimesh.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>

namespace auger::meshes {

namespace {
// An undirected edge as one 64-bit key (smaller index in the high word).
std::uint64_t edge_key(int a, int b) {
  const auto lo = static_cast<std::uint32_t>(std::min(a, b));
  const auto hi = static_cast<std::uint32_t>(std::max(a, b));
  return (static_cast<std::uint64_t>(lo) << 32) | hi;
}
std::uint64_t directed_key(int a, int b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
         static_cast<std::uint32_t>(b);
}
}  // namespace

Eigen::Vector3d TriMesh::normal(std::size_t t) const {
  const auto& tri = triangles[t];
  const Eigen::Vector3d n =
      (vertices[tri[1]] - vertices[tri[0]]).cross(vertices[tri[2]] - vertices[tri[0]]);
  const double len = n.norm();
  return len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
}

double TriMesh::area(std::size_t t) const {
  const auto& tri = triangles[t];
  return 0.5 *
         (vertices[tri[1]] - vertices[tri[0]]).cross(vertices[tri[2]] - vertices[tri[0]]).norm();
}

Eigen::Vector3d TriMesh::centroid(std::size_t t) const {
  const auto& tri = triangles[t];
  return (vertices[tri[0]] + vertices[tri[1]] + vertices[tri[2]]) / 3.0;
}

std::vector<std::size_t> weld_tracked(TriMesh& mesh, double tol_m) {
  // Uniform hash grid of cell size tol: two points within tol lie in neighbouring cells.
  const double cell = tol_m > 0 ? tol_m : std::numeric_limits<double>::min();
  auto cell_of = [&](const Eigen::Vector3d& p) {
    return std::array<std::int64_t, 3>{static_cast<std::int64_t>(std::floor(p.x() / cell)),
                                       static_cast<std::int64_t>(std::floor(p.y() / cell)),
                                       static_cast<std::int64_t>(std::floor(p.z() / cell))};
  };
  auto hash = [](const std::array<std::int64_t, 3>& c) {
    return static_cast<std::uint64_t>(c[0]) * 73856093ULL ^
           static_cast<std::uint64_t>(c[1]) * 19349663ULL ^
           static_cast<std::uint64_t>(c[2]) * 83492791ULL;
  };
  std::unordered_multimap<std::uint64_t, int> grid;
  grid.reserve(mesh.vertices.size() * 2);
  std::vector<Eigen::Vector3d> kept;
  std::vector<int> remap(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3d& p = mesh.vertices[i];
    const auto c = cell_of(p);
    int found = -1;
    for (int dx = -1; dx <= 1 && found < 0; ++dx)
      for (int dy = -1; dy <= 1 && found < 0; ++dy)
        for (int dz = -1; dz <= 1 && found < 0; ++dz) {
          const auto range = grid.equal_range(hash({c[0] + dx, c[1] + dy, c[2] + dz}));
          for (auto it = range.first; it != range.second; ++it) {
            if ((kept[it->second] - p).norm() <= tol_m) {
              found = it->second;
              break;
            }
          }
        }
    if (found < 0) {
      found = static_cast<int>(kept.size());
      kept.push_back(p);
      grid.emplace(hash(c), found);
    }
    remap[i] = found;
  }
  mesh.vertices = std::move(kept);
  // Triangles that collapsed (two corners welded together) carry no area: drop them.
  std::vector<std::array<int, 3>> tris;
  std::vector<std::size_t> origin;
  tris.reserve(mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    std::array<int, 3> tri{remap[mesh.triangles[t][0]], remap[mesh.triangles[t][1]],
                           remap[mesh.triangles[t][2]]};
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) continue;
    tris.push_back(tri);
    origin.push_back(t);
  }
  mesh.triangles = std::move(tris);
  return origin;
}

void TriMesh::weld(double tol_m) { weld_tracked(*this, tol_m); }

void TriMesh::append(const TriMesh& other) {
  const int shift = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  triangles.reserve(triangles.size() + other.triangles.size());
  for (const auto& t : other.triangles)
    triangles.push_back({t[0] + shift, t[1] + shift, t[2] + shift});
}

void TriMesh::transform(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation) {
  for (auto& v : vertices) v = rotation * v + translation;
  // A reflection (det < 0) would turn the mesh inside out; keep the outward orientation.
  if (rotation.determinant() < 0)
    for (auto& t : triangles) std::swap(t[1], t[2]);
}

std::vector<std::size_t> refine_tracked(TriMesh& mesh, double max_edge_m) {
  std::vector<std::size_t> parent(mesh.triangles.size());
  for (std::size_t t = 0; t < parent.size(); ++t) parent[t] = t;
  if (!(max_edge_m > 0) || !std::isfinite(max_edge_m)) return parent;
  // Rounding slack so that edges built to be exactly max_edge_m are not split.
  const double limit2 = max_edge_m * max_edge_m * (1.0 + 1e-10);
  // Edge → triangles using it. Longest-edge bisection of an edge splits every triangle on it,
  // so the mesh stays conforming (no hanging vertices) whatever order edges are split in.
  std::unordered_map<std::uint64_t, std::vector<int>> edge_tris;
  auto add_edges = [&](int t) {
    const auto& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) edge_tris[edge_key(tri[k], tri[(k + 1) % 3])].push_back(t);
  };
  auto remove_edges = [&](int t) {
    const auto& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      auto it = edge_tris.find(edge_key(tri[k], tri[(k + 1) % 3]));
      if (it == edge_tris.end()) continue;
      auto& v = it->second;
      v.erase(std::remove(v.begin(), v.end(), t), v.end());
      if (v.empty()) edge_tris.erase(it);
    }
  };
  for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) add_edges(t);
  auto edge_length2 = [&](int a, int b) {
    return (mesh.vertices[a] - mesh.vertices[b]).squaredNorm();
  };
  // Longest edge of triangle t as (local corner k, squared length): edge (tri[k], tri[k+1]).
  auto longest_of = [&](int t) {
    const auto& tri = mesh.triangles[t];
    int best = 0;
    double best2 = -1;
    for (int k = 0; k < 3; ++k)
      if (const double l2 = edge_length2(tri[k], tri[(k + 1) % 3]); l2 > best2) {
        best2 = l2;
        best = k;
      }
    return std::pair<int, double>{best, best2};
  };
  // Bisect edge (a, b) in every triangle that uses it; returns nothing, pushes the children.
  std::vector<int> work;
  auto bisect = [&](int a, int b) {
    const int m = static_cast<int>(mesh.vertices.size());
    mesh.vertices.push_back(0.5 * (mesh.vertices[a] + mesh.vertices[b]));
    const std::vector<int> sharing = edge_tris[edge_key(a, b)];
    for (int u : sharing) {
      const auto old = mesh.triangles[u];
      int k = 0;
      while (!((old[k] == a && old[(k + 1) % 3] == b) || (old[k] == b && old[(k + 1) % 3] == a)))
        ++k;
      const int p = old[k], q = old[(k + 1) % 3], r = old[(k + 2) % 3];
      remove_edges(u);
      // (p, q, r) → (p, m, r) + (m, q, r): both keep the orientation of the original.
      mesh.triangles[u] = {p, m, r};
      const int added = static_cast<int>(mesh.triangles.size());
      mesh.triangles.push_back({m, q, r});
      parent.push_back(parent[u]);
      add_edges(u);
      add_edges(added);
      work.push_back(u);
      work.push_back(added);
    }
  };
  // Rivara's longest-edge propagation path: an edge is only bisected when it is the longest
  // edge of every triangle using it, so every cut is a longest-edge bisection (angles stay
  // bounded away from zero and the process terminates); a neighbour whose longest edge is
  // another one is cut first.
  for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) work.push_back(t);
  constexpr double kTieSlack = 1.0 + 1e-12;
  while (!work.empty()) {
    const int t = work.back();
    work.pop_back();
    while (longest_of(t).second > limit2) {
      int cur = t;
      for (;;) {
        const auto [k, l2] = longest_of(cur);
        const auto& tri = mesh.triangles[cur];
        const int a = tri[k], b = tri[(k + 1) % 3];
        int next = -1;
        for (int u : edge_tris[edge_key(a, b)])
          if (u != cur && longest_of(u).second > l2 * kTieSlack) next = u;
        if (next < 0) {
          bisect(a, b);
          break;
        }
        cur = next;
      }
    }
  }
  return parent;
}

void TriMesh::refine_to(double max_edge_m) { refine_tracked(*this, max_edge_m); }

std::vector<std::array<int, 2>> boundary_edges(const TriMesh& mesh) {
  std::unordered_map<std::uint64_t, int> count;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) ++count[edge_key(t[k], t[(k + 1) % 3])];
  std::vector<std::array<int, 2>> out;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k)
      if (count[edge_key(t[k], t[(k + 1) % 3])] == 1) out.push_back({t[k], t[(k + 1) % 3]});
  return out;
}

bool TriMesh::is_watertight() const {
  if (triangles.empty()) return false;
  // Each directed edge must occur once and its reverse once: every edge has exactly two
  // triangles and they traverse it in opposite directions (consistent orientation).
  std::unordered_map<std::uint64_t, int> directed;
  directed.reserve(triangles.size() * 3);
  for (const auto& t : triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return false;
    for (int k = 0; k < 3; ++k) ++directed[directed_key(t[k], t[(k + 1) % 3])];
  }
  for (const auto& [key, n] : directed) {
    if (n != 1) return false;
    const int a = static_cast<int>(key >> 32), b = static_cast<int>(key & 0xffffffffULL);
    auto it = directed.find(directed_key(b, a));
    if (it == directed.end() || it->second != 1) return false;
  }
  return true;
}

double TriMesh::volume() const {
  if (vertices.empty()) return 0.0;
  // V = Σ (a · (b × c)) / 6 with corners taken relative to a reference point (the first vertex)
  // to avoid cancellation far from the origin.
  const Eigen::Vector3d o = vertices.front();
  double six_v = 0.0;
  for (const auto& t : triangles) {
    const Eigen::Vector3d a = vertices[t[0]] - o, b = vertices[t[1]] - o, c = vertices[t[2]] - o;
    six_v += a.dot(b.cross(c));
  }
  return six_v / 6.0;
}

double surface_area(const TriMesh& mesh) {
  double a = 0;
  for (std::size_t t = 0; t < mesh.size(); ++t) a += mesh.area(t);
  return a;
}

double longest_edge(const TriMesh& mesh) {
  double l2 = 0;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k)
      l2 = std::max(l2, (mesh.vertices[t[(k + 1) % 3]] - mesh.vertices[t[k]]).squaredNorm());
  return std::sqrt(l2);
}

}  // namespace auger::meshes
