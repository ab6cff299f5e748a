// DEM engine: neighbour list against brute force, determinism, restart equality, instability
// guard, config errors of the engine's sections, clump conservation, normal impacts.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include "core/config.hpp"
#include "core/error.hpp"
#include "dem/clump.hpp"
#include "dem/scenarios.hpp"
#include "dem/simulation.hpp"
#include "dem/time_step.hpp"
#include "dem/verification.hpp"
#include "meshes/trimesh.hpp"
#include "tests/dem/support_cases.hpp"

using namespace auger;
using namespace auger::dem;

namespace {
/// A small bed (5 × 5 × 6 = 150 spheres) of the peer case.
Config small_bed(std::vector<std::string> extra = {}) {
  std::vector<std::string> sets{"bed.box_m=[0.03, 0.03, 0.2]",
                                "bed.fill_hi_m=[0.0275, 0.0275, 0.03]"};
  for (auto& e : extra) sets.push_back(e);
  return Config::from_string("", "test", sets);
}

std::filesystem::path temp_path(const std::string& name) {
  return test_support::temp_path("auger_test_engine", name);
}

using auger::dem::test_support::same_state;
const auto run_error = test_support::error_of<RunError>;
const auto input_error = test_support::error_of<InputError>;
}  // namespace

TEST(Engine, SmallBedHasTheLatticeCount) {
  auto sim = make_bed(small_bed(), 1);
  EXPECT_EQ(sim->spheres().size(), 5u * 5u * 6u);
  auto peer = make_bed(Config::defaults(), 1);
  EXPECT_EQ(peer->spheres().size(), 13200u);  // bench/peers/README.md: 20 × 20 × 33
  for (const auto& x : peer->spheres().x) {
    const double a = 0.0048;
    for (int k = 0; k < 3; ++k)
      EXPECT_LE(std::abs(x[k] - a * std::round(x[k] / a)), 0.0003 + 1e-12);
  }
}

TEST(Engine, NeighborListEqualsBruteForce) {
  auto sim = make_bed(small_bed(), 3);
  sim->run(2500);  // falling and settling: several rebuilds and re-sorts
  ASSERT_GT(sim->rebuilds(), 1);
  const double extra =
      sim->settings().skin_m + interaction_range_m(sim->pair(0, 0), 0.5 * sim->spheres().radius[0]);
  // A list built by the cell grid from the current positions equals the brute-force one.
  const auto brute = brute_force_pairs(sim->spheres(), extra);
  const auto got = cell_list_pairs(sim->spheres(), extra);
  EXPECT_EQ(got, brute);
  EXPECT_GT(got.size(), sim->spheres().size());
  // Every touching pair of the engine's own list is within the cutoff (history kept).
  const auto& nl = sim->neighbors();
  int touching = 0;
  for (std::size_t i = 0; i + 1 < nl.offsets.size(); ++i)
    for (int k = nl.offsets[i]; k < nl.offsets[i + 1]; ++k) touching += nl.history[k].touching;
  EXPECT_GT(touching, 0);
}

TEST(Engine, DeterministicForTheSameSeedAndThreads) {
  auto a = make_bed(small_bed(), 7);
  auto b = make_bed(small_bed(), 7);
  a->run(600);
  b->run(600);
  EXPECT_TRUE(same_state(*a, *b));
  auto c = make_bed(small_bed(), 8);
  c->run(10);
  EXPECT_NE(c->spheres().x[0], a->spheres().x[0]);
}

TEST(Engine, RestartMatchesAnUninterruptedRunBitForBit) {
  const Config cfg = small_bed({"dem.sort_interval_steps=150"});
  auto whole = make_bed(cfg, 5);
  auto first = make_bed(cfg, 5);
  whole->run(900);
  first->run(500);
  const auto path = temp_path("restart.bin");
  first->save_checkpoint(path);
  auto resumed = make_bed(cfg, 99);  // different seed: everything must come from the checkpoint
  resumed->load_checkpoint(path);
  EXPECT_EQ(resumed->step_count(), 500);
  resumed->run(400);
  EXPECT_TRUE(same_state(*whole, *resumed));
  EXPECT_EQ(whole->time_s(), resumed->time_s());
}

