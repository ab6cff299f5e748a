// Sphere–triangle contact geometry; see dem/mesh_contact.hpp for the rule.
#include "dem/mesh_contact.hpp"

#include <algorithm>
#include <cmath>

namespace auger::dem {

using Vec3 = Eigen::Vector3d;

TrianglePoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b,
                                        const Vec3& c) {
  // Ericson §5.1.5. d1..d6 are projections that locate p among the Voronoi regions.
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {a, kRegionVertexA};
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {b, kRegionVertexB};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {a + v * ab, kRegionEdgeAB};
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {c, kRegionVertexC};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {a + w * ac, kRegionEdgeCA};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {b + w * (c - b), kRegionEdgeBC};
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {a + ab * v + ac * w, kRegionFace};
}

void resolve_mesh_contacts(const Vec3& centre, double radius, double range_m,
                           const int* candidates_begin, const int* candidates_end,
                           const meshes::TriMesh& mesh, std::vector<MeshContactPoint>& out) {
  out.clear();
  const double reach = radius + range_m;
  for (const int* it = candidates_begin; it != candidates_end; ++it) {
    const int t = *it;
    const auto& tri = mesh.triangles[static_cast<std::size_t>(t)];
    const Vec3& a = mesh.vertices[static_cast<std::size_t>(tri[0])];
    const Vec3& b = mesh.vertices[static_cast<std::size_t>(tri[1])];
    const Vec3& c = mesh.vertices[static_cast<std::size_t>(tri[2])];
    // Cheap reject: the centre farther than `reach` outside the triangle's bounding box.
    if ((centre.array() + reach < a.array().min(b.array()).min(c.array())).any() ||
        (centre.array() - reach > a.array().max(b.array()).max(c.array())).any())
      continue;
    const TrianglePoint q = closest_point_on_triangle(centre, a, b, c);
    const Vec3 d = centre - q.point;
    const double dist2 = d.squaredNorm();
    if (dist2 >= reach * reach) continue;
    const double dist = std::sqrt(dist2);
    Vec3 n;
    if (dist > 0) {
      n = d / dist;
    } else {
      n = (b - a).cross(c - a).normalized();  // centre on the triangle: right-hand normal
    }
    out.push_back({t, q.point, n, radius - dist, q.region});
  }
  if (out.size() < 2) return;
  // Faces first, then edges and vertices; nearest first within each class.
  std::sort(out.begin(), out.end(), [](const MeshContactPoint& x, const MeshContactPoint& y) {
    const bool fx = x.region == kRegionFace, fy = y.region == kRegionFace;
    if (fx != fy) return fx;
    if (x.overlap_m != y.overlap_m) return x.overlap_m > y.overlap_m;
    return x.triangle < y.triangle;  // deterministic ties
  });
  // Relative tolerance of "in the plane": far above round-off (~1e-16 of the coordinates),
  // far below any geometric feature of a sphere-sized mesh.
  constexpr double kPlaneTolerancePerRadius = 1e-9;
  const double tol = kPlaneTolerancePerRadius * radius;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    bool in_front = true;
    for (std::size_t k = 0; k < kept && in_front; ++k) {
      in_front = (out[i].point - out[k].point).dot(out[k].normal) > tol;
    }
    if (in_front) out[kept++] = out[i];
  }
  out.resize(kept);
}

}  // namespace auger::dem
