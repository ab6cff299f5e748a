// Conservative DEM → FE force mapping (see force_map.hpp for the method).
#include "coupling/force_map.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace auger::coupling {

namespace {
constexpr int kProjectionIterations = 30;
constexpr double kProjectionStep = 1e-13;  // stop when (ξ, η) moves less than this
// Correction passes: the second removes the rounding left by the first.
constexpr int kCorrectionPasses = 2;

Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& r) {
  Eigen::Matrix3d m;
  m << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  return m;
}
}  // namespace

void TriangleLoads::check() const {
  const std::size_t n = centroid.size();
  if (force.size() != n || area_m2.size() != n ||
      (!wear_volume_m3.empty() && wear_volume_m3.size() != n))
    throw RunError(
        fmt::format("triangle loads: {} centroids but {} forces, {} areas and {} wear volumes "
                    "(expected one of each per triangle)",
                    n, force.size(), area_m2.size(), wear_volume_m3.size()));
  for (std::size_t i = 0; i < n; ++i)
    if (!centroid[i].allFinite() || !force[i].allFinite() || !std::isfinite(area_m2[i]) ||
        (!wear_volume_m3.empty() && !std::isfinite(wear_volume_m3[i])))
      throw RunError(fmt::format("triangle loads: triangle {} has a non-finite value", i));
}

ForceResultant resultant(const std::vector<Eigen::Vector3d>& points,
                         const std::vector<Eigen::Vector3d>& forces, const Eigen::Vector3d& point) {
  ForceResultant r;
  for (std::size_t i = 0; i < points.size(); ++i) {
    r.force += forces[i];
    r.moment += (points[i] - point).cross(forces[i]);
  }
  return r;
}

std::array<double, 4> bilinear_weights(double xi, double eta) {
  return {(1 - xi) * (1 - eta), xi * (1 - eta), xi * eta, (1 - xi) * eta};
}

FaceProjection project_onto_face(const FeSurface& s, int q, const Eigen::Vector3d& x) {
  const auto& quad = s.quads[q];
  const Eigen::Vector3d &p0 = s.nodes[quad[0]], &p1 = s.nodes[quad[1]], &p2 = s.nodes[quad[2]],
                        &p3 = s.nodes[quad[3]];
  // X(ξ, η) = Σ N_a p_a; X_ξη = p0 − p1 + p2 − p3 (the twist of a non-planar face).
  const Eigen::Vector3d twist = p0 - p1 + p2 - p3;
  double xi = 0.5, eta = 0.5;
  auto point_at = [&](double a, double b) {
    const auto w = bilinear_weights(a, b);
    return Eigen::Vector3d(w[0] * p0 + w[1] * p1 + w[2] * p2 + w[3] * p3);
  };
  for (int it = 0; it < kProjectionIterations; ++it) {
    const Eigen::Vector3d r = point_at(xi, eta) - x;
    const Eigen::Vector3d d_xi = (1 - eta) * (p1 - p0) + eta * (p2 - p3);
    const Eigen::Vector3d d_eta = (1 - xi) * (p3 - p0) + xi * (p2 - p1);
    Eigen::Matrix2d h;
    h << d_xi.dot(d_xi), d_xi.dot(d_eta) + r.dot(twist), d_xi.dot(d_eta) + r.dot(twist),
        d_eta.dot(d_eta);
    // Newton on |X − x|²/2; Gauss–Newton (no twist term) where that Hessian is not positive.
    if (h.determinant() <= 0 || h(0, 0) <= 0) h(0, 1) = h(1, 0) = d_xi.dot(d_eta);
    const Eigen::Vector2d g(d_xi.dot(r), d_eta.dot(r));
    const Eigen::Vector2d step = -h.ldlt().solve(g);
    if (!step.allFinite()) break;
    const double nxi = std::clamp(xi + step.x(), 0.0, 1.0),
                 neta = std::clamp(eta + step.y(), 0.0, 1.0);
    const double moved = std::abs(nxi - xi) + std::abs(neta - eta);
    xi = nxi;
    eta = neta;
    if (moved < kProjectionStep) break;
  }
  FaceProjection p;
  p.face = q;
  p.xi = xi;
  p.eta = eta;
  p.point = point_at(xi, eta);
  p.distance2 = (p.point - x).squaredNorm();
  return p;
}

