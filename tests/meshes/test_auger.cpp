// The parametric auger: watertight, right volume (closed form of shaft + flight + tip), its
// radii and pitch as measured from the vertices, part tags, and [auger] range checks.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/config.hpp"
#include "core/error.hpp"
#include "meshes/auger.hpp"

using namespace auger::meshes;
using auger::Config;
constexpr double kPi = std::numbers::pi;

namespace {
std::string error_of(const std::string& auger_section) {
  try {
    read_auger(Config::from_string("[auger]\n" + auger_section + "\n", "t.toml"));
  } catch (const auger::InputError& e) {
    return e.what();
  }
  return "";
}

// Largest sagitta of the polygonal columns: the distance of the true surfaces from the mesh is
// below it (chords of circles of radius ≤ r_o over the widest column gap).
double volume_error_bound(const AugerMesh& a, const AugerGeometry& g) {
  return surface_area(a.mesh) * g.chord_tolerance_m;
}
}  // namespace

TEST(Auger, DefaultIsWatertightWithOutwardNormalsAndTaggedParts) {
  const AugerGeometry g = read_auger(Config::defaults());
  const AugerMesh a = make_auger(g);
  EXPECT_TRUE(a.mesh.is_watertight());
  EXPECT_GT(a.mesh.volume(), 0);
  ASSERT_EQ(a.part.size(), a.mesh.size());
  std::array<int, 3> count{};
  for (int p : a.part) ++count.at(p);
  EXPECT_GT(count[kShaft], 100);
  EXPECT_GT(count[kFlight], 1000);
  EXPECT_GT(count[kTip], 30);
  EXPECT_LE(longest_edge(a.mesh), g.max_edge_m * (1 + 1e-9));
  // Flight triangles lie between the shaft and the outer radius, above the tip.
  for (std::size_t t = 0; t < a.mesh.size(); ++t) {
    const Eigen::Vector3d c = a.mesh.centroid(t);
    const double r = std::hypot(c.x(), c.y());
    if (a.part[t] == kFlight) {
      EXPECT_GE(r, g.shaft_radius_m() * 0.99);
      EXPECT_GT(c.z(), g.tip_length_m);
    }
    if (a.part[t] == kTip) {
      EXPECT_LE(c.z(), g.tip_length_m + 1e-12);
    }
  }
}

TEST(Auger, FlightVolumeClosedFormForConstantPitch) {
  // t·Θ·∫ sqrt(r² + c²) dr with c = p/2π, by hand for the default auger.
  const AugerGeometry g = read_auger(Config::defaults());
  const double c = 0.060 / (2 * kPi), t = 0.003, theta = 2 * kPi * 2.5;
  auto G = [&](double r) {
    return 0.5 * (r * std::hypot(r, c) + c * c * std::log(r + std::hypot(r, c)));
  };
  EXPECT_NEAR(g.flight_volume_m3(), t * theta * (G(0.040) - G(0.0125)), 1e-15);
  // Sanity: between the flat-annulus volume t·π(r_o² − r_s²)·turns and the same times the
  // root's stretch factor sqrt(1 + c²/r_s²).
  const double annulus = t * kPi * (0.04 * 0.04 - 0.0125 * 0.0125) * 2.5;
  EXPECT_GT(g.flight_volume_m3(), annulus);
  EXPECT_LT(g.flight_volume_m3(), annulus * std::sqrt(1 + c * c / (0.0125 * 0.0125)));
}

TEST(Auger, MeshVolumeMatchesTheExactSolidForEveryTip) {
  for (const char* tip : {"cone", "fishtail", "flat"}) {
    const AugerGeometry g =
        read_auger(Config::from_string("", "t", {std::string("auger.tip=\"") + tip + "\""}));
    const AugerMesh a = make_auger(g);
    EXPECT_TRUE(a.mesh.is_watertight()) << tip;
    const double exact = g.exact_volume_m3(), got = a.mesh.volume();
    // The mesh is inscribed (vertices on the true surfaces): a little smaller, by less than
    // area × chord tolerance.
    EXPECT_LT(got, exact) << tip;
    EXPECT_LT(exact - got, volume_error_bound(a, g)) << tip;
    EXPECT_LT((exact - got) / exact, 0.01) << tip;
  }
}

TEST(Auger, VolumeErrorIsSecondOrderInTheAngularStep) {
  // With the edge limit out of the way the chord tolerance sets the column angle
  // (Δθ ∝ sqrt(tol)), so the inscribed-polygon deficit scales like Δθ² ∝ tol.
  auto deficit = [](double tol) {
    const AugerGeometry g = read_auger(Config::from_string(
        "", "t", {"auger.max_edge_m=1.0", "auger.chord_tolerance_m=" + std::to_string(tol)}));
    const AugerMesh a = make_auger(g);
    EXPECT_TRUE(a.mesh.is_watertight());
    return g.exact_volume_m3() - a.mesh.volume();
  };
  const double e1 = deficit(4e-4), e2 = deficit(1e-4);
  EXPECT_GT(e1, 0);
  EXPECT_GT(e2, 0);
  EXPECT_GT(e1 / e2, 3.0);
  EXPECT_LT(e1 / e2, 5.5);
}

