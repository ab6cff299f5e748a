// Analytic walls: the vertical cylinder of the soil bin (dem/walls.hpp CylinderWall) against the
// plane it is tangent to, its reaction and torque accounting, both sides, the rim, and a restart.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "core/error.hpp"
#include "dem/simulation.hpp"
#include "tests/dem/support_cases.hpp"

using namespace auger;
using namespace auger::dem;

namespace {
constexpr double kBinRadius_m = 0.1;
constexpr double kSphereRadius_m = 0.004;

struct WallCase {
  std::unique_ptr<Simulation> sim;
  int soil = 0, steel = 0;
};

/// Δt = 1e-5 s, no gravity.
SimulationSettings wall_settings() {
  SimulationSettings st;
  st.time_step_s = 1e-5;
  st.gravity_m_s2 = Vector3::Zero();
  return st;
}

WallCase make_sim(double restitution, double friction,
                  const SimulationSettings& st = wall_settings()) {
  WallCase s;
  s.sim = std::make_unique<Simulation>(st);
  s.soil = s.sim->add_material(Material{"soil", 1e6, 0.35, 1570});
  s.steel = s.sim->add_material(Material{"steel", 7.94e10, 0.3, 7850});
  s.sim->set_pair(s.soil, s.soil, PairProperties{0.5, 0.5, 0.0, 0.0});
  s.sim->set_pair(s.soil, s.steel, PairProperties{restitution, friction, 0.0, 0.0});
  return s;
}

CylinderWall bin_wall(int material) {
  CylinderWall w;
  w.name = "bin_wall";
  w.radius_m = kBinRadius_m;
  w.z_lo_m = 0;
  w.z_hi_m = 0.2;
  w.material = material;
  return w;
}
}  // namespace

TEST(CylinderWall, RadialImpactIsTheImpactOnItsTangentPlaneBitForBit) {
  // A sphere moving along the x axis into the wall at (R, 0, z) sees the normal −x exactly and
  // the overlap r − (R − x), as on the plane x = R with normal −x: the whole impact is the same
  // to the last bit, and so is the wall's reaction.
  WallCase a = make_sim(0.5, 0.5), b = make_sim(0.5, 0.5);
  a.sim->add_cylinder(bin_wall(a.steel));
  PlaneWall plane;
  plane.name = "tangent";
  plane.point_m = Vector3(kBinRadius_m, 0, 0);
  plane.normal = -Vector3::UnitX();
  plane.material = b.steel;
  b.sim->add_plane(plane);
  const Vector3 x0(kBinRadius_m - kSphereRadius_m - 1e-4, 0, 0.05), v0(0.5, 0, 0);
  a.sim->add_sphere(x0, kSphereRadius_m, a.soil, v0);
  b.sim->add_sphere(x0, kSphereRadius_m, b.soil, v0);
  double peak = 0;
  for (int k = 0; k < 3000; ++k) {
    a.sim->step();
    b.sim->step();
    ASSERT_TRUE(test_support::same_state(*a.sim, *b.sim)) << "step " << k;
    ASSERT_EQ(a.sim->cylinders()[0].force_n, b.sim->planes()[0].force_n) << "step " << k;
    peak = std::max(peak, a.sim->cylinders()[0].force_n.x());
  }
  EXPECT_GT(peak, 0.0);                                       // the wall was pushed outwards (+x)
  EXPECT_LT(a.sim->spheres().v[0].x(), -0.1);                 // and the sphere bounced back
  EXPECT_EQ(a.sim->cylinders()[0].force_n, Vector3::Zero());  // apart again at the end
}