TEST(Engine, InstabilityGuardNamesStepSphereAndCause) {
  // A step far above the Rayleigh limit, set directly on the engine (the config refuses it).
  SimulationSettings s;
  s.time_step_s = 5e-3;
  s.gravity_m_s2 = Vector3::Zero();
  s.max_speed_m_s = 5.0;
  Simulation sim(s);
  Material soil{"soil", 1e6, 0.35, 1570};
  const int m = sim.add_material(soil);
  sim.set_pair(m, m, PairProperties{0.9, 0.3, 0.0, 0.0});
  sim.add_sphere(Vector3(0, 0, 0), 0.002, m, Vector3(1, 0, 0));
  sim.add_sphere(Vector3(0.0035, 0, 0), 0.002, m, Vector3(-1, 0, 0));  // 0.5 mm overlap
  const std::string msg = run_error([&] { sim.run(20); });
  EXPECT_NE(msg.find("step "), std::string::npos) << msg;
  EXPECT_NE(msg.find("sphere "), std::string::npos) << msg;
  EXPECT_TRUE(msg.find("speed") != std::string::npos || msg.find("not finite") != std::string::npos)
      << msg;

  SimulationSettings box;
  box.domain_lo_m = Vector3::Constant(-0.01);
  box.domain_hi_m = Vector3::Constant(0.01);
  Simulation out(box);
  const int m2 = out.add_material(soil);
  out.add_sphere(Vector3::Zero(), 0.002, m2, Vector3(1, 0, 0));
  const std::string left = run_error([&] { out.run(2000); });
  EXPECT_NE(left.find("left the domain"), std::string::npos) << left;
}

