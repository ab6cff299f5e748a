// Parallel bonds (dem/bond.hpp; dem/BONDS.md): closed-form tension, shear, bending and torsion of
// a bonded pair, the breaking point of each and of combined loads, objectivity under rigid motion,
// the balance of forces and moments, energy conservation of a free elastic bonded chain and the
// static deflection of a bonded cantilever against its discrete beam solution.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "dem/bond.hpp"

namespace auger::dem {
namespace {

using Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;
constexpr double kR = 0.004;                                       // sphere radius, m
constexpr double kMass = 1570.0 * 4.0 / 3.0 * kPi * kR * kR * kR;  // kg
constexpr double kInertia = 0.4 * kMass * kR * kR;                 // kg·m²

BondParameters params() {
  BondParameters p;
  p.normal_stiffness_pa_m = 2.0e10;  // k̄n, Pa/m
  p.shear_stiffness_pa_m = 8.0e9;    // k̄s
  p.radius_multiplier = 0.5;
  p.tensile_strength_pa = 2.0e5;
  p.shear_strength_pa = 3.0e5;
  return p;
}

// Sphere j at the origin, i above it along +z, the bond point half-way.
BondKinematics at_rest(const Vector3d& n = Vector3d::UnitZ()) {
  return {n, Vector3d::Zero(), Vector3d::Zero(), Vector3d::Zero(), kR, kR, kMass / 2};
}

TEST(Bond, SectionIsACircle) {
  const BondSection x = BondSection::of(params(), 0.004, 0.003);
  EXPECT_DOUBLE_EQ(x.radius_m, 0.5 * 0.003);
  EXPECT_DOUBLE_EQ(x.area_m2, kPi * 0.0015 * 0.0015);
  EXPECT_DOUBLE_EQ(x.inertia_m4, kPi * std::pow(0.0015, 4) / 4);
  EXPECT_DOUBLE_EQ(x.polar_m4, kPi * std::pow(0.0015, 4) / 2);
}

// Runs `steps` steps of a constant relative motion; returns the step (1-based) at which the bond
// broke, or 0.
// The bond breaks in the first step whose accumulated motion reaches the threshold.
void expect_breaks_at(int broke, double increment, double threshold) {
  ASSERT_GT(broke, 0);
  EXPECT_GE(broke * increment, threshold * (1 - 1e-9));
  EXPECT_LT((broke - 1) * increment, threshold * (1 + 1e-9));
}

int drive(BondState& s, const BondParameters& p, const BondSection& x, const BondKinematics& k,
          double dt, int steps, BondLoad* last = nullptr) {
  for (int i = 1; i <= steps; ++i) {
    const BondLoad l = update_bond(s, p, x, k, dt);
    if (last) *last = l;
    if (l.broke) return i;
  }
  return 0;
}

TEST(Bond, TensionFollowsTheNormalStiffnessAndBreaksAtTheTensileStrength) {
  const BondParameters p = params();
  const BondSection x = BondSection::of(p, kR, kR);
  BondKinematics k = at_rest();
  const double v = 1e-3, dt = 1e-6;  // i moves away from j at 1 mm/s
  k.v_rel = v * k.n;
  BondState s;
  BondLoad l;
  drive(s, p, x, k, dt, 100, &l);
  const double u = v * dt * 100;
  EXPECT_NEAR(s.normal_force_n, -p.normal_stiffness_pa_m * x.area_m2 * u, 1e-12);
  EXPECT_NEAR(l.force_on_i.z(), -p.normal_stiffness_pa_m * x.area_m2 * u,
              1e-12);  // pulls i back to j
  EXPECT_NEAR(l.tensile_stress_pa, p.normal_stiffness_pa_m * u, 1e-6);
  EXPECT_TRUE(l.torque_on_i.isZero(0) && l.torque_on_j.isZero(0));
  // Breaks when k̄n u = σ̄c, u = 1e-5 m here: at step 10,000 (not borderline: the next step's u is
  // 1.0001e-5).
  BondState t;
  const int broke = drive(t, p, x, k, dt, 20000);
  const double u_break = p.tensile_strength_pa / p.normal_stiffness_pa_m;
  expect_breaks_at(broke, v * dt, u_break);
  EXPECT_FALSE(t.intact);
  // Broken stays broken, with no load, also when pushed back together.
  k.v_rel = -v * k.n;
  const BondLoad after = update_bond(t, p, x, k, dt);
  EXPECT_FALSE(t.intact);
  EXPECT_FALSE(after.broke);
  EXPECT_TRUE(after.force_on_i.isZero(0));
}

TEST(Bond, CompressionDoesNotBreakTheBondInTension) {
  const BondParameters p = params();
  const BondSection x = BondSection::of(p, kR, kR);
  BondKinematics k = at_rest();
  k.v_rel = -1e-3 * k.n;  // approaching
  BondState s;
  EXPECT_EQ(drive(s, p, x, k, 1e-6, 20000), 0);
  EXPECT_GT(s.normal_force_n, 0);
  EXPECT_NEAR(s.normal_force_n, p.normal_stiffness_pa_m * x.area_m2 * 2e-5, 1e-9);
}

TEST(Bond, ShearFollowsTheShearStiffnessBalancesMomentsAndBreaksAtTheShearStrength) {
  const BondParameters p = params();
  const BondSection x = BondSection::of(p, kR, kR);
  BondKinematics k = at_rest();
  const double v = 1e-3, dt = 1e-6;
  k.v_rel = Vector3d(v, 0, 0);
  BondState s;
  BondLoad l;
  drive(s, p, x, k, dt, 500, &l);
  const double u = v * dt * 500;
  EXPECT_NEAR(l.force_on_i.x(), -p.shear_stiffness_pa_m * x.area_m2 * u, 1e-12);
  EXPECT_NEAR(l.shear_stress_pa, p.shear_stiffness_pa_m * u, 1e-6);
  // The shear force acts at the bond point: torque −l n × F on i, the same on j; with the centre
  // distance l_i + l_j along n the moments about any point balance.
  const Vector3d f = l.force_on_i;
  EXPECT_TRUE(l.torque_on_i.isApprox(-kR * Vector3d::UnitZ().cross(f), 1e-12));
  const Vector3d xi(0, 0, 2 * kR), xj = Vector3d::Zero();
  const Vector3d total = xi.cross(f) + xj.cross(-f) + l.torque_on_i + l.torque_on_j;
  EXPECT_LT(total.norm(), 1e-15);
  BondState t;
  const int broke = drive(t, p, x, k, dt, 100000);
  expect_breaks_at(broke, v * dt, p.shear_strength_pa / p.shear_stiffness_pa_m);
}

TEST(Bond, BendingFollowsTheFlexuralStiffnessAndBreaksOnTheTensileSide) {
  const BondParameters p = params();
  const BondSection x = BondSection::of(p, kR, kR);
  BondKinematics k = at_rest();
  const double w = 0.1, dt = 1e-6;  // i turns about x against j
  k.omega_i = Vector3d(w, 0, 0);
  BondState s;
  BondLoad l;
  drive(s, p, x, k, dt, 1000, &l);
  const double theta = w * dt * 1000;
  EXPECT_NEAR(l.torque_on_i.x(), -p.normal_stiffness_pa_m * x.inertia_m4 * theta, 1e-15);
  EXPECT_NEAR(l.torque_on_j.x(), p.normal_stiffness_pa_m * x.inertia_m4 * theta, 1e-15);
  EXPECT_TRUE(l.force_on_i.isZero(0));
  EXPECT_NEAR(l.tensile_stress_pa, p.normal_stiffness_pa_m * x.radius_m * theta, 1e-6);
  // σ̄c = k̄n R̄ θ: θ = 2e5 / (2e10 · 0.002) = 5e-3 rad.
  BondState t;
  const int broke = drive(t, p, x, k, dt, 100000);
  expect_breaks_at(broke, w * dt, p.tensile_strength_pa / (p.normal_stiffness_pa_m * x.radius_m));
}

TEST(Bond, TorsionFollowsThePolarStiffnessAndBreaksAtTheShearStrength) {
  const BondParameters p = params();
  const BondSection x = BondSection::of(p, kR, kR);
  BondKinematics k = at_rest();
  const double w = 0.1, dt = 1e-6;
  k.omega_j = Vector3d(0, 0, -w);  // relative twist +w about n
  BondState s;
  BondLoad l;
  drive(s, p, x, k, dt, 1000, &l);
  const double theta = w * dt * 1000;
  EXPECT_NEAR(s.twist_moment_nm, -p.shear_stiffness_pa_m * x.polar_m4 * theta, 1e-18);
  EXPECT_NEAR(l.torque_on_i.z(), -p.shear_stiffness_pa_m * x.polar_m4 * theta, 1e-18);
  EXPECT_NEAR(l.shear_stress_pa, p.shear_stiffness_pa_m * x.radius_m * theta, 1e-6);
  EXPECT_DOUBLE_EQ(l.tensile_stress_pa, 0);
  BondState t;
  const int broke = drive(t, p, x, k, dt, 1000000);
  expect_breaks_at(broke, w * dt, p.shear_strength_pa / (p.shear_stiffness_pa_m * x.radius_m));
}

TEST(Bond, TensionAndBendingAddOnTheTensileSide) {
  const BondParameters p = params();
  const BondSection x = BondSection::of(p, kR, kR);
  // Half the tensile strength from a pull, then bending: breaks at half the bending angle alone.
  BondKinematics k = at_rest();
  const double dt = 1e-6;
  BondState s;
  k.v_rel = 1e-3 * k.n;
  drive(s, p, x, k, dt, 5000);  // u = 5e-6 m: σ = 1e5 Pa
  k.v_rel.setZero();
  k.omega_i = Vector3d(0, 0.1, 0);
  const int broke = drive(s, p, x, k, dt, 100000);
  const double theta_alone = p.tensile_strength_pa / (p.normal_stiffness_pa_m * x.radius_m);
  expect_breaks_at(broke, 0.1 * dt, 0.5 * theta_alone);
}

TEST(Bond, RigidMotionOfThePairKeepsItsLoads) {
  // Preload shear, twist and bending, then move the pair as one rigid body (turning about an
  // axis oblique to the bond by 90°): the loads keep their size and turn with the pair.
  const BondParameters p = params();
  const BondSection x = BondSection::of(p, kR, kR);
  BondState s;
  {
    BondKinematics k = at_rest();
    k.v_rel = Vector3d(1e-3, 5e-4, 2e-4);
    k.omega_i = Vector3d(0.2, -0.1, 0.05);
    drive(s, p, x, k, 1e-6, 200);
  }
  ASSERT_TRUE(s.intact);
  const double fn0 = s.normal_force_n, mt0 = s.twist_moment_nm;
  const Vector3d fs0 = s.shear_force, mb0 = s.bend_moment;
  const Vector3d axis = Vector3d(1, 2, 1.5).normalized();
  const double big_omega = 50, angle = kPi / 2;
  const int steps = 20000;
  const double dt = angle / big_omega / steps;
  for (int i = 1; i <= steps; ++i) {
    const Eigen::AngleAxisd r(big_omega * dt * i, axis);
    BondKinematics k = at_rest(r * Vector3d::UnitZ());
    k.omega_i = k.omega_j = big_omega * axis;  // ω × r terms cancel: v_rel = 0 at the bond point
    ASSERT_FALSE(update_bond(s, p, x, k, dt).broke);
  }
  const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  EXPECT_NEAR(s.normal_force_n, fn0, 1e-12 * std::abs(fn0) + 1e-18);
  EXPECT_NEAR(s.twist_moment_nm, mt0, 1e-12 * std::abs(mt0) + 1e-20);
  EXPECT_LT((s.shear_force - r * fs0).norm(), 1e-8 * fs0.norm());  // measured 3.1e-10
  EXPECT_LT((s.bend_moment - r * mb0).norm(), 1e-8 * mb0.norm());
  EXPECT_NEAR(s.shear_force.norm(), fs0.norm(), 1e-9 * fs0.norm());
}

// ------------------------------------------------------------------ chains of bonded spheres
struct Body {
  Vector3d x, v = Vector3d::Zero(), w = Vector3d::Zero(), f = Vector3d::Zero(),
              t = Vector3d::Zero();
};
struct Chain {
  std::vector<Body> b;
  std::vector<BondState> bonds;  // bond k joins b[k+1] (i) and b[k] (j)
  BondParameters p;
  BondSection x;
  int clamped = -1;  // index of a body held fixed (position and rotation), or −1