TEST(CylinderWall, SlidingAlongTheWallGivesTheReactionTorqueAboutTheAxis) {
  // A sphere pressed against the inside of the wall at +x while sliding in +y: friction on the
  // sphere points −y, on the wall +y, so the wall feels a torque +z of about R F_t (contact point
  // at R); the reaction force's radial part points outwards (+x).
  WallCase s = make_sim(0.5, 0.5);
  s.sim->add_cylinder(bin_wall(s.steel));
  const double overlap = 2e-5;
  s.sim->add_sphere(Vector3(kBinRadius_m - kSphereRadius_m + overlap, 0, 0.05), kSphereRadius_m,
                    s.soil, Vector3(0, 0.2, 0));
  s.sim->step();
  const CylinderWall& w = s.sim->cylinders()[0];
  EXPECT_GT(w.force_n.x(), 0.0);
  EXPECT_GT(w.force_n.y(), 0.0);
  // The contact point: mid-overlap on the radial line through the centre (at R + δ/2).
  const Vector3 x = s.sim->spheres().x[0];
  const double rho = std::hypot(x.x(), x.y()), delta = kSphereRadius_m - (kBinRadius_m - rho);
  const Vector3 c = x + (kSphereRadius_m - 0.5 * delta) / rho * Vector3(x.x(), x.y(), 0);
  const Vector3 expected = c.cross(w.force_n);
  EXPECT_GT(w.torque_nm.z(), 0.0);
  EXPECT_NEAR(w.torque_nm.z(), expected.z(), 1e-9 * std::abs(expected.z()));
  EXPECT_NEAR(w.torque_nm.z(), (kBinRadius_m + 0.5 * delta) * w.force_n.y(),
              1e-3 * std::abs(expected.z()));
  EXPECT_EQ(s.sim->contact_counts()[0], 1);
}

TEST(CylinderWall, PushesASphereOutsideOutwardsAndIgnoresOneAboveTheRim) {
  WallCase s = make_sim(0.5, 0.0);
  s.sim->add_cylinder(bin_wall(s.steel));
  // Outside the wall, overlapping it by 0.1 mm: pushed out (+x), the wall pulled inwards.
  s.sim->add_sphere(Vector3(kBinRadius_m + kSphereRadius_m - 1e-4, 0, 0.05), kSphereRadius_m,
                    s.soil);
  // Overlapping the wall's surface but with its centre above the rim (z > 0.2): no wall.
  s.sim->add_sphere(Vector3(0, kBinRadius_m - kSphereRadius_m + 1e-4, 0.2 + 1e-3), kSphereRadius_m,
                    s.soil);
  s.sim->step();
  EXPECT_GT(s.sim->spheres().v[0].x(), 0.0);
  EXPECT_LT(s.sim->cylinders()[0].force_n.x(), 0.0);
  EXPECT_EQ(s.sim->spheres().v[1], Vector3::Zero());
}

TEST(CylinderWall, RestartMatchesAnUninterruptedRunBitForBit) {
  // A ring of spheres hitting the wall obliquely (tangential history), on the floor:
  // the checkpoint carries the cylinder's history and reactions.
  auto build = [] {
    WallCase s = make_sim(0.3, 0.5);
    add_cylinder_bin(*s.sim, kBinRadius_m, 0.2, s.steel);
    for (int k = 0; k < 12; ++k) {
      const double phi = 2 * std::numbers::pi * k / 12;
      const Vector3 e(std::cos(phi), std::sin(phi), 0);
      s.sim->add_sphere(
          (kBinRadius_m - kSphereRadius_m + 1e-5) * e + Vector3(0, 0, kSphereRadius_m - 1e-5),
          kSphereRadius_m, s.soil, 0.3 * Vector3(-e.y(), e.x(), 0) + 0.05 * e);
    }
    return s;
  };
  WallCase whole = build(), first = build(), resumed = build();
  // Torque impulse on the wall over the 400 steps after step 30 (mid-impact), each way.
  auto impulse = [](Simulation& sim, int steps) {
    double j = 0;
    for (int k = 0; k < steps; ++k) {
      sim.step();
      j += sim.cylinders()[0].torque_nm.z() * sim.time_step_s();
    }
    return j;
  };
  whole.sim->run(30);
  const double j_whole = impulse(*whole.sim, 400);
  first.sim->run(30);
  const auto path = std::filesystem::temp_directory_path() / "auger_test_walls_restart.bin";
  first.sim->save_checkpoint(path);
  resumed.sim->load_checkpoint(path);
  const double j_resumed = impulse(*resumed.sim, 400);
  EXPECT_TRUE(test_support::same_state(*whole.sim, *resumed.sim));
  EXPECT_EQ(j_whole, j_resumed);
  EXPECT_GT(j_whole, 0.0);  // the ring slides counter-clockwise: friction drags the wall along (+z)
  std::filesystem::remove(path);
}

