// Rolling-resistance laws (dem/contact.hpp rolling_torques; dem/CONTACT_LAWS.md "Rolling
// resistance"): the stop time of a rolling sphere, objectivity (bodies turning together feel
// nothing), angular momentum, no reversal within a step, no chatter at rest, and the config key.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "core/config.hpp"
#include "core/error.hpp"
#include "dem/contact.hpp"
#include "dem/simulation.hpp"
#include "dem/verification_laws.hpp"
#include "meshes/trimesh.hpp"

namespace auger::dem {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRadius_m = 0.004;
constexpr double kGravity_m_s2 = 9.81;

Material soil() { return {"soil", 1.0e6, 0.35, 1570}; }
Material steel() { return {"steel", 7.94e10, 0.30, 7850}; }
double sphere_mass_kg(double r) { return 1570 * 4.0 / 3.0 * kPi * r * r * r; }

PairConstants with_model(PairProperties p, RollingModel m, const Material& a, const Material& b) {
  p.rolling_model = m;
  return make_pair_constants(a, b, p);
}

const std::vector<std::pair<RollingModel, const char*>> kModels = {
    {RollingModel::edem, "edem"},
    {RollingModel::cdt, "cdt"},
    {RollingModel::cdt_limited, "cdt_limited"},
    {RollingModel::sds, "sds"}};
const std::vector<RollingModel> kObjective = {RollingModel::cdt_limited, RollingModel::sds};

// A loaded sphere–sphere contact of two 4 mm soil spheres (JKR off), evaluated once.
struct PairContact {
  PairConstants pc;
  ContactGeometry g;
  ContactHistory h;
  ContactResult r;
  RollingContact rc;
};
PairContact pair_contact(RollingModel m, const Vec3& wi, const Vec3& wj,
                         const Vec3& n = Vec3(0.3, -0.2, 0.93).normalized()) {
  PairContact c;
  c.pc = with_model({0.65, 0.36, 0.2, 0.0}, m, soil(), soil());
  const double mass = sphere_mass_kg(kRadius_m);
  c.g = {n, 1e-5, kRadius_m / 2, mass / 2, Vec3::Zero()};
  c.r = evaluate(HertzMindlin{}, c.pc, c.g, c.h, 1e-5);
  c.rc.n = n;
  c.rc.omega_i = wi;
  c.rc.omega_j = wj;
  c.rc.lever_i_m = c.rc.lever_j_m = kRadius_m - 0.5e-5;
  c.rc.r_star_m = kRadius_m / 2;
  c.rc.overlap_m = 1e-5;
  c.rc.mass_i_kg = c.rc.mass_j_kg = mass;
  c.rc.inv_inertia_i = c.rc.inv_inertia_j = 1.0 / (0.4 * mass * kRadius_m * kRadius_m);
  c.rc.wall = false;
  return c;
}

// A sphere rolling on a plane at v0 stops at t = 1.4 v0 / (μr g) under every law: rolling without
// slip, (m + I/R²) dv/dt = −μr m g (sds once its spring is on the plastic limit, ~1e-2 rad).
TEST(Rolling, EveryLawStopsARollingSphereOnTime) {
  for (const auto& [m, name] : kModels) {
    const PairConstants pc = with_model({0.2, 0.5, 0.05, 0.0}, m, soil(), steel());
    const double t_expected = 1.4 * 0.1 / (0.05 * kGravity_m_s2);
    EXPECT_NEAR(rolling_stop_time_s(pc, 0.1) / t_expected, 1.0, 0.01) << name;
  }
}

// Two spheres turning rigidly together (same ω, any direction): the objective laws give no
// torque and sds winds up no rolling rotation; edem and cdt are not both zero.
TEST(Rolling, APairTurningTogetherFeelsNoRollingTorque) {
  const Vec3 omega(3.0, -1.0, 2.0);
  for (RollingModel m : {RollingModel::cdt, RollingModel::cdt_limited, RollingModel::sds}) {
    PairContact c = pair_contact(m, omega, omega);
    for (int k = 0; k < 10; ++k) {
      const RollingTorques t = rolling_torques(c.pc, c.rc, c.r, c.h, 1e-5);
      EXPECT_EQ(t.on_i.norm(), 0.0) << static_cast<int>(m);
      EXPECT_EQ(t.on_j.norm(), 0.0) << static_cast<int>(m);
    }
    EXPECT_EQ(c.h.roll_rad.norm(), 0.0);
  }
  PairContact e = pair_contact(RollingModel::edem, omega, omega);
  EXPECT_GT(rolling_torques(e.pc, e.rc, e.r, e.h, 1e-5).on_i.norm(),
            0.0);  // EDEM type A is not objective
}

// A sphere on a wall that turns with it (ω_i = the wall's ω, with a component in the tangent
// plane, as on the auger's helical flight): the objective laws give none, cdt (LIGGGHTS: the
// particle's own ω on walls) the full μr F R_i with the normal part removed, edem μr F R_i.
TEST(Rolling, ASphereCarriedByATurningWallFeelsNoTorqueInTheObjectiveLaws) {
  const Vec3 n = Vec3::UnitZ(), omega(2.0, 0.0, 5.0);
  for (const auto& [m, name] : kModels) {
    PairContact c = pair_contact(m, omega, omega, n);
    c.rc.wall = true;
    c.rc.inv_inertia_j = 0;
    c.rc.r_star_m = kRadius_m;
    const double f = c.r.rolling_limit_n;  // edem: the limit of the evaluated contact
    double mag = 0;
    for (int k = 0; k < 10; ++k) mag = rolling_torques(c.pc, c.rc, c.r, c.h, 1e-5).on_i.norm();
    if (m == RollingModel::edem) {
      EXPECT_NEAR(mag, 0.2 * f * c.rc.lever_i_m, 1e-12) << name;
    } else if (m == RollingModel::cdt) {
      // LIGGGHTS: μr k_n δ R_i ω̂ with the normal part removed: |ω_⊥| / |ω| of the full torque
      const double fh = 4.0 / 3.0 * c.pc.e_star_pa * std::sqrt(kRadius_m * 1e-5) * 1e-5;
      EXPECT_NEAR(mag, 0.2 * fh * kRadius_m * 2.0 / omega.norm(), 1e-12) << name;
    } else {
      EXPECT_EQ(mag, 0.0) << name;
    }
  }
}

// The pair torques are equal and opposite (a couple): angular momentum of the pair is kept.
TEST(Rolling, PairTorquesAreEqualAndOpposite) {
  for (RollingModel m : {RollingModel::cdt, RollingModel::cdt_limited, RollingModel::sds}) {
    PairContact c = pair_contact(m, Vec3(40, 3, -7), Vec3(-5, 20, 1));
    for (int k = 0; k < 5; ++k) {
      const RollingTorques t = rolling_torques(c.pc, c.rc, c.r, c.h, 1e-5);
      EXPECT_GT(t.on_i.norm(), 0.0);
      EXPECT_LT((t.on_i + t.on_j).norm(), 1e-15 * t.on_i.norm());
      EXPECT_LT(std::abs(t.on_i.dot(c.rc.n)), 1e-12 * t.on_i.norm());  // no torsion
    }
  }
}

// Two spheres pressed together in a simulation, spinning differently, no gravity: the total
// angular momentum is kept by the objective laws (and cdt); EDEM type A changes it.
double angular_momentum_drift(RollingModel m) {
  SimulationSettings s;
  s.gravity_m_s2 = Vector3::Zero();
  s.time_step_s = 2e-6;
  Simulation sim(s);
  const int mat = sim.add_material(soil());
  PairProperties p{0.5, 0.36, 0.2, 0.0};
  p.rolling_model = m;
  sim.set_pair(mat, mat, p);
  // Approaching slowly so that they stay in contact for the whole run.
  sim.add_sphere(Vector3(0, 0, 0), kRadius_m, mat, Vector3(0.002, 0, 0), Vector3(0, 30, 10));
  sim.add_sphere(Vector3(2 * kRadius_m - 1e-6, 0.0, 0), kRadius_m, mat, Vector3(-0.002, 0, 0),
                 Vector3(5, -20, 0));
  const Vector3 l0 = sim.energy().angular_momentum;
  sim.run(2000);
  return (sim.energy().angular_momentum - l0).norm() / l0.norm();
}

TEST(Rolling, AngularMomentumOfAPairIsKept) {
  for (RollingModel m : {RollingModel::cdt, RollingModel::cdt_limited, RollingModel::sds})
    EXPECT_LT(angular_momentum_drift(m), 1e-9) << static_cast<int>(m);
  EXPECT_GT(angular_momentum_drift(RollingModel::edem), 1e-3);
}

// cdt_limited cannot reverse the relative rolling rotation within one step: applying its torque
// for Δt to both bodies leaves ω_⊥ pointing the same way (or zero), for any |ω_⊥|.
TEST(Rolling, LimitedTorqueNeverReversesTheRelativeRotationInOneStep) {
  const double dt = 1e-5;
  for (double scale : {1e-6, 1e-3, 1.0, 1e3}) {
    PairContact c = pair_contact(RollingModel::cdt_limited, scale * Vec3(1, 2, 0.5),
                                 scale * Vec3(-0.3, 0.1, 0));
    const RollingTorques t = rolling_torques(c.pc, c.rc, c.r, c.h, dt);
    const Vec3 wi = c.rc.omega_i + dt * c.rc.inv_inertia_i * t.on_i;
    const Vec3 wj = c.rc.omega_j + dt * c.rc.inv_inertia_j * t.on_j;
    auto perp = [&](Vec3 w) { return Vec3(w - w.dot(c.rc.n) * c.rc.n); };
    const Vec3 before = perp(c.rc.omega_i - c.rc.omega_j), after = perp(wi - wj);
    EXPECT_GE(after.dot(before), -1e-12 * before.squaredNorm()) << scale;
    EXPECT_LE(after.norm(), before.norm() * (1 + 1e-12)) << scale;
    EXPECT_LE(t.on_i.norm(), 0.2 * c.r.rolling_limit_n * c.rc.r_star_m * (1 + 1e-12));  // the cap
  }
  // cdt, unlimited, does reverse a small rotation: that is the chatter.
  PairContact c = pair_contact(RollingModel::cdt, Vec3(1e-3, 0, 0), Vec3::Zero(), Vec3::UnitZ());
  const RollingTorques t = rolling_torques(c.pc, c.rc, c.r, c.h, dt);
  EXPECT_LT((c.rc.omega_i + dt * c.rc.inv_inertia_i * t.on_i).x(), 0.0);
}

// A sphere resting on a plane, given a small spin: the step-to-step angular speed afterwards.
// The constant torques (edem, cdt) keep flipping ω by about τ Δt / I every step; the limited
// torque and the spring–dashpot bring it to rest. Returns the rms |ω| over the last half.
double rest_rms_omega(RollingModel m, double* kick_rad_s) {
  const PairConstants pc = with_model({0.2, 0.5, 0.2, 0.0}, m, soil(), steel());
  const double r = kRadius_m, mass = sphere_mass_kg(r), inertia = 0.4 * mass * r * r;
  const double dt = sphere_on_plane_step_s();
  *kick_rad_s =
      pc.mu_r * mass * kGravity_m_s2 * r * dt / inertia;  // τ Δt / I of the constant torque
  const int steps = 20000;
  double sum2 = 0;
  int k = 0;
  simulate_sphere_on_plane(pc, Vec3::Zero(), Vec3(0, 0.01, 0), steps * dt,
                           [&](const Vec3&, const Vec3& w, double) {
                             if (k++ >= steps / 2) sum2 += w.squaredNorm();
                             return true;
                           });
  return std::sqrt(sum2 / (k - steps / 2));
}

TEST(Rolling, OnlyTheContinuousLawsComeToRest) {
  double kick = 0;
  std::vector<double> rms;
  for (const auto& [m, name] : kModels) {
    rms.push_back(rest_rms_omega(m, &kick));
    std::printf("rest on a plane, %-11s rms |omega| = %.3g rad/s = %.3g tau dt / I\n", name,
                rms.back(), rms.back() / kick);
  }
  EXPECT_GT(rms[0], 0.01 * kick);  // edem
  EXPECT_GT(rms[1], 0.01 * kick);  // cdt
  EXPECT_LT(rms[2], 1e-3 * kick);  // cdt_limited
  EXPECT_LT(rms[3], 1e-3 * kick);  // sds
}

// A sphere resting off-axis on a flat mesh turntable, carried round with it (ω = Ω z): the
// objective laws leave its spin alone; EDEM type A brakes it against its own ω.
double turntable_spin_ratio(RollingModel m) {
  SimulationSettings s;
  s.time_step_s = 2e-5;
  Simulation sim(s);
  const int ms = sim.add_material(soil());
  const int mw = sim.add_material(steel());
  PairProperties p{0.2, 0.5, 0.2, 0.0};
  p.rolling_model = m;
  sim.set_pair(ms, mw, p);
  sim.set_pair(ms, ms, p);
  const double omega = 2.0;
  const double mass = sphere_mass_kg(kRadius_m);
  const double delta0 = std::pow(
      mass * 9.81 / (4.0 / 3.0 * sim.pair(ms, mw).e_star_pa * std::sqrt(kRadius_m)), 2.0 / 3.0);
  const Vector3 x0(0.01, 0, kRadius_m - delta0);
  sim.add_sphere(x0, kRadius_m, ms, Vector3(0, omega * 0.01, 0), Vector3(0, 0, omega));
  // Spheres before the mesh: its broad-phase margin is sized by the largest sphere present.
  MeshWall plate;
  plate.name = "plate";
  plate.material = mw;
  plate.mesh = meshes::make_rectangle(Vector3(-0.03, -0.03, 0), Vector3(0.06, 0, 0),
                                      Vector3(0, 0.06, 0), 0.01);
  plate.motion.axis = Vector3::UnitZ();
  plate.motion.angular_speed_rad_s = omega;
  sim.add_mesh(plate);
  sim.run(10000);  // 0.2 s
  return sim.spheres().omega[0].z() / omega;
}

TEST(Rolling, ASphereCarriedByATurntableKeepsItsSpin) {
  for (RollingModel m : kObjective)
    EXPECT_NEAR(turntable_spin_ratio(m), 1.0, 0.02) << static_cast<int>(m);
  EXPECT_LT(turntable_spin_ratio(RollingModel::edem), 0.9);
}

TEST(Rolling, TheConfigKeySelectsTheLawAndRefusesOthers) {
  const Config d = Config::defaults();
  EXPECT_EQ(read_pair(d, "soil_soil").rolling_model, RollingModel::sds);
  EXPECT_EQ(read_pair(d, "soil_steel").rolling_model, RollingModel::sds);
  for (const auto& [m, name] : kModels) {
    const Config cfg = Config::from_string(
        std::string("[pairs.soil_soil]\nrolling_model = \"") + name + "\"\n", "user.toml");
    EXPECT_EQ(read_pair(cfg, "soil_soil").rolling_model, m) << name;
    EXPECT_EQ(make_pair_constants(soil(), soil(), read_pair(cfg, "soil_soil")).rolling, m) << name;
  }
  try {
    read_pair(Config::from_string("[pairs.soil_soil]\nrolling_model = \"type_c\"\n", "user.toml"),
              "soil_soil");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("user.toml"), std::string::npos) << msg;
    EXPECT_NE(msg.find("pairs.soil_soil.rolling_model"), std::string::npos) << msg;
    EXPECT_NE(msg.find("type_c"), std::string::npos) << msg;
  }
}

