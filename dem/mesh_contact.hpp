#pragma once
// Sphere–triangle contact geometry (PHYSICS.md "Triangle-mesh geometry", first part).
//
// A sphere touches a triangle at the triangle's closest point to its centre, which lies in the
// face, on an edge or at a vertex. A mesh of many triangles shares edges and vertices, so the
// raw per-triangle contacts count a shared feature several times; resolve_mesh_contacts keeps
// one contact per distinct touching feature (rule below), so a sphere on a flat mesh feels one
// plane wherever it is.
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products
#include <vector>

#include "meshes/trimesh.hpp"

namespace auger::dem {

/// Regions of a triangle (a, b, c) for closest points.
enum TriangleRegion : int {
  kRegionFace = 0,
  kRegionEdgeAB = 1,
  kRegionEdgeBC = 2,
  kRegionEdgeCA = 3,
  kRegionVertexA = 4,
  kRegionVertexB = 5,
  kRegionVertexC = 6,
};

struct TrianglePoint {
  Eigen::Vector3d point;
  int region;  // 0 face, 1..3 edge (ab, bc, ca), 4..6 vertex (a, b, c)
};

/// Closest point of triangle (a, b, c) to p, with its region (Ericson, Real-Time Collision
/// Detection, §5.1.5: Voronoi regions by barycentric tests; no square roots).
TrianglePoint closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                        const Eigen::Vector3d& b, const Eigen::Vector3d& c);

struct MeshContactPoint {
  int triangle;              // index into mesh.triangles
  Eigen::Vector3d point;     // contact point on the triangle, m
  Eigen::Vector3d normal;    // unit, from the wall to the sphere centre
  double overlap_m;          // radius − distance (> 0 overlapping)
  int region = kRegionFace;  // where on the triangle (TriangleRegion)
};

/// The distinct contacts of a sphere (centre, radius) with ONE mesh, from its candidate
/// triangles; a triangle counts when overlap > −range_m (range_m ≥ 0 for cohesive walls).
///
/// Rule (order-independent up to ties): candidates are sorted face contacts first, then edge
/// and vertex contacts, each by distance. A candidate is kept only if its point lies strictly
/// in front of the tangent plane of every contact already kept, (q − p_k)·n_k > tol with
/// tol = 1e-9 R. Consequences:
///  - flat mesh: the face contact is kept; the neighbours' edge/vertex points lie in its plane
///    and are dropped; over a shared edge or vertex the same point arrives several times and
///    is kept once — a sphere crossing the mesh sees one plane;
///  - concave corner (floor and wall): each face point is in front of the other's plane: both
///    kept;
///  - convex ridge or corner: the far side lies behind the kept plane: one contact, as for the
///    solid the mesh bounds.
/// A centre lying exactly on a triangle takes the triangle's right-hand normal. `out` is
/// cleared first.
/// The candidates are the range [candidates_begin, candidates_end) (a broad-phase cell's list).
void resolve_mesh_contacts(const Eigen::Vector3d& centre, double radius, double range_m,
                           const int* candidates_begin, const int* candidates_end,
                           const meshes::TriMesh& mesh, std::vector<MeshContactPoint>& out);
inline void resolve_mesh_contacts(const Eigen::Vector3d& centre, double radius, double range_m,
                                  const std::vector<int>& candidate_triangles,
                                  const meshes::TriMesh& mesh, std::vector<MeshContactPoint>& out) {
  resolve_mesh_contacts(centre, radius, range_m, candidate_triangles.data(),
                        candidate_triangles.data() + candidate_triangles.size(), mesh, out);
}

}  // namespace auger::dem
