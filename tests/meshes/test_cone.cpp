// Cone penetrometer mesh: closed, outward, the exact polygonal volume and areas, tags.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "meshes/cone.hpp"

using namespace auger::meshes;

namespace {
/// Area of the regular n-gon inscribed in a circle of radius r.
double ngon_area(int n, double r) { return 0.5 * n * r * r * std::sin(2 * std::numbers::pi / n); }
int segments_of(const ConeMesh& c, double r_base) {  // vertices on the base ring
  int n = 0;
  for (const auto& v : c.mesh.vertices)
    if (std::abs(std::hypot(v.x(), v.y()) - r_base) < 1e-12) ++n;
  return n;
}
}  // namespace

TEST(ConeMesh, AsabeGeometryHeightAndArea) {
  ConeGeometry g;  // 20 mm, 30°
  EXPECT_NEAR(g.height_m(), 0.01 / std::tan(std::numbers::pi / 12), 1e-15);
  EXPECT_NEAR(g.height_m(), 0.0373205, 1e-7);  // 10 mm / tan 15°
  EXPECT_NEAR(g.base_area_m2(), std::numbers::pi * 1e-4, 1e-18);
}

TEST(ConeMesh, WatertightOutwardWithPolygonalVolume) {
  ConeGeometry g;
  g.shaft_length_m = 0.05;
  const ConeMesh c = make_cone_penetrometer(g);
  ASSERT_EQ(c.part.size(), c.mesh.triangles.size());
  EXPECT_TRUE(c.mesh.is_watertight());
  const int n = segments_of(c, 0.5 * g.base_diameter_m);
  ASSERT_GE(n, 12);
  // Straight generators: the lateral surface is exactly an n-gon pyramid; the shaft an n-gon prism.
  const double v = ngon_area(n, 0.01) * g.height_m() / 3 + ngon_area(n, 0.008) * g.shaft_length_m;
  EXPECT_NEAR(c.mesh.volume(), v, 1e-9 * v);  // positive: normals point outward
  // Tip at the origin, nothing below it; every triangle no longer than max_edge (up to the ring
  // step).
  double zmin = 1;
  for (const auto& p : c.mesh.vertices) zmin = std::min(zmin, p.z());
  EXPECT_EQ(zmin, 0.0);
  EXPECT_LT(longest_edge(c.mesh), 1.5 * g.max_edge_m);
}

TEST(ConeMesh, TagsSplitConeFromShaft) {
  ConeGeometry g;
  g.shaft_length_m = 0.05;
  const ConeMesh c = make_cone_penetrometer(g);
  const int n = segments_of(c, 0.01);
  double cone_area = 0, shaft_area = 0, cone_up = 0;
  for (std::size_t t = 0; t < c.part.size(); ++t) {
    const double a = c.mesh.area(t);
    if (c.part[t] == kConePart) {
      cone_area += a;
      cone_up += a * c.mesh.normal(t).z();  // projected area, signed by the normal
      EXPECT_LE(c.mesh.centroid(t).z(), g.height_m() + 1e-12);
    } else {
      shaft_area += a;
      EXPECT_GE(c.mesh.centroid(t).z(), g.height_m() - 1e-12);
    }
  }
  // Projection along z: the lateral surface faces down over the whole base n-gon, the annulus up
  // over the base minus the shaft: the net is −(shaft n-gon).
  EXPECT_NEAR(cone_up, -ngon_area(n, 0.008), 1e-12);
  // Shaft: n-gon prism side + top cap.
  const double side = n * 2 * 0.008 * std::sin(std::numbers::pi / n) * g.shaft_length_m;
  EXPECT_NEAR(shaft_area, side + ngon_area(n, 0.008), 1e-10);
  EXPECT_GT(cone_area, ngon_area(n, 0.01));
}

TEST(ConeMesh, RefusesBadGeometry) {
  ConeGeometry g;
  g.shaft_diameter_m = 0.02;
  EXPECT_THROW(make_cone_penetrometer(g), auger::InputError);
  g = ConeGeometry{};
  g.included_angle_deg = 180;
  EXPECT_THROW(make_cone_penetrometer(g), auger::InputError);
  g = ConeGeometry{};
  g.shaft_length_m = 0;
  EXPECT_THROW(make_cone_penetrometer(g), auger::InputError);
}