namespace {
/// 12 spheres sliding along the bin's wall on its floor under gravity, the wall holding them on
/// their circle, apart from each other (so each sphere's force is its walls' alone).
WallCase sliding_ring(int sort_interval_steps = 1000) {
  SimulationSettings st = wall_settings();
  st.gravity_m_s2 = SimulationSettings{}.gravity_m_s2;
  st.sort_interval_steps = sort_interval_steps;
  WallCase s = make_sim(0.3, 0.5, st);
  add_cylinder_bin(*s.sim, kBinRadius_m, 0.2, s.steel);
  for (int k = 0; k < 12; ++k) {
    const double phi = 2 * std::numbers::pi * k / 12;
    const Vector3 e(std::cos(phi), std::sin(phi), 0);
    s.sim->add_sphere(
        (kBinRadius_m - kSphereRadius_m + 1e-5) * e + Vector3(0, 0, kSphereRadius_m - 1e-5),
        kSphereRadius_m, s.soil, 3.0 * Vector3(-e.y(), e.x(), 0));
  }
  return s;
}

PlaneWall far_lid(int material) {  // z = 1 m, facing down: no sphere of the ring reaches it
  PlaneWall p;
  p.name = "lid";
  p.point_m = Vector3(0, 0, 1.0);
  p.normal = -Vector3::UnitZ();
  p.material = material;
  return p;
}
}  // namespace

TEST(WallHistory, APlaneAddedMidRunKeepsTheCylindersContacts) {
  // Plane and cylinder contacts are kept per touching (sphere, wall), the cylinders numbered
  // after the planes: a plane added while the ring slides along the wall must leave the
  // cylinder's tangential springs where they were. Against a run with that plane from the start.
  WallCase early = sliding_ring(), late = sliding_ring();
  early.sim->add_plane(far_lid(early.steel));
  early.sim->run(30);
  late.sim->run(30);
  ASSERT_EQ(late.sim->contact_counts(), early.sim->contact_counts());
  late.sim->add_plane(far_lid(late.steel));
  double impulse = 0;
  for (int k = 0; k < 400; ++k) {
    early.sim->step();
    late.sim->step();
    ASSERT_TRUE(test_support::same_state(*early.sim, *late.sim)) << "step " << k;
    ASSERT_EQ(early.sim->cylinders()[0].torque_nm, late.sim->cylinders()[0].torque_nm)
        << "step " << k;
    impulse += late.sim->cylinders()[0].torque_nm.z();
  }
  EXPECT_GT(impulse, 0.0);  // the ring slid along the wall, dragging it along (+z)
  EXPECT_EQ(late.sim->planes()[1].force_n, Vector3::Zero());
}

TEST(WallHistory, ReSortingTheSpheresKeepsEachOnesWallContacts) {
  // The same ring re-sorted by cell at every list rebuild and never: each sphere (by id) must
  // follow the same path, i.e. its floor and wall history moved with it.
  WallCase sorted = sliding_ring(1), unsorted = sliding_ring(1 << 30);
  sorted.sim->run(1500);
  unsorted.sim->run(1500);
  ASSERT_GE(sorted.sim->rebuilds(), 3);
  const auto &a = sorted.sim->spheres(), &b = unsorted.sim->spheres();
  bool permuted = false;
  for (std::size_t i = 0; i < a.size(); ++i) permuted = permuted || a.id[i] != b.id[i];
  EXPECT_TRUE(permuted) << "the re-sort did not move any sphere: the test checks nothing";
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t k = 0; k < b.size(); ++k)
      if (a.id[i] == b.id[k]) {
        EXPECT_EQ(a.x[i], b.x[k]) << "id " << a.id[i];
        EXPECT_EQ(a.v[i], b.v[k]) << "id " << a.id[i];
        EXPECT_EQ(a.omega[i], b.omega[k]) << "id " << a.id[i];
      }
  int contacts = 0;  // the floor and the wall's
  for (int c : sorted.sim->contact_counts()) contacts += c;
  EXPECT_GT(contacts, 12) << "no sphere touches the wall at the end: the test checks little";
}

