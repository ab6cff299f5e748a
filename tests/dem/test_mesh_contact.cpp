// Sphere–triangle geometry (PHYSICS.md "Triangle-mesh geometry"): closest-point regions and
// one contact per touched feature of a mesh.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <numeric>
#include <random>

#include "dem/contact.hpp"
#include "dem/mesh_contact.hpp"

namespace auger::dem {
namespace {

const Vec3 kA(0, 0, 0), kB(1, 0, 0), kC(0, 1, 0);

TEST(ClosestPoint, EveryRegionOfATriangle) {
  struct Case {
    Vec3 p, expected;
    int region;
  };
  const Case cases[] = {
      {{0.2, 0.2, 0.5}, {0.2, 0.2, 0}, kRegionFace},
      {{0.2, 0.2, -0.3}, {0.2, 0.2, 0}, kRegionFace},
      {{0.5, -0.4, 0.1}, {0.5, 0, 0}, kRegionEdgeAB},
      {{0.8, 0.8, 0.2}, {0.5, 0.5, 0}, kRegionEdgeBC},
      {{-0.3, 0.6, 0}, {0, 0.6, 0}, kRegionEdgeCA},
      {{-0.5, -0.5, 1}, {0, 0, 0}, kRegionVertexA},
      {{2, -0.1, 0}, {1, 0, 0}, kRegionVertexB},
      {{-0.1, 3, 0.4}, {0, 1, 0}, kRegionVertexC},
  };
  for (const Case& c : cases) {
    const TrianglePoint q = closest_point_on_triangle(c.p, kA, kB, kC);
    EXPECT_EQ(q.region, c.region) << c.p.transpose();
    EXPECT_NEAR((q.point - c.expected).norm(), 0.0, 1e-15) << c.p.transpose();
  }
}

TEST(ClosestPoint, IsTheMinimumOverTheTriangle) {
  // Against brute force over a fine barycentric grid, for random points and a skew triangle.
  const Vec3 a(0.1, -0.2, 0.3), b(1.3, 0.1, -0.2), c(0.4, 0.9, 0.5);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 2.0);
  const int n = 200;
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const TrianglePoint q = closest_point_on_triangle(p, a, b, c);
    double best = 1e300;
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        const Vec3 x = a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n);
        best = std::min(best, (p - x).norm());
      }
    }
    EXPECT_LE((p - q.point).norm(), best + 1e-12);
    EXPECT_GT((p - q.point).norm(), best - 0.01);  // grid resolution
  }
}

// A flat square [0, L]² at z = 0 of 2 k² triangles (alternating diagonals, so vertices are
// shared by 4, 6 or 8 triangles), welded.
meshes::TriMesh flat_square(double side_m, int k) {
  meshes::TriMesh m;
  for (int j = 0; j <= k; ++j)
    for (int i = 0; i <= k; ++i) m.vertices.emplace_back(side_m * i / k, side_m * j / k, 0.0);
  auto id = [k](int i, int j) { return j * (k + 1) + i; };
  for (int j = 0; j < k; ++j) {
    for (int i = 0; i < k; ++i) {
      const int v00 = id(i, j), v10 = id(i + 1, j), v01 = id(i, j + 1), v11 = id(i + 1, j + 1);
      if ((i + j) % 2 == 0) {
        m.triangles.push_back({v00, v10, v11});
        m.triangles.push_back({v00, v11, v01});
      } else {
        m.triangles.push_back({v00, v10, v01});
        m.triangles.push_back({v10, v11, v01});
      }
    }
  }
  return m;
}

std::vector<int> all_triangles(const meshes::TriMesh& m) {
  std::vector<int> v(m.triangles.size());
  std::iota(v.begin(), v.end(), 0);
  return v;
}

TEST(MeshContacts, SphereCrossingAFlatMeshFeelsOnePlane) {
  const double side = 0.02, radius = 0.004, overlap = 5e-5;
  const meshes::TriMesh mesh = flat_square(side, 8);  // 2.5 mm cells: smaller than the sphere
  const std::vector<int> cand = all_triangles(mesh);
  const PairConstants pc = make_pair_constants(
      {"soil", 1e6, 0.35, 1570}, {"steel", 7.94e10, 0.3, 7850}, {0.2, 0.5, 0.05, 0.0});
  std::vector<MeshContactPoint> contacts;
  const double fn_plane = 4.0 / 3.0 * pc.e_star_pa * std::sqrt(radius) * std::pow(overlap, 1.5);
  int samples = 0;
  // Paths through face interiors, along an edge line, through vertices and along diagonals.
  auto sweep = [&](const Vec3& from, const Vec3& to) {
    for (int s = 0; s <= 400; ++s) {
      const Vec3 c = from + (to - from) * (s / 400.0) + Vec3(0, 0, radius - overlap);
      resolve_mesh_contacts(c, radius, 0.0, cand, mesh, contacts);
      ASSERT_EQ(contacts.size(), 1u) << c.transpose();
      const MeshContactPoint& k = contacts.front();
      EXPECT_NEAR((k.normal - Vec3::UnitZ()).norm(), 0.0, 1e-12) << c.transpose();
      EXPECT_NEAR(k.overlap_m, overlap, 1e-15) << c.transpose();
      EXPECT_NEAR((k.point - Vec3(c.x(), c.y(), 0)).norm(), 0.0, 1e-15);
      // and the force evaluated from it equals the one-plane force
      ContactHistory h;
      const ContactResult r = evaluate(
          HertzMindlin{}, pc, {k.normal, k.overlap_m, radius, 1e-4, Vec3::Zero()}, h, 1e-6);
      EXPECT_NEAR(r.force_on_i.z(), fn_plane, 1e-9 * fn_plane);
      ++samples;
    }
  };
  sweep({0.0051, 0.0063, 0}, {0.0149, 0.0131, 0});  // generic
  sweep({0.005, 0.005, 0}, {0.015, 0.005, 0});      // along a mesh line, through vertices
  sweep({0.005, 0.005, 0}, {0.015, 0.015, 0});      // along diagonals and through vertices
  sweep({0.0075, 0.004, 0}, {0.0075, 0.016, 0});    // along a vertical mesh line
  EXPECT_EQ(samples, 4 * 401);
}

