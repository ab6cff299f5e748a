// Conservative force mapping: totals and moments kept to 1e-10 for random loads on a curved
// (helicoid) FE surface; a uniform pressure gives the consistent nodal loads p·h² inside a plate.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <random>

#include "core/error.hpp"
#include "coupling/force_map.hpp"
#include "meshes/helicoid.hpp"

using namespace auger::coupling;

namespace {
// FE surface on the upper face of a helicoid blade: nr × nt bilinear quads.
FeSurface blade_surface(const auger::meshes::HelicoidParam& h, int nr, int nt) {
  FeSurface s;
  for (int j = 0; j <= nt; ++j)
    for (int i = 0; i <= nr; ++i)
      s.nodes.push_back(
          h.point(h.r_inner_m + (h.r_outer_m - h.r_inner_m) * i / nr, h.theta_end() * j / nt, 1.0));
  auto id = [&](int i, int j) { return j * (nr + 1) + i; };
  for (int j = 0; j < nt; ++j)
    for (int i = 0; i < nr; ++i)
      s.quads.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return s;
}

auger::meshes::HelicoidParam default_blade() {
  auger::meshes::HelicoidParam h;
  h.r_inner_m = 0.0125;
  h.r_outer_m = 0.04;
  h.pitch_m = 0.06;
  h.thickness_m = 0.003;
  h.turns = 1.5;
  h.z_start_m = 0.035;
  return h;
}
}  // namespace

TEST(ForceMap, RandomLoadsKeepTotalForceAndMomentTo1e10) {
  const auto h = default_blade();
  const FeSurface fe = blade_surface(h, 4, 72);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1), f(-5, 5), off(-0.002, 0.002);
  TriangleLoads loads;
  std::vector<Eigen::Vector3d> on_surface;
  for (int i = 0; i < 3000; ++i) {
    const double r = h.r_inner_m + (h.r_outer_m - h.r_inner_m) * u(rng),
                 th = h.theta_end() * u(rng);
    // DEM triangles near, not on, the FE face (a faceted surface 1–2 mm away).
    on_surface.push_back(h.point(r, th, 1.0));
    loads.centroid.push_back(on_surface.back() + Eigen::Vector3d(off(rng), off(rng), off(rng)));
    loads.force.emplace_back(f(rng), f(rng), f(rng) - 3.0);
    loads.area_m2.push_back(1e-5);
  }
  const Eigen::Vector3d axis_point(0.001, -0.002, 0.3), axis_dir(0, 0, 1);
  const ForceMapping m = map_forces(loads, fe, axis_point, axis_dir);
  ASSERT_EQ(m.nodal_force.size(), fe.nodes.size());
  double force_scale = 0, moment_scale = 0;
  for (std::size_t i = 0; i < loads.size(); ++i) {
    force_scale += loads.force[i].norm();
    moment_scale += (loads.centroid[i] - axis_point).norm() * loads.force[i].norm();
  }
  // Recompute independently of the mapping's own report.
  ForceResultant dem = resultant(loads.centroid, loads.force, axis_point);
  ForceResultant fem = resultant(fe.nodes, m.nodal_force, axis_point);
  EXPECT_LT((fem.force - dem.force).norm(), 1e-10 * force_scale);
  EXPECT_LT((fem.moment - dem.moment).norm(), 1e-10 * moment_scale);
  EXPECT_LT((m.fe.moment - dem.moment).norm(), 1e-10 * moment_scale);
  EXPECT_NEAR(m.dem_torque_nm, dem.moment.z(), 1e-12 * moment_scale);
  // The same about any other point (force and moment both kept).
  const Eigen::Vector3d other(0.3, 0.1, -0.2);
  EXPECT_LT((resultant(fe.nodes, m.nodal_force, other).moment -
             resultant(loads.centroid, loads.force, other).moment)
                .norm(),
            1e-10 * moment_scale * 10);
  EXPECT_LE(m.max_projection_distance_m, 0.0035);
  EXPECT_GT(m.correction_ratio, 0);     // points off the surface: a moment to restore
  EXPECT_LT(m.correction_ratio, 0.05);  // ... but a small one
  // The check is sharp: the same forces at the points on the surface they were offset from
  // (by ≤ 2 mm) already change the moment by far more than 1e-10 (what spreading without the
  // correction step would leave).
  EXPECT_GT((resultant(on_surface, loads.force, axis_point).moment - dem.moment).norm(),
            1e-6 * moment_scale);
}