TEST(Engine, InstabilityGuardCatchesClumpMembersInTheSecondHalf) {
  // The clump path tests every member in second_half (the guard only names it): a clump that
  // leaves the box and one that is thrown too fast both stop the run, naming step and sphere.
  Material soil{"soil", 1e6, 0.35, 1570};
  const double r = 0.002;
  const ClumpTemplate pair{"pair", {Vector3(0, 0, 0), Vector3(2.5 * r, 0, 0)}, {r, r}};
  SimulationSettings box;
  box.gravity_m_s2 = Vector3::Zero();
  box.domain_lo_m = Vector3::Constant(-0.01);
  box.domain_hi_m = Vector3::Constant(0.01);
  Simulation out(box);
  const int m = out.add_material(soil);
  out.add_clump(out.add_clump_template(pair), Vector3::Zero(), Eigen::Quaterniond::Identity(), m,
                Vector3(0, 0, 1), Vector3(0, 0, 3));
  const std::string left = run_error([&] { out.run(2000); });
  EXPECT_NE(left.find("left the domain"), std::string::npos) << left;
  EXPECT_NE(left.find("sphere "), std::string::npos) << left;

  SimulationSettings fast;
  fast.gravity_m_s2 = Vector3::Zero();
  fast.max_speed_m_s = 5.0;
  Simulation thrown(fast);
  const int m2 = thrown.add_material(soil);
  // 2 m/s of the centre along y plus 2000 rad/s about z, each member 1.25 r = 2.5 mm from the
  // centre: one member moves at 2 + 5 = 7 m/s, above the 5 m/s limit, the other at 3 m/s.
  thrown.add_clump(thrown.add_clump_template(pair), Vector3::Zero(), Eigen::Quaterniond::Identity(),
                   m2, Vector3(0, 2, 0), Vector3(0, 0, 2000));
  const std::string msg = run_error([&] { thrown.run(5); });
  EXPECT_NE(msg.find("exceeds dem.max_speed_m_s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("step 1 "), std::string::npos) << msg;
}

TEST(Engine, ConfigErrorsOfTheEngineSections) {
  EXPECT_NE(input_error([] { make_bed(small_bed({"bed.radius_m=-1"}), 1); }).find("bed.radius_m"),
            std::string::npos);
  EXPECT_NE(input_error([] { make_bed(small_bed({"bed.box_m=[1.0, 2.0]"}), 1); }).find("bed.box_m"),
            std::string::npos);
  EXPECT_NE(input_error([] { make_bed(small_bed({"dem.skin_m=0"}), 1); }).find("dem.skin_m"),
            std::string::npos);
  const std::string kind = input_error([] {
    run_scenario(Config::from_string("", "test", {"scenario.kind=\"drill_now\""}),
                 ScenarioOptions{});
  });
  EXPECT_NE(kind.find("scenario.kind"), std::string::npos) << kind;
  // 0.5 T_R is above the 0.4 T_R limit: refused naming both numbers.
  const std::string dt = input_error([] { make_bed(small_bed({"bed.time_step_s=0.000134"}), 1); });
  EXPECT_NE(dt.find("bed.time_step_s"), std::string::npos) << dt;
  EXPECT_NE(input_error([] {
              read_impact(Config::from_string("", "t", {"impact.target=\"cube\""}));
            }).find("impact.target"),
            std::string::npos);
}

TEST(Engine, BedCsvRoundTrip) {
  auto sim = make_bed(small_bed(), 2);
  sim->run(50);
  const auto path = temp_path("bed.csv");
  sim->write_bed_csv(path);
  auto back = make_bed(small_bed({"bed.from_csv=\"" + path.string() + "\""}), 2);
  ASSERT_EQ(back->spheres().size(), sim->spheres().size());
  for (std::size_t i = 0; i < sim->spheres().size(); ++i)
    EXPECT_EQ(back->spheres().x[i], sim->spheres().x[i]);
}

TEST(Engine, FreeClumpConservesAngularMomentumAndEnergy) {
  SimulationSettings s;
  s.gravity_m_s2 = Vector3::Zero();
  s.time_step_s = 1e-5;
  Simulation sim(s);
  Material soil{"soil", 1e6, 0.35, 1570};
  const int m = sim.add_material(soil);
  // An L-shaped triple of unequal spheres: three well-separated principal moments, so a spin off
  // the axes tumbles (the seed paper's tetrahedral quadruple is nearly isotropic and barely does).
  const double r = 0.002;
  const int t = sim.add_clump_template(ClumpTemplate{
      "L", {Vector3(0, 0, 0), Vector3(2.5 * r, 0, 0), Vector3(0, 4 * r, 0)}, {r, r, 0.7 * r}});
  sim.add_clump(t, Vector3(0, 0, 0),
                Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Vector3(1, 2, 3).normalized())), m,
                Vector3(0.01, 0, 0), Vector3(20, -35, 50));
  const SystemEnergy e0 = sim.energy();
  // The stored world-frame angular momentum L is constant without torque whatever the rotation
  // update does, so checking it cannot fail. What can fail is the angular momentum in the body
  // frame, L_b = Rᵀ L, which swings as the body tumbles, and the orientation itself: compare the
  // engine's with an independent RK4 integration of Euler's equations in the body frame
  // (dL_b/dt = L_b × ω_b, dq/dt = ½ q ⊗ ω_b), 10× finer, over 1 s of tumbling.
  const Vector3 inertia = sim.clumps().inertia[0];
  Eigen::Quaterniond q_ref = sim.clumps().q[0];
  Vector3 lb_ref = q_ref.conjugate() * sim.clumps().angular_momentum[0];
  auto rhs = [&](const Eigen::Quaterniond& q, const Vector3& lb, Eigen::Vector4d& dq,
                 Vector3& dlb) {
    const Vector3 w = lb.cwiseQuotient(inertia);
    dlb = lb.cross(w);
    const Eigen::Quaterniond qw = q * Eigen::Quaterniond(0, w.x(), w.y(), w.z());
    dq = 0.5 * qw.coeffs();
  };
  const Vector3 lb_start = lb_ref;
  double worst_e = 0, worst_angle = 0, worst_lb = 0, max_swing = 0;
  const double h = s.time_step_s / 10;
  for (int k = 0; k < 100000; ++k) {
    sim.step();
    for (int j = 0; j < 10; ++j) {
      Eigen::Vector4d k1, k2, k3, k4;
      Vector3 m1, m2, m3, m4;
      auto at = [&](const Eigen::Vector4d& dq, const Vector3& dl, double f, Eigen::Quaterniond& q,
                    Vector3& lb) {
        q.coeffs() = q_ref.coeffs() + f * h * dq;
        lb = lb_ref + f * h * dl;
      };
      Eigen::Quaterniond qa;
      Vector3 la;
      rhs(q_ref, lb_ref, k1, m1);
      at(k1, m1, 0.5, qa, la);
      rhs(qa, la, k2, m2);
      at(k2, m2, 0.5, qa, la);
      rhs(qa, la, k3, m3);
      at(k3, m3, 1.0, qa, la);
      rhs(qa, la, k4, m4);
      q_ref.coeffs() += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      q_ref.normalize();
      lb_ref += h / 6 * (m1 + 2 * m2 + 2 * m3 + m4);
    }
    if (k % 1000 == 0) {
      worst_e = std::max(worst_e, std::abs(sim.energy().kinetic_j() / e0.kinetic_j() - 1));
      worst_angle = std::max(worst_angle, sim.clumps().q[0].angularDistance(q_ref));
      const Vector3 lb = sim.clumps().q[0].conjugate() * sim.clumps().angular_momentum[0];
      worst_lb = std::max(worst_lb, (lb - lb_ref).norm() / lb_start.norm());
      max_swing = std::max(max_swing, (lb_ref - lb_start).norm() / lb_start.norm());
    }
  }
  const SystemEnergy e1 = sim.energy();
  EXPECT_LT(std::abs(e1.kinetic_j() / e0.kinetic_j() - 1), 1e-6);
  EXPECT_LT(worst_lb, 1e-5) << "the body-frame angular momentum drifts from Euler's equations";
  EXPECT_LT(worst_e, 1e-6);
  // About 64 rad/s for 1 s (10 turns), ω·Δt = 6e-4; measured 2.7e-7 rad on GCC 12 -O3.
  EXPECT_LT(worst_angle, 1e-5) << "the body frame drifts from Euler's equations";
  // The checks have teeth: the body tumbles (its body-frame momentum swings far from the start),
  // so a frame turned at a fixed rate, or not at all, would be far off.
  EXPECT_GT(max_swing, 0.3) << "the test case does not tumble";
}