TEST(Auger, RadiiAndPitchMeasuredFromTheVertices) {
  const AugerGeometry g = read_auger(Config::from_string(
      "", "t", {"auger.outer_diameter_m=0.1", "auger.pitch_m=0.07", "auger.turns=3"}));
  const AugerMesh a = make_auger(g);
  double r_max = 0;
  std::vector<double> z_outer_at_zero;  // flight corners on the +x axis at r = r_o
  for (const auto& v : a.mesh.vertices) {
    const double r = std::hypot(v.x(), v.y());
    r_max = std::max(r_max, r);
    if (std::abs(r - 0.05) < 1e-9 && std::abs(v.y()) < 1e-9 && v.x() > 0)
      z_outer_at_zero.push_back(v.z());
  }
  EXPECT_NEAR(r_max, 0.05, 1e-12);
  std::sort(z_outer_at_zero.begin(), z_outer_at_zero.end());
  // Bottom and top face of turns 0..3 (4 crossings of the +x axis, the last is the flight end).
  ASSERT_EQ(z_outer_at_zero.size(), 8u);
  const double c = 0.07 / (2 * kPi);
  const double w_o = 0.5 * 0.003 * std::sqrt(1 + c * c / (0.05 * 0.05));
  for (int m = 0; m < 4; ++m) {
    EXPECT_NEAR(z_outer_at_zero[2 * m + 1] - z_outer_at_zero[2 * m], 2 * w_o, 1e-12);
    if (m > 0) {
      EXPECT_NEAR(z_outer_at_zero[2 * m] - z_outer_at_zero[2 * m - 2], 0.07, 1e-12);
    }
  }
  // The shaft's vertices lie on r_s; the lowest point is the tip at z = 0.
  double z_min = 1;
  for (const auto& v : a.mesh.vertices) z_min = std::min(z_min, v.z());
  EXPECT_NEAR(z_min, 0.0, 1e-15);
}

TEST(Auger, VariablePitchGrowsAlongTheFlightAndStaysWatertight) {
  const AugerGeometry g =
      read_auger(Config::from_string("", "t", {"auger.pitch_end_m=0.09", "auger.turns=2"}));
  const HelicoidParam h = g.helicoid();
  EXPECT_NEAR(h.pitch_at(0), 0.06, 1e-15);
  EXPECT_NEAR(h.pitch_at(h.theta_end()), 0.09, 1e-15);
  // Rise of the first and second turn: the mean pitch over each (0.0675, 0.0825).
  EXPECT_NEAR(h.z_mid(2 * kPi) - h.z_mid(0), 0.0675, 1e-14);
  EXPECT_NEAR(h.z_mid(4 * kPi) - h.z_mid(2 * kPi), 0.0825, 1e-14);
  const AugerMesh a = make_auger(g);
  EXPECT_TRUE(a.mesh.is_watertight());
  EXPECT_LT(g.exact_volume_m3() - a.mesh.volume(), volume_error_bound(a, g));
  EXPECT_GT(g.exact_volume_m3() - a.mesh.volume(), 0);
}

TEST(Auger, OddTurnCountsAndTipsStayWatertight) {
  for (const char* turns : {"0.3", "1", "1.37", "4.9"})
    for (const char* tip : {"cone", "fishtail", "flat"}) {
      const AugerGeometry g = read_auger(Config::from_string(
          "", "t",
          {std::string("auger.turns=") + turns, std::string("auger.tip=\"") + tip + "\""}));
      EXPECT_TRUE(make_auger_mesh(g).is_watertight()) << turns << " " << tip;
    }
}

TEST(Auger, NoSliverColumnsBesideTheFlightEnd) {
  // 2.5000001 turns puts the end angle 6e-7 rad past a grid column: the column set must move
  // instead of leaving a strip nanometres wide.
  for (const char* turns : {"2.5000001", "2.4999999", "1.0000001"}) {
    const AugerGeometry g =
        read_auger(Config::from_string("", "t", {std::string("auger.turns=") + turns}));
    const TriMesh m = make_auger_mesh(g);
    EXPECT_TRUE(m.is_watertight()) << turns;
    double shortest = 1;
    for (const auto& t : m.triangles)
      for (int k = 0; k < 3; ++k)
        shortest = std::min(shortest, (m.vertices[t[(k + 1) % 3]] - m.vertices[t[k]]).norm());
    EXPECT_GT(shortest, 1e-4) << turns;
  }
}