ForceMapping map_forces(const TriangleLoads& loads, const FeSurface& surface,
                        const Eigen::Vector3d& axis_point, const Eigen::Vector3d& axis_dir) {
  loads.check();
  if (surface.quads.empty()) throw RunError("force mapping: the FE surface has no faces");
  const int nq = static_cast<int>(surface.quads.size());
  for (const auto& q : surface.quads)
    for (int a : q)
      if (a < 0 || a >= static_cast<int>(surface.nodes.size()))
        throw RunError(fmt::format("force mapping: FE face node {} out of range (0..{})", a,
                                   surface.nodes.size()));
  if (!(axis_dir.norm() > 0)) throw RunError("force mapping: the axis direction is zero");

  ForceMapping out;
  out.nodal_force.assign(surface.nodes.size(), Eigen::Vector3d::Zero());
  out.dem = resultant(loads.centroid, loads.force, axis_point);
  out.dem_torque_nm = out.dem.moment.dot(axis_dir.normalized());

  // Bounding spheres of the faces for a cheap lower bound of the distance.
  std::vector<Eigen::Vector3d> centre(nq);
  std::vector<double> radius(nq);
  for (int q = 0; q < nq; ++q) {
    const auto& f = surface.quads[q];
    centre[q] = 0.25 * (surface.nodes[f[0]] + surface.nodes[f[1]] + surface.nodes[f[2]] +
                        surface.nodes[f[3]]);
    radius[q] = 0;
    for (int a : f) radius[q] = std::max(radius[q], (surface.nodes[a] - centre[q]).norm());
  }

  std::vector<char> loaded(nq, 0);
  for (std::size_t i = 0; i < loads.size(); ++i) {
    if (loads.force[i].squaredNorm() == 0) continue;
    const Eigen::Vector3d& x = loads.centroid[i];
    // Start from the face with the nearest centre, then visit only faces that can beat it.
    int first = 0;
    double first_d = std::numeric_limits<double>::infinity();
    for (int q = 0; q < nq; ++q)
      if (const double d = (x - centre[q]).squaredNorm(); d < first_d) {
        first_d = d;
        first = q;
      }
    FaceProjection best = project_onto_face(surface, first, x);
    for (int q = 0; q < nq; ++q) {
      if (q == first) continue;
      const double lower = std::max(0.0, (x - centre[q]).norm() - radius[q]);
      if (lower * lower >= best.distance2) continue;
      const FaceProjection p = project_onto_face(surface, q, x);
      if (p.distance2 < best.distance2) best = p;
    }
    out.max_projection_distance_m =
        std::max(out.max_projection_distance_m, std::sqrt(best.distance2));
    const auto w = bilinear_weights(best.xi, best.eta);
    for (int k = 0; k < 4; ++k)
      out.nodal_force[surface.quads[best.face][k]] += w[k] * loads.force[i];
    loaded[best.face] = 1;
  }

  // Nodes of the loaded faces carry the correction.
  std::vector<char> in_support(surface.nodes.size(), 0);
  for (int q = 0; q < nq; ++q)
    if (loaded[q]) {
      ++out.loaded_faces;
      for (int a : surface.quads[q]) in_support[a] = 1;
    }
  std::vector<int> support;
  for (std::size_t a = 0; a < in_support.size(); ++a)
    if (in_support[a]) support.push_back(static_cast<int>(a));

  if (!support.empty()) {
    // Work about the support's centroid c with lengths scaled by its rms radius L, so the 6 × 6
    // system is well conditioned whatever the units and the position of the axis point.
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int a : support) c += surface.nodes[a];
    c /= static_cast<double>(support.size());
    double l2 = 0;
    for (int a : support) l2 += (surface.nodes[a] - c).squaredNorm();
    const double L = l2 > 0 ? std::sqrt(l2 / support.size()) : 1.0;
    Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
    for (int a : support) {
      const Eigen::Matrix3d R = cross_matrix((surface.nodes[a] - c) / L);
      A.block<3, 3>(0, 0) += Eigen::Matrix3d::Identity();
      A.block<3, 3>(0, 3) += R.transpose();
      A.block<3, 3>(3, 0) += R;
      A.block<3, 3>(3, 3) += R * R.transpose();
    }
    const auto solver = A.completeOrthogonalDecomposition();
    const ForceResultant target = resultant(loads.centroid, loads.force, c);
    double spread_norm2 = 0;
    for (int a : support) spread_norm2 += out.nodal_force[a].squaredNorm();
    double correction_norm2 = 0;
    std::vector<Eigen::Vector3d> node_points(support.size()), node_forces(support.size());
    for (int pass = 0; pass < kCorrectionPasses; ++pass) {
      for (std::size_t k = 0; k < support.size(); ++k) {
        node_points[k] = surface.nodes[support[k]];
        node_forces[k] = out.nodal_force[support[k]];
      }
      const ForceResultant now = resultant(node_points, node_forces, c);
      Eigen::Matrix<double, 6, 1> d;
      d.head<3>() = target.force - now.force;
      d.tail<3>() = (target.moment - now.moment) / L;
      const Eigen::Matrix<double, 6, 1> y = solver.solve(d);
      for (int a : support) {
        const Eigen::Vector3d df = y.head<3>() + y.tail<3>().cross((surface.nodes[a] - c) / L);
        out.nodal_force[a] += df;
        if (pass == 0) correction_norm2 += df.squaredNorm();
      }
    }
    out.correction_ratio = spread_norm2 > 0 ? std::sqrt(correction_norm2 / spread_norm2) : 0.0;
  }
  out.fe = resultant(surface.nodes, out.nodal_force, axis_point);
  return out;
}

std::vector<Eigen::Vector3d> map_forces_conservative(const TriangleLoads& loads,
                                                     const FeSurface& surface,
                                                     const Eigen::Vector3d& axis_point,
                                                     const Eigen::Vector3d& axis_dir) {
  return map_forces(loads, surface, axis_point, axis_dir).nodal_force;
}

}  // namespace auger::coupling