  explicit Chain(int n, const BondParameters& pp)
      : b(n), bonds(n - 1), p(pp), x(BondSection::of(pp, kR, kR)) {
    for (int i = 0; i < n; ++i) b[i].x = Vector3d(2 * kR * i, 0, 0);
  }
  void forces(double dt) {
    for (auto& o : b) o.f.setZero(), o.t.setZero();
    for (std::size_t k = 0; k < bonds.size(); ++k) {
      Body &bi = b[k + 1], &bj = b[k];
      const Vector3d d = bi.x - bj.x;
      const double dist = d.norm();
      BondKinematics kin;
      kin.n = d / dist;
      kin.lever_i_m = kin.lever_j_m = 0.5 * dist;
      kin.v_rel =
          bi.v + bi.w.cross(-kin.lever_i_m * kin.n) - bj.v - bj.w.cross(kin.lever_j_m * kin.n);
      kin.omega_i = bi.w;
      kin.omega_j = bj.w;
      kin.mass_star_kg = kMass / 2;
      const BondLoad l = update_bond(bonds[k], p, x, kin, dt);
      bi.f += l.force_on_i, bj.f -= l.force_on_i;
      bi.t += l.torque_on_i, bj.t += l.torque_on_j;
    }
  }
  // Velocity Verlet as the engine does it: half kick, drift, forces from the half-step velocities
  // (the bond increment v dt is then exactly the drift), half kick.
  void step(double dt, const Vector3d& tip_force = Vector3d::Zero()) {
    for (std::size_t i = 0; i < b.size(); ++i) {
      if (static_cast<int>(i) == clamped) continue;
      b[i].v += 0.5 * dt / kMass * b[i].f;
      b[i].w += 0.5 * dt / kInertia * b[i].t;
      b[i].x += dt * b[i].v;
    }
    forces(dt);
    b.back().f += tip_force;
    for (std::size_t i = 0; i < b.size(); ++i) {
      if (static_cast<int>(i) == clamped) continue;
      b[i].v += 0.5 * dt / kMass * b[i].f;
      b[i].w += 0.5 * dt / kInertia * b[i].t;
    }
  }
  double energy() const {
    double e = 0;
    for (const auto& o : b)
      e += 0.5 * kMass * o.v.squaredNorm() + 0.5 * kInertia * o.w.squaredNorm();
    for (const auto& s : bonds) e += bond_strain_energy_j(s, p, x);
    return e;
  }
  Vector3d angular_momentum() const {
    Vector3d l = Vector3d::Zero();
    for (const auto& o : b) l += kMass * o.x.cross(o.v) + kInertia * o.w;
    return l;
  }
};

struct ChainRun {
  double energy_drift, strain_share, momentum_change, angular_momentum_change;
};
// A free chain of 5 bonded spheres with random velocities, 400 of its shortest periods.
ChainRun free_chain(int steps_per_period) {
  BondParameters p = params();
  p.tensile_strength_pa = p.shear_strength_pa = 1e30;  // elastic only
  Chain c(5, p);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  for (auto& o : c.b) {
    o.v = 1e-3 * Vector3d(g(rng), g(rng), g(rng));
    o.w = 0.3 * Vector3d(g(rng), g(rng), g(rng));
  }
  const double period = bond_shortest_period_s(p, c.x, kMass, kMass, kInertia, kInertia, kR, kR);
  const double dt = period / steps_per_period;
  c.forces(0.0);  // zero increments: the bonds are stress-free where they formed
  const double e0 = c.energy();
  Vector3d p0 = Vector3d::Zero();
  for (const auto& o : c.b) p0 += kMass * o.v;
  const Vector3d l0 = c.angular_momentum();
  ChainRun r{0, 0, 0, 0};
  for (int i = 0; i < 400 * steps_per_period; ++i) {
    c.step(dt);
    r.energy_drift = std::max(r.energy_drift, std::abs(c.energy() - e0) / e0);
    double se = 0;
    for (const auto& s : c.bonds) se += bond_strain_energy_j(s, c.p, c.x);
    r.strain_share = std::max(r.strain_share, se / e0);
  }
  Vector3d p1 = Vector3d::Zero();
  for (const auto& o : c.b) p1 += kMass * o.v;
  r.momentum_change = (p1 - p0).norm() / p0.norm();
  r.angular_momentum_change = (c.angular_momentum() - l0).norm() / l0.norm();
  return r;
}

TEST(Bond, FreeElasticChainConservesEnergyAndMomentum) {
  const ChainRun coarse = free_chain(50), fine = free_chain(100);
  EXPECT_GT(coarse.strain_share, 0.2);  // the bonds do carry the motion (measured 0.75)
  // Measured 0.22 % at 50 steps per shortest period (0.32 % before the period had the
  // shear–rotation mode); a consistent, conservative update halves
  // its error twice per halving of the step (second order).
  EXPECT_LT(coarse.energy_drift, 0.01);
  EXPECT_GT(coarse.energy_drift / fine.energy_drift, 3.0);
  EXPECT_LT(coarse.momentum_change, 1e-12);
  EXPECT_LT(coarse.angular_momentum_change, 1e-10);  // measured 1e-14
}

TEST(Bond, ShortestPeriodIsTheStiffestMode) {
  const BondParameters p = params();
  const BondSection x = BondSection::of(p, kR, kR);
  // Two equal spheres, levers R: the in-plane modes decouple (b = 0); the shear–rotation mode
  // ω² = 2 k̄s A (1/m + R²/I) = 7 k̄s A/m is above the normal mode 2 k̄n A/m for k̄s/k̄n = 0.4 and
  // the bending mode 2 k̄n I/I_sphere (R̄ = R/2): it sets the period.
  const double t = bond_shortest_period_s(p, x, kMass, kMass, kInertia, kInertia, kR, kR);
  EXPECT_NEAR(t, 2 * kPi / std::sqrt(7 * p.shear_stiffness_pa_m * x.area_m2 / kMass), 1e-15);
  // With stiff shear the normal mode sets it: T = 2π sqrt(m*/(k̄n A)).
  BondParameters soft_shear = p;
  soft_shear.shear_stiffness_pa_m = 0.1 * p.normal_stiffness_pa_m;
  EXPECT_NEAR(bond_shortest_period_s(soft_shear, x, kMass, kMass, kInertia, kInertia, kR, kR),
              2 * kPi * std::sqrt(kMass / 2 / (p.normal_stiffness_pa_m * x.area_m2)), 1e-15);
}

TEST(Bond, CantileverDeflectsAsItsDiscreteBeam) {
  // A chain of N + 1 bonded spheres clamped at sphere 0, a small transverse load P at the last
  // centre. Each bond carries the shear P and the moment P·a_k (a_k: bond point → load), so the
  // static tip deflection is δ = N P/(k̄s A) + Σ_k (P a_k/(k̄n I)) a_k.
  BondParameters p = params();
  p.tensile_strength_pa = p.shear_strength_pa = 1e30;
  p.damping_ratio = 0.7;
  constexpr int kBonds = 4;
  Chain c(kBonds + 1, p);
  c.clamped = 0;
  const double load = 1e-4;  // N, along y
  const double period = bond_shortest_period_s(p, c.x, kMass, kMass, kInertia, kInertia, kR, kR);
  const double dt = period / 40;
  c.forces(0.0);
  double expected = kBonds * load / (p.shear_stiffness_pa_m * c.x.area_m2);
  for (int k = 0; k < kBonds; ++k) {
    const double a = (kBonds - k - 0.5) * 2 * kR;
    expected += load * a * a / (p.normal_stiffness_pa_m * c.x.inertia_m4);
  }
  // Add a little rotational drag so the bending modes settle too (the bond damps only forces).
  for (int i = 0; i < 400000; ++i) {
    c.step(dt, Vector3d(0, load, 0));
    for (auto& o : c.b) o.w *= 1 - 2e-3;
  }
  const double tip = c.b.back().x.y();
  EXPECT_GT(expected, 1e-9);
  EXPECT_NEAR(tip, expected, 1e-3 * expected);               // measured 2e-5 relative
  EXPECT_LT(c.b.back().v.norm() * period, 1e-4 * expected);  // at rest
}

TEST(Bond, FormsWithinTheGap) {
  EXPECT_TRUE(bond_forms(-1e-6, 0.004, 0.003, 0.0));
  EXPECT_TRUE(bond_forms(0.0, 0.004, 0.003, 0.0));
  EXPECT_FALSE(bond_forms(1e-6, 0.004, 0.003, 0.0));
  EXPECT_TRUE(bond_forms(2.9e-4, 0.004, 0.003, 0.1));
  EXPECT_FALSE(bond_forms(3.1e-4, 0.004, 0.003, 0.1));
}

TEST(Bond, SofteningBondLosesItsLoadLinearlyAndDissipatesItsEnergy) {
  // r_f = 3: pulled at a constant rate the tensile load rises as k̄n A u to σ̄c A at u0 = σ̄c/k̄n,
  // then falls linearly to zero at 3 u0, where the bond breaks carrying no load. Unloaded half way
  // down the softening branch it returns along the secant to zero load at zero opening, and the
  // work done on it (the area of the loop, σ̄c A · 3 u0 / 2 ... less what is stored) is dissipated.
  BondParameters p = params();
  p.softening_ratio = 3;
  const BondSection x = BondSection::of(p, kR, kR);
  const double ka = p.normal_stiffness_pa_m * x.area_m2,
               u0 = p.tensile_strength_pa / p.normal_stiffness_pa_m;
  const double f0 = p.tensile_strength_pa * x.area_m2;
  BondKinematics k = at_rest();
  const double dt = 1e-6, v = 1e-3;
  const double du = v * dt;
  k.v_rel = v * k.n;
  BondState s;
  double u = 0, work = 0, f_prev = 0;
  int broke = 0;
  for (int i = 1; i <= 100000 && !broke; ++i) {
    const BondLoad l = update_bond(s, p, x, k, dt);
    u += du;
    if (l.broke) {
      broke = i;
      break;
    }
    const double f = -l.force_on_i.dot(k.n);  // tension on i, towards j
    const double expect = u <= u0 ? ka * u : f0 * (3 * u0 - u) / (2 * u0);
    EXPECT_NEAR(f, expect, 1e-9 * f0) << "u/u0 = " << u / u0;
    work += 0.5 * (f + f_prev) * du;
    f_prev = f;
  }
  expect_breaks_at(broke, du, 3 * u0);
  // The whole triangle σ̄c A · 3 u0 / 2 was done on the bond and none of it is left to release.
  EXPECT_NEAR(work, 1.5 * f0 * u0, 2e-3 * f0 * u0);
  // Brittle (r_f = 1) the same pull breaks at u0 with f0 u0 / 2 stored, released at the break.
  BondState brittle;
  BondParameters q = params();
  expect_breaks_at(drive(brittle, q, x, k, dt, 100000), du, u0);

  // Unloading from u = 2 u0 (half way down): the load follows the secant (1 − D) k̄n A u, D = 3/4.
  BondState t;
  const int to_two = static_cast<int>(std::round(2 * u0 / du));
  drive(t, p, x, k, dt, to_two);
  EXPECT_NEAR(bond_load_fraction(t, p), 0.25, 1e-9);
  EXPECT_NEAR(bond_strain_energy_j(t, p, x), 0.25 * 0.5 * ka * 4 * u0 * u0, 1e-6 * f0 * u0);
  k.v_rel = -v * k.n;
  BondLoad back;
  drive(t, p, x, k, dt, to_two / 2, &back);  // back to u0: the secant gives 1/4 of k̄n A u0
  EXPECT_NEAR(-back.force_on_i.dot(k.n), 0.25 * ka * u0, 1e-6 * f0);
  EXPECT_TRUE(t.intact);
}

}  // namespace
}  // namespace auger::dem