TEST(WallHistory, SpheresAwayFromTheWallsHoldNoWallState) {
  // Five planes around a lattice of spheres that touch none of them: the memory per sphere is
  // that of no walls at all (one history per sphere per wall before).
  auto build = [](bool walls) {
    WallCase s = make_sim(0.5, 0.5);
    if (walls)
      for (int k = 0; k < 5; ++k) {
        PlaneWall p;
        p.name = fmt::format("p{}", k);
        p.point_m = Vector3(0, 0, -1.0 - k);
        p.normal = Vector3::UnitZ();
        p.material = s.steel;
        s.sim->add_plane(p);
      }
    for (int k = 0; k < 64; ++k)
      s.sim->add_sphere(Vector3(0.01 * (k % 4), 0.01 * ((k / 4) % 4), 0.01 * (k / 16)),
                        kSphereRadius_m, s.soil);
    s.sim->run(3);
    return s;
  };
  const WallCase bare = build(false), walled = build(true);
  EXPECT_EQ(walled.sim->bytes_per_sphere(), bare.sim->bytes_per_sphere());
  for (int c : walled.sim->contact_counts()) EXPECT_EQ(c, 0);
}

TEST(CylinderWall, RefusesABadRadiusOrHeight) {
  WallCase s = make_sim(0.5, 0.5);
  CylinderWall w = bin_wall(s.steel);
  w.radius_m = 0;
  EXPECT_THROW(s.sim->add_cylinder(w), InputError);
  w = bin_wall(s.steel);
  w.z_hi_m = w.z_lo_m;
  EXPECT_THROW(s.sim->add_cylinder(w), InputError);
}

TEST(StaticWalls, SpheresFarFromThemAtTheListBuildStillHitThemBeforeTheNextBuild) {
  // wall_range skips a static plane or cylinder for a sphere that was more than r + skin/2 from
  // it at the last list build (Simulation::update_near_walls). Spheres start
  // at many distances from the floor and the bin wall, moving at them fast with a wide skin, so
  // many cross that reach between two builds: every step in which one overlaps a wall, the
  // wall must push it (forces come only from walls here: the spheres are far apart).
  SimulationSettings st = wall_settings();
  st.skin_m = 0.003;  // a sphere at 2 m/s moves skin/2 in 75 steps
  // Restitution 1 (no damping): the wall's force on an overlapping sphere is the Hertz push.
  WallCase s = make_sim(1.0, 0.5, st);
  PlaneWall floor;
  floor.name = "floor";
  floor.material = s.steel;
  s.sim->add_plane(floor);
  s.sim->add_cylinder(bin_wall(s.steel));
  const int n = 12;
  for (int k = 0; k < n; ++k) {
    const double gap = 1e-4 + 4e-4 * k;  // surface gap at the start, m
    const double y = -0.08 + 0.013 * k;
    s.sim->add_sphere(Vector3(0, y, kSphereRadius_m + gap), kSphereRadius_m, s.soil,
                      Vector3(0, 0, -2.0));
    s.sim->add_sphere(Vector3(kBinRadius_m - kSphereRadius_m - gap, 0.0, 0.02 + 0.012 * k),
                      kSphereRadius_m, s.soil, Vector3(2.0, 0, 0));
  }
  int overlapping_steps = 0;
  for (int step = 0; step < 600; ++step) {
    s.sim->step();
    const auto& sp = s.sim->spheres();
    for (std::size_t i = 0; i < sp.size(); ++i) {
      const double floor_overlap = kSphereRadius_m - sp.x[i].z();
      const double wall_overlap =
          kSphereRadius_m - (kBinRadius_m - std::hypot(sp.x[i].x(), sp.x[i].y()));
      if (floor_overlap > 0) {
        ++overlapping_steps;
        ASSERT_GT(sp.f[i].z(), 0.0) << "sphere " << i << " step " << step;
      }
      if (wall_overlap > 0) {
        ++overlapping_steps;
        ASSERT_LT(sp.f[i].x(), 0.0) << "sphere " << i << " step " << step;
      }
    }
  }
  EXPECT_GT(overlapping_steps, 2 * n);  // every sphere reached its wall
  const auto& sp = s.sim->spheres();    // slots are re-sorted: the id says which one it is
  for (std::size_t i = 0; i < sp.size(); ++i) {
    const Vector3 v = sp.v[i];
    EXPECT_GT(sp.id[i] % 2 == 0 ? v.z() : -v.x(), 0.3) << "sphere " << sp.id[i] << " bounced back";
  }
}