// One sds step from rest in its elastic branch against the closed form of CONTACT_LAWS.md:
// θ_r = ω_⊥ Δt, M = −k_r θ_r − c_r ω_⊥ with k_r = 2.25 (2 E* a) μr² R*², c_r = η_r 2 sqrt(I_r k_r),
// 1/I_r = 1/(I_i + m_i l_i²) + 1/(I_j + m_j l_j²); spheres of unequal inertia and levers, and a
// wall (1/I_j = 0: I_r = I_i + m_i l_i²).
TEST(Rolling, SdsElasticStepIsTheSpringAndDamperOfItsClosedForm) {
  const double dt = 1e-6;
  for (const bool wall : {false, true}) {
    PairContact c =
        pair_contact(RollingModel::sds, Vec3(0.4, 0.0, 0.0), Vec3(-0.1, 0.3, 0.0), Vec3::UnitZ());
    c.rc.wall = wall;
    c.rc.lever_j_m = 0.7 * kRadius_m;
    c.rc.mass_j_kg *= 1.5;
    c.rc.inv_inertia_j = wall ? 0.0 : 0.5 * c.rc.inv_inertia_i;
    const RollingTorques t = rolling_torques(c.pc, c.rc, c.r, c.h, dt);
    const Vec3 w(0.5, -0.3, 0.0);  // ω_i − ω_j (a wall: relative to its rotation), in plane
    const double k_r = 2.25 * 2.0 * c.pc.e_star_pa * c.r.contact_radius_m * c.pc.mu_r * c.pc.mu_r *
                       c.rc.r_star_m * c.rc.r_star_m;
    const double i_i = 1.0 / c.rc.inv_inertia_i + c.rc.mass_i_kg * c.rc.lever_i_m * c.rc.lever_i_m;
    const double i_j =
        1.0 / (0.5 * c.rc.inv_inertia_i) + c.rc.mass_j_kg * c.rc.lever_j_m * c.rc.lever_j_m;
    const double i_r = wall ? i_i : 1.0 / (1.0 / i_i + 1.0 / i_j);
    const double c_r = kRollingDampingRatio * 2.0 * std::sqrt(i_r * k_r);
    const Vec3 expected = -k_r * w * dt - c_r * w;
    ASSERT_LT(expected.norm(), c.pc.mu_r * c.r.rolling_limit_n * c.rc.r_star_m)  // elastic
        << "wall " << wall;
    EXPECT_LT((t.on_i - expected).norm(), 1e-13 * expected.norm()) << "wall " << wall;
    EXPECT_LT((c.h.roll_rad - w * dt).norm(), 1e-15 * (w * dt).norm()) << "wall " << wall;
  }
}

}  // namespace
}  // namespace auger::dem