TEST(MeshContacts, UnweldedDuplicatesCountOnce) {
  // The same flat square twice (two meshes appended without welding, or duplicated vertices).
  meshes::TriMesh mesh = flat_square(0.02, 4);
  const meshes::TriMesh copy = mesh;
  const int offset = static_cast<int>(mesh.vertices.size());
  mesh.vertices.insert(mesh.vertices.end(), copy.vertices.begin(), copy.vertices.end());
  for (auto t : copy.triangles)
    mesh.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  std::vector<MeshContactPoint> contacts;
  for (const Vec3& xy : {Vec3(0.0061, 0.0072, 0), Vec3(0.005, 0.005, 0), Vec3(0.0075, 0.005, 0)}) {
    resolve_mesh_contacts(xy + Vec3(0, 0, 0.0039), 0.004, 0.0, all_triangles(mesh), mesh, contacts);
    EXPECT_EQ(contacts.size(), 1u) << xy.transpose();
  }
}

TEST(MeshContacts, ConcaveCornerGivesTwoContacts) {
  // Floor z = 0 and wall x = 0 (normal +x), each two triangles; a sphere in the corner.
  meshes::TriMesh m;
  m.vertices = {{0, 0, 0},    {0.01, 0, 0}, {0.01, 0.01, 0},
                {0, 0.01, 0}, {0, 0, 0.01}, {0, 0.01, 0.01}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 3, 5}, {0, 5, 4}};
  std::vector<MeshContactPoint> contacts;
  const double r = 0.004;
  resolve_mesh_contacts({0.0039, 0.005, 0.0038}, r, 0.0, all_triangles(m), m, contacts);
  ASSERT_EQ(contacts.size(), 2u);
  double sum_z = 0, sum_x = 0;
  for (const auto& c : contacts) sum_z += c.normal.z(), sum_x += c.normal.x();
  EXPECT_NEAR(sum_z, 1.0, 1e-12);
  EXPECT_NEAR(sum_x, 1.0, 1e-12);
  // a step: the sphere on the floor away from the wall feels the floor only
  resolve_mesh_contacts({0.007, 0.005, 0.0039}, r, 0.0, all_triangles(m), m, contacts);
  ASSERT_EQ(contacts.size(), 1u);
  EXPECT_NEAR(contacts[0].normal.z(), 1.0, 1e-12);
}

TEST(MeshContacts, ConvexRidgeGivesOneContact) {
  // A roof ridge along y at x = 0: two slopes falling at 30° to either side.
  const double s = std::tan(30.0 * std::numbers::pi / 180.0);
  meshes::TriMesh m;
  m.vertices = {{0, 0, 0},
                {0, 0.01, 0},
                {0.01, 0, -0.01 * s},
                {0.01, 0.01, -0.01 * s},
                {-0.01, 0, -0.01 * s},
                {-0.01, 0.01, -0.01 * s}};
  m.triangles = {{0, 2, 3}, {0, 3, 1}, {0, 1, 5}, {0, 5, 4}};
  std::vector<MeshContactPoint> contacts;
  const double r = 0.004;
  // straight above the ridge: the ridge edge, once, normal +z
  resolve_mesh_contacts({0, 0.005, r - 1e-5}, r, 0.0, all_triangles(m), m, contacts);
  ASSERT_EQ(contacts.size(), 1u);
  EXPECT_NEAR(contacts[0].normal.z(), 1.0, 1e-12);
  EXPECT_NEAR(contacts[0].overlap_m, 1e-5, 1e-15);
  // over one slope near the ridge: that slope only
  const Vec3 n_right(s / std::sqrt(1 + s * s), 0, 1 / std::sqrt(1 + s * s));
  const Vec3 foot(0.001, 0.005, -0.001 * s);
  resolve_mesh_contacts(foot + (r - 2e-5) * n_right, r, 0.0, all_triangles(m), m, contacts);
  ASSERT_EQ(contacts.size(), 1u);
  EXPECT_NEAR((contacts[0].normal - n_right).norm(), 0.0, 1e-12);
  EXPECT_NEAR(contacts[0].overlap_m, 2e-5, 1e-14);
}

TEST(MeshContacts, RangeAndSeparation) {
  const meshes::TriMesh mesh = flat_square(0.02, 2);
  std::vector<MeshContactPoint> contacts;
  resolve_mesh_contacts({0.01, 0.01, 0.0041}, 0.004, 0.0, all_triangles(mesh), mesh, contacts);
  EXPECT_TRUE(contacts.empty());
  resolve_mesh_contacts({0.01, 0.01, 0.0041}, 0.004, 2e-4, all_triangles(mesh), mesh, contacts);
  ASSERT_EQ(contacts.size(), 1u);
  EXPECT_NEAR(contacts[0].overlap_m, -1e-4, 1e-15);
  // from below the normal points down: the wall pushes the sphere away on the side it is on
  resolve_mesh_contacts({0.011, 0.012, -0.0039}, 0.004, 0.0, all_triangles(mesh), mesh, contacts);
  ASSERT_EQ(contacts.size(), 1u);
  EXPECT_NEAR(contacts[0].normal.z(), -1.0, 1e-12);
}

}  // namespace
}  // namespace auger::dem