TEST(ForceMap, UniformPressureGivesConsistentNodalLoadsAwayFromEdges) {
  // Plate [0, 0.2] × [0, 0.1] at z = 0.05, FE quads of h = 0.02 m; DEM triangles 1/10 the size
  // with F = −p A e_z at their centroids. Consistent nodal load of a bilinear quad mesh under
  // uniform p: p h² at interior nodes, p h²/2 on edges, p h²/4 at corners.
  const double p = 2.0e4, h = 0.02, z = 0.05;
  const int nx = 10, ny = 5;
  FeSurface fe;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) fe.nodes.emplace_back(i * h, j * h, z);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      fe.quads.push_back({j * (nx + 1) + i, j * (nx + 1) + i + 1, (j + 1) * (nx + 1) + i + 1,
                          (j + 1) * (nx + 1) + i});
  TriangleLoads loads;
  const int m = 10 * nx, n = 10 * ny;
  const double d = h / 10;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < m; ++i) {
      const Eigen::Vector3d a(i * d, j * d, z), b((i + 1) * d, j * d, z),
          c((i + 1) * d, (j + 1) * d, z), e(i * d, (j + 1) * d, z);
      for (const auto& tri :
           {std::array<Eigen::Vector3d, 3>{a, b, c}, std::array<Eigen::Vector3d, 3>{a, c, e}}) {
        loads.centroid.push_back((tri[0] + tri[1] + tri[2]) / 3);
        loads.area_m2.push_back(0.5 * d * d);
        loads.force.push_back(Eigen::Vector3d(0, 0, -p * 0.5 * d * d));
      }
    }
  const auto f = map_forces_conservative(loads, fe, {0.1, 0.05, 0}, {0, 0, 1});
  for (int j = 1; j < ny; ++j)
    for (int i = 1; i < nx; ++i) {
      const Eigen::Vector3d& fi = f[j * (nx + 1) + i];
      EXPECT_NEAR(fi.z(), -p * h * h, 2e-3 * p * h * h) << i << "," << j;
      EXPECT_NEAR(fi.x(), 0.0, 1e-9 * p * h * h);
      EXPECT_NEAR(fi.y(), 0.0, 1e-9 * p * h * h);
    }
  EXPECT_NEAR(f[0].z(), -p * h * h / 4, 2e-3 * p * h * h);  // corner
  EXPECT_NEAR(f[5].z(), -p * h * h / 2, 2e-3 * p * h * h);  // edge
}

TEST(ForceMap, ProjectionOfAPointAboveAFaceAndClampingOutside) {
  FeSurface fe;
  fe.nodes = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}};
  fe.quads = {{0, 1, 2, 3}};
  const FaceProjection p = project_onto_face(fe, 0, {0.5, 0.25, 0.3});
  EXPECT_NEAR(p.xi, 0.25, 1e-12);
  EXPECT_NEAR(p.eta, 0.25, 1e-12);
  EXPECT_NEAR(std::sqrt(p.distance2), 0.3, 1e-12);
  const FaceProjection q = project_onto_face(fe, 0, {3, 2, 0});
  EXPECT_NEAR(q.xi, 1.0, 1e-15);
  EXPECT_NEAR(q.eta, 1.0, 1e-15);
  const auto w = bilinear_weights(0.3, 0.6);
  EXPECT_NEAR(w[0] + w[1] + w[2] + w[3], 1.0, 1e-15);
  // A twisted face: the projection is the true closest point (gradient ⟂ both tangents).
  FeSurface tw;
  tw.nodes = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.5}, {0, 1, -0.2}};
  tw.quads = {{0, 1, 2, 3}};
  const Eigen::Vector3d x(0.4, 0.6, 0.5);
  const FaceProjection t = project_onto_face(tw, 0, x);
  const Eigen::Vector3d dxi =
      (1 - t.eta) * (tw.nodes[1] - tw.nodes[0]) + t.eta * (tw.nodes[2] - tw.nodes[3]);
  const Eigen::Vector3d deta =
      (1 - t.xi) * (tw.nodes[3] - tw.nodes[0]) + t.xi * (tw.nodes[2] - tw.nodes[1]);
  EXPECT_NEAR((t.point - x).dot(dxi), 0, 1e-12);
  EXPECT_NEAR((t.point - x).dot(deta), 0, 1e-12);
}

TEST(ForceMap, BadInputIsARunError) {
  FeSurface fe;
  TriangleLoads loads;
  loads.centroid = {{0, 0, 0}};
  loads.force = {{1, 0, 0}};
  loads.area_m2 = {1};
  EXPECT_THROW(map_forces(loads, fe, {0, 0, 0}, {0, 0, 1}), auger::RunError);  // no faces
  fe.nodes = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  fe.quads = {{0, 1, 2, 7}};
  EXPECT_THROW(map_forces(loads, fe, {0, 0, 0}, {0, 0, 1}), auger::RunError);  // node out of range
  fe.quads = {{0, 1, 2, 3}};
  loads.area_m2.clear();
  EXPECT_THROW(map_forces(loads, fe, {0, 0, 0}, {0, 0, 1}), auger::RunError);  // sizes disagree
}