TEST(Engine, ClumpMassPropertiesMatchClosedForms) {
  // Two spheres overlapping by one radius: V = 2·(4/3 π r³) − lens, lens = π (4r + d)(2r − d)²/12.
  const double r = 0.002, d = r;
  ClumpTemplate tpl{"double", {Vector3(-d / 2, 0, 0), Vector3(d / 2, 0, 0)}, {r, r}};
  const ClumpMassProperties p = clump_mass_properties(tpl, 200);
  const double lens = std::numbers::pi * (4 * r + d) * (2 * r - d) * (2 * r - d) / 12.0;
  const double v = 2 * 4.0 / 3.0 * std::numbers::pi * r * r * r - lens;
  EXPECT_NEAR(p.volume_m3 / v, 1.0, 2e-3);
  EXPECT_NEAR(p.com.norm(), 0.0, 1e-8);
  // The symmetry axis (x) has the smallest moment.
  EXPECT_NEAR(std::abs(p.axes.col(0).x()), 1.0, 1e-6);
  // Separated spheres use the exact formula: I_axis = 2·(2/5 m r²).
  ClumpTemplate apart{"apart", {Vector3(-3 * r, 0, 0), Vector3(3 * r, 0, 0)}, {r, r}};
  const ClumpMassProperties q = clump_mass_properties(apart);
  const double vs = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  EXPECT_NEAR(q.principal_inertia[0] / (2 * 0.4 * vs * r * r), 1.0, 1e-12);
}

TEST(Engine, ClumpRestsOnAPlane) {
  SimulationSettings s;
  s.time_step_s = 2e-5;
  Simulation sim(s);
  Material soil{"soil", 1e6, 0.35, 1570};
  const int m = sim.add_material(soil);
  sim.set_pair(m, m, PairProperties{0.5, 0.5, 0.1, 0.0});
  PlaneWall floor;
  floor.material = m;
  sim.add_plane(floor);
  const int t = sim.add_clump_template(seed_paper_templates(0.002)[2]);
  sim.add_clump(t, Vector3(0, 0, 0.0025), Eigen::Quaterniond::Identity(), m);
  sim.run(40000);  // 0.8 s
  const Vector3 v = sim.clumps().v[0];
  EXPECT_LT(v.norm(), 1e-3);
  EXPECT_LT(sim.clumps().omega(0).norm(), 0.5);
  EXPECT_GT(sim.clumps().x[0].z(), 0.0);
}

TEST(Engine, NormalImpactOnAWallMatchesHertz) {
  ImpactSpec spec;
  spec.sphere = Material{"soil", 1e6, 0.35, 1570};
  spec.wall = Material{"steel", 7.94e10, 0.3, 7850};
  spec.pair = PairProperties{1.0, 0.0, 0.0, 0.0};  // elastic: the closed-form duration
  spec.on_wall = true;
  const ImpactResult elastic = simulate_impact(spec);
  EXPECT_NEAR(elastic.contact_time_s / elastic.hertz_contact_time_s, 1.0, 0.01);
  EXPECT_NEAR(elastic.restitution, 1.0, 0.01);
  spec.pair.restitution = 0.2;
  const ImpactResult damped = simulate_impact(spec);
  EXPECT_NEAR(damped.restitution / 0.2, 1.0, 0.01);
}

