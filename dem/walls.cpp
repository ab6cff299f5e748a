#include "dem/walls.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "dem/mesh_contact.hpp"

namespace auger::dem {

Eigen::Matrix3d RigidMotion::rotation(double t) const {
  return Eigen::AngleAxisd(angle(t), axis).toRotationMatrix();
}

namespace {
/// Grid cells beyond which the broad phase grows its cells instead (memory bound).
constexpr double kMaxMeshGridCells = 4.0e6;
}  // namespace

void MeshWall::prepare(double margin, double cell_m) {
  const std::size_t nt = mesh.triangles.size();
  normal_impulse_ns.assign(nt, 0.0);
  tangential_impulse_ns.assign(nt, 0.0);
  sliding_distance_m.assign(nt, 0.0);
  wear_volume_m3.assign(nt, 0.0);
  load_n.assign(nt, Vector3::Zero());
  margin_m = margin;
  if (nt == 0) {
    gx = gy = gz = 0;
    cell_start.assign(1, 0);
    return;
  }
  Vector3 lo = Vector3::Constant(1e300), hi = Vector3::Constant(-1e300);
  for (const auto& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  lo -= Vector3::Constant(margin);
  hi += Vector3::Constant(margin);
  // Cells of half the requested size: a centre's candidates are the triangles within margin of
  // its cell, and a smaller cell lists fewer beyond the sphere's reach.
  grid_cell_m = 0.5 * cell_m;
  const Vector3 ext = hi - lo;
  while ((std::floor(ext.x() / grid_cell_m) + 1) * (std::floor(ext.y() / grid_cell_m) + 1) *
             (std::floor(ext.z() / grid_cell_m) + 1) >
         kMaxMeshGridCells)
    grid_cell_m *= 1.25;
  grid_origin = lo;
  gx = static_cast<int>(ext.x() / grid_cell_m) + 1;
  gy = static_cast<int>(ext.y() / grid_cell_m) + 1;
  gz = static_cast<int>(ext.z() / grid_cell_m) + 1;
  const std::size_t ncell = static_cast<std::size_t>(gx) * gy * gz;
  std::vector<std::vector<int>> lists(ncell);
  for (std::size_t t = 0; t < nt; ++t) {
    Vector3 tlo = Vector3::Constant(1e300), thi = Vector3::Constant(-1e300);
    for (int k = 0; k < 3; ++k) {
      const Vector3& v = mesh.vertices[mesh.triangles[t][k]];
      tlo = tlo.cwiseMin(v);
      thi = thi.cwiseMax(v);
    }
    tlo -= Vector3::Constant(margin);
    thi += Vector3::Constant(margin);
    const Eigen::Vector3i a = ((tlo - grid_origin) / grid_cell_m).cast<int>().cwiseMax(0);
    const Eigen::Vector3i b = ((thi - grid_origin) / grid_cell_m)
                                  .cast<int>()
                                  .cwiseMin(Eigen::Vector3i(gx - 1, gy - 1, gz - 1));
    // A cell lists the triangle when the triangle comes within margin of some point of the
    // cell: tested conservatively as the distance from the cell centre to the triangle against
    // margin + half the cell diagonal. The bounding box alone lists a long slanted triangle
    // (a bin wall strip, a flight edge) in every cell of its box.
    const Vector3& va = mesh.vertices[mesh.triangles[t][0]];
    const Vector3& vb = mesh.vertices[mesh.triangles[t][1]];
    const Vector3& vc = mesh.vertices[mesh.triangles[t][2]];
    const double reach = margin + 0.5 * std::sqrt(3.0) * grid_cell_m;
    for (int z = a.z(); z <= b.z(); ++z)
      for (int y = a.y(); y <= b.y(); ++y)
        for (int x = a.x(); x <= b.x(); ++x) {
          const Vector3 centre = grid_origin + grid_cell_m * Vector3(x + 0.5, y + 0.5, z + 0.5);
          if ((closest_point_on_triangle(centre, va, vb, vc).point - centre).squaredNorm() >
              reach * reach)
            continue;
          lists[(static_cast<std::size_t>(z) * gy + y) * gx + x].push_back(static_cast<int>(t));
        }
  }
  cell_start.assign(ncell + 1, 0);
  for (std::size_t c = 0; c < ncell; ++c)
    cell_start[c + 1] = cell_start[c] + static_cast<int>(lists[c].size());
  cell_triangles.clear();
  cell_triangles.reserve(cell_start[ncell]);
  for (auto& l : lists) cell_triangles.insert(cell_triangles.end(), l.begin(), l.end());
}

std::pair<const int*, const int*> MeshWall::candidates(const Vector3& x_ref) const {
  if (gx == 0) return {nullptr, nullptr};
  const Vector3 r = (x_ref - grid_origin) / grid_cell_m;
  if (!(r.x() >= 0 && r.y() >= 0 && r.z() >= 0)) return {nullptr, nullptr};
  const int x = static_cast<int>(r.x()), y = static_cast<int>(r.y()), z = static_cast<int>(r.z());
  if (x >= gx || y >= gy || z >= gz) return {nullptr, nullptr};
  const std::size_t c = (static_cast<std::size_t>(z) * gy + y) * gx + x;
  return {cell_triangles.data() + cell_start[c], cell_triangles.data() + cell_start[c + 1]};
}

double MeshWall::triangle_area_m2(int t) const {
  const auto& tri = mesh.triangles[t];
  const Vector3 a = mesh.vertices[tri[0]], b = mesh.vertices[tri[1]], c = mesh.vertices[tri[2]];
  return 0.5 * (b - a).cross(c - a).norm();
}

}  // namespace auger::dem