TEST(Auger, RangeChecksNameTheKey) {
  const std::string shaft = error_of("shaft_diameter_m = 0.125");
  EXPECT_NE(
      shaft.find(
          "t.toml: auger.shaft_diameter_m = 0.125: expected less than auger.outer_diameter_m"),
      std::string::npos)
      << shaft;
  const std::string thick = error_of("blade_thickness_m = 0.05");
  EXPECT_NE(thick.find("auger.blade_thickness_m"), std::string::npos) << thick;
  EXPECT_NE(thick.find("t.toml"), std::string::npos) << thick;
  EXPECT_NE(error_of("tip = \"spade\"").find("auger.tip"), std::string::npos);
  EXPECT_NE(error_of("turns = 0").find("auger.turns"), std::string::npos);
  EXPECT_NE(error_of("pitch_end_m = -1").find("auger.pitch_end_m"), std::string::npos);
  EXPECT_NE(error_of("chord_tolerance_m = 0").find("auger.chord_tolerance_m"), std::string::npos);
  EXPECT_EQ(error_of(""), "");
}

TEST(Helicoid, PointsLieOnTheMidSurfaceOffsetAlongTheNormal) {
  const AugerGeometry g = read_auger(Config::defaults());
  const HelicoidParam h = g.helicoid();
  for (double r : {0.0125, 0.02, 0.04})
    for (double th : {0.0, 1.0, 7.0}) {
      const Eigen::Vector3d m = h.point(r, th, 0);
      EXPECT_NEAR(m.z(), h.z_mid(th), 1e-15);
      EXPECT_NEAR(std::hypot(m.x(), m.y()), r, 1e-15);
      // The normal is orthogonal to both tangents and unit; the offset is t/2 along it.
      const double eps = 1e-6;
      const Eigen::Vector3d tr = (h.point(r + eps, th, 0) - h.point(r - eps, th, 0)) / (2 * eps);
      const Eigen::Vector3d tt = (h.point(r, th + eps, 0) - h.point(r, th - eps, 0)) / (2 * eps);
      const Eigen::Vector3d n = h.normal(r, th);
      EXPECT_NEAR(n.norm(), 1.0, 1e-15);
      EXPECT_NEAR(n.dot(tr), 0.0, 1e-8);
      EXPECT_NEAR(n.dot(tt), 0.0, 1e-8);
      EXPECT_GT(n.z(), 0);
      EXPECT_NEAR((h.point(r, th, 1) - h.point(r, th, -1)).norm(), g.blade_thickness_m, 1e-15);
      EXPECT_NEAR(tr.cross(tt).norm(), h.area_element(r, th), 1e-8);
    }
}

TEST(Helicoid, NormalOffsetVolumeIsThicknessTimesAreaToThirdOrder) {
  // Volume of the normal-offset plate by the Jacobian of (r, θ, s) ↦ point, Gauss–Legendre,
  // against t·A (a minimal surface: no first-order term); t³ term: +(t³/12) ∫ K dA,
  // K = −c² / (r² + c²)².
  HelicoidParam h;
  h.r_inner_m = 0.0125;
  h.r_outer_m = 0.04;
  h.pitch_m = 0.06;
  h.thickness_m = 0.003;
  h.turns = 1;
  const double c = h.pitch_m / (2 * kPi);
  const std::array<double, 3> x{-std::sqrt(0.6), 0, std::sqrt(0.6)}, wt{5.0 / 9, 8.0 / 9, 5.0 / 9};
  const int nr = 40;
  double volume = 0, area = 0, curvature = 0;
  for (int i = 0; i < nr; ++i)
    for (int qi = 0; qi < 3; ++qi) {
      const double r0 = h.r_inner_m + (h.r_outer_m - h.r_inner_m) * i / nr;
      const double dr = (h.r_outer_m - h.r_inner_m) / nr;
      const double r = r0 + dr * (1 + x[qi]) / 2, wr = wt[qi] * dr / 2;
      for (int qs = 0; qs < 3; ++qs) {
        const double s = x[qs], ws = wt[qs];
        const double eps = 1e-7, th = 0.3;  // screw symmetry: the Jacobian does not depend on θ
        const Eigen::Vector3d dr_ = (h.point(r + eps, th, s) - h.point(r - eps, th, s)) / (2 * eps);
        const Eigen::Vector3d dt_ = (h.point(r, th + eps, s) - h.point(r, th - eps, s)) / (2 * eps);
        const Eigen::Vector3d ds_ = (h.point(r, th, s + eps) - h.point(r, th, s - eps)) / (2 * eps);
        volume += wr * ws * 2 * kPi * std::abs(dr_.cross(dt_).dot(ds_));
      }
      area += wr * 2 * kPi * h.area_element(r, 0);
      curvature += wr * 2 * kPi * (-c * c / std::pow(r * r + c * c, 2)) * h.area_element(r, 0);
    }
  const double t = h.thickness_m;
  EXPECT_NEAR(volume, t * area + t * t * t / 12 * curvature, 1e-6 * volume);
  EXPECT_LT(volume, t * area);  // K < 0: the offset plate is slightly smaller than t·A
  EXPECT_NEAR(volume / (t * area), 1.0, 1e-3);
}