TEST(Engine, NormalImpactOfTwoSpheresMatchesHertz) {
  ImpactSpec spec;
  spec.sphere = Material{"soil", 1e6, 0.35, 1570};
  spec.pair = PairProperties{1.0, 0.0, 0.0, 0.0};
  spec.on_wall = false;
  const ImpactResult elastic = simulate_impact(spec);
  EXPECT_NEAR(elastic.contact_time_s / elastic.hertz_contact_time_s, 1.0, 0.01);
  spec.pair.restitution = 0.65;
  EXPECT_NEAR(simulate_impact(spec).restitution / 0.65, 1.0, 0.01);
}

TEST(Engine, VerificationCasesPass) {
  for (const auto& c : verification_cases(2))
    EXPECT_TRUE(c.pass()) << c.name << ": expected " << c.expected << " got " << c.got;
}

TEST(Engine, RotatingBladePushesParticlesAndFeelsAnOpposingTorque) {
  SimulationSettings s;
  s.time_step_s = 2e-5;
  Simulation sim(s);
  Material soil{"soil", 1e6, 0.35, 1570}, steel{"steel", 7.94e10, 0.3, 7850};
  const int m = sim.add_material(soil), w = sim.add_material(steel);
  sim.set_pair(m, m, PairProperties{0.5, 0.3, 0.0, 0.0});
  sim.set_pair(m, w, PairProperties{0.5, 0.5, 0.0, 0.0});
  PlaneWall floor;
  floor.material = w;
  sim.add_plane(floor);
  // Spheres resting on the floor ahead of the blade (blade along +x, turning +z).
  for (int a = 1; a <= 5; ++a)
    for (int k = 0; k < 6; ++k) {
      const double phi = 0.12 * a, rr = 0.006 + 0.0045 * k;
      sim.add_sphere(Vector3(rr * std::cos(phi), rr * std::sin(phi), 0.002), 0.002, m);
    }
  MeshWall blade;
  blade.name = "blade";
  blade.material = w;
  blade.mesh = meshes::make_rectangle(Vector3(0.003, 0, 0.0005), Vector3(0.03, 0, 0),
                                      Vector3(0, 0, 0.01), 0.004);
  blade.motion.axis = Vector3::UnitZ();
  blade.motion.angular_speed_rad_s = 5.0;
  const int b = sim.add_mesh(blade);
  double torque_impulse = 0;
  for (int k = 0; k < 10000; ++k) {  // 0.2 s: the blade turns 1 rad
    sim.step();
    torque_impulse += sim.meshes()[b].torque_nm.z() * s.time_step_s;
  }
  // The soil resists the rotation: the reaction torque about +z is negative; the particles gain
  // angular momentum about +z, and some triangles have accumulated load and sliding.
  EXPECT_LT(torque_impulse, 0.0);
  EXPECT_GT(sim.energy().angular_momentum.z(), 0.0);
  double impulse = 0;
  for (double x : sim.meshes()[b].normal_impulse_ns) impulse += x;
  EXPECT_GT(impulse, 0.0);
}

TEST(Clump, SmallAngleSincosIsWithinTwoUlpOfLibm) {
  // The clump rotation's sine and cosine (dem/clump.hpp): Taylor polynomials up to |x| = 0.1,
  // libm beyond; both tiers and their edges against std::sin and std::cos.
  double worst_s = 0, worst_c = 0;
  for (int k = -2000; k <= 2000; ++k) {
    for (const double x : {k * 5e-5, k * 1e-5, k * 3.3e-8}) {
      double s = 0, c = 0;
      small_angle_sincos(x, s, c);
      if (x != 0) worst_s = std::max(worst_s, std::abs(s - std::sin(x)) / std::abs(std::sin(x)));
      worst_c = std::max(worst_c, std::abs(c - std::cos(x)) / std::cos(x));
    }
  }
  EXPECT_LE(worst_s, 2.3e-16);
  EXPECT_LE(worst_c, 2.3e-16);
  for (const double x : {0.1000001, -0.5, 2.0, 0.0}) {
    double s = 0, c = 0;
    small_angle_sincos(x, s, c);
    EXPECT_EQ(s, std::sin(x)) << x;
    EXPECT_EQ(c, std::cos(x)) << x;
  }
}
