// Contact laws against their closed forms (PHYSICS.md "Hertz–Mindlin", "Hertz–Mindlin with JKR").
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "dem/contact.hpp"

namespace auger::dem {
namespace {

constexpr double kPi = std::numbers::pi;

// The seed paper's soil (table02_materials.csv) and soil–soil set (table10).
Material soil() { return {"soil", 1.0e6, 0.35, 1570}; }
Material steel() { return {"steel", 7.94e10, 0.30, 7850}; }
PairProperties soil_soil() { return {0.65, 0.36, 0.2, 5.85}; }
PairProperties soil_steel() { return {0.2, 0.5, 0.05, 0.0}; }

constexpr double kRadius_m = 0.004;         // the paper's soil spheres, radius 4 mm
constexpr double kRStar_m = kRadius_m / 2;  // two equal spheres
constexpr double kGamma_j_m2 = 5.85;

TEST(PairConstants, EffectiveModuliFollowTheFormulas) {
  const PairConstants c = make_pair_constants(soil(), steel(), soil_steel());
  const double e1 = 2 * 1.0e6 * 1.35, e2 = 2 * 7.94e10 * 1.3;
  EXPECT_NEAR(c.e_star_pa, 1 / ((1 - 0.35 * 0.35) / e1 + (1 - 0.09) / e2), 1e-6);
  EXPECT_NEAR(c.g_star_pa, 1 / ((2 - 0.35) / 1.0e6 + (2 - 0.30) / 7.94e10), 1e-6);  // (2−ν)/G form
  EXPECT_FALSE(c.jkr);
  const PairConstants ss = make_pair_constants(soil(), soil(), soil_soil());
  EXPECT_TRUE(ss.jkr);
  // PHYSICS.md quotes E* = 1.538 MPa soil–soil: E = 2.7 MPa, E* = E / (2 (1 − ν²)).
  EXPECT_NEAR(ss.e_star_pa, 2.7e6 / (2 * (1 - 0.35 * 0.35)), 1e-6);
  EXPECT_NEAR(ss.e_star_pa / 1e6, 1.538, 5e-4);
  EXPECT_NEAR(ss.beta, std::log(0.65) / std::sqrt(std::log(0.65) * std::log(0.65) + kPi * kPi),
              1e-15);
  EXPECT_LT(ss.beta, 0);
  EXPECT_DOUBLE_EQ(make_pair_constants(soil(), soil(), {1.0, 0.3, 0.1, 0}).beta, 0.0);
}

TEST(PairConstants, YoungsModulusOfSteelIsAbout206GPa) {
  EXPECT_NEAR(steel().youngs_modulus_pa(), 2 * 7.94e10 * 1.3, 1);
  EXPECT_NEAR(steel().youngs_modulus_pa() / 1e9, 206.4, 0.05);
}

TEST(PairConstants, BadValuesAreRefused) {
  EXPECT_THROW(make_pair_constants(soil(), soil(), {0.0, 0.3, 0.1, 0}), InputError);
  EXPECT_THROW(make_pair_constants(soil(), soil(), {1.2, 0.3, 0.1, 0}), InputError);
  EXPECT_THROW(make_pair_constants(soil(), soil(), {0.5, -0.1, 0.1, 0}), InputError);
  EXPECT_THROW(make_pair_constants({"x", -1, 0.3, 1000}, soil(), soil_steel()), InputError);
  EXPECT_THROW(make_pair_constants({"x", 1e6, 0.7, 1000}, soil(), soil_steel()), InputError);
}

// ---------------------------------------------------------------- JKR closed forms
class JkrClosedForms : public ::testing::Test {
 protected:
  double es = make_pair_constants(soil(), soil(), soil_soil()).e_star_pa;
  double g = kGamma_j_m2, r = kRStar_m;
  double scale = kPi * g * r;  // π γ R*
};

TEST_F(JkrClosedForms, ForceMinimumIsMinus3PiGammaR) {
  const double a_min = std::cbrt(9 * kPi * g * r * r / (4 * es));
  EXPECT_NEAR(jkr_force(a_min, g, es, r) / scale, -3.0, 1e-12);
  // and it is the minimum: neighbours are larger
  EXPECT_GT(jkr_force(a_min * 1.001, g, es, r), jkr_force(a_min, g, es, r));
  EXPECT_GT(jkr_force(a_min * 0.999, g, es, r), jkr_force(a_min, g, es, r));
}

TEST_F(JkrClosedForms, ForceAtZeroOverlapIsMinusEightThirds) {
  const double a0 = jkr_contact_radius(0.0, g, es, r, 0.0);
  EXPECT_NEAR(jkr_overlap(a0, g, es, r) / r, 0.0, 1e-14);
  EXPECT_NEAR(jkr_force(a0, g, es, r) / scale, -8.0 / 3.0, 1e-10);
}

TEST_F(JkrClosedForms, TurningPointIsMinusFiveThirds) {
  const double at = std::cbrt(kPi * g * r * r / (4 * es));
  EXPECT_NEAR(at, jkr_turning_contact_radius(g, es, r), 1e-18);
  EXPECT_NEAR(jkr_force(at, g, es, r) / scale, -5.0 / 3.0, 1e-12);
  // δ is smallest there
  EXPECT_LT(jkr_overlap(at, g, es, r), jkr_overlap(at * 1.001, g, es, r));
  EXPECT_LT(jkr_overlap(at, g, es, r), jkr_overlap(at * 0.999, g, es, r));
}

TEST_F(JkrClosedForms, CriticalRadiusIsMinusThreeHalves) {
  const double ac = jkr_critical_contact_radius(g, es, r);
  EXPECT_NEAR(jkr_force(ac, g, es, r) / scale, -1.5, 1e-12);
  // δ_c lies above the turning point, so the stable branch covers [δ_c, ∞).
  EXPECT_GT(jkr_critical_overlap(g, es, r),
            jkr_overlap(jkr_turning_contact_radius(g, es, r), g, es, r));
}

TEST_F(JkrClosedForms, CriticalOverlapOfThePaperSoilIsMinus78Micrometres) {
  // PHYSICS.md: δ_c ≈ −78.1 µm for E* = 1.538 MPa, γ = 5.85 J/m², R* = 2 mm.
  EXPECT_NEAR(jkr_critical_overlap(g, es, r) * 1e6, -78.1, 0.05);
  const PairConstants pc = make_pair_constants(soil(), soil(), soil_soil());
  EXPECT_NEAR(interaction_range_m(pc, r), -jkr_critical_overlap(g, es, r), 1e-18);
  EXPECT_EQ(interaction_range_m(make_pair_constants(soil(), steel(), soil_steel()), r), 0.0);
  // the hot loop's cube-root-free break test uses δ_c³ = k³ R*, for any R*
  for (double rs : {1e-4, 2e-3, 0.05}) {
    const double dc = jkr_critical_overlap(g, es, rs);
    EXPECT_NEAR(pc.jkr_break_cube * rs / (dc * dc * dc), 1.0, 1e-12) << rs;
    EXPECT_NEAR(jkr_break_coefficient(g, es) * std::cbrt(rs) / dc, 1.0, 1e-12) << rs;
  }
}

TEST_F(JkrClosedForms, ContactRadiusInversionIsAccurateOnTheStableBranch) {
  const double dc = jkr_critical_overlap(g, es, r);
  const double at = jkr_turning_contact_radius(g, es, r);
  double worst = 0;
  const int n = 2000;
  for (int i = 0; i <= n; ++i) {
    // from δ_c to 10 % of R* (soft soil overlaps reach a few %)
    const double delta = dc + (0.1 * r - dc) * std::pow(double(i) / n, 2);
    for (double guess : {0.0, at * 0.5, at * 1.01, 1e-3, 1.0}) {
      const double a = jkr_contact_radius(delta, g, es, r, guess);
      ASSERT_GT(a, at) << delta;
      // δ(a) must reproduce δ: relative error of a from the local slope dδ/da
      const double dd_da = 2 * a / r - std::sqrt(kPi * g / (es * a));
      const double rel = std::abs(jkr_overlap(a, g, es, r) - delta) / dd_da / a;
      worst = std::max(worst, rel);
    }
  }
  EXPECT_LT(worst, 1e-10);
}

TEST(JkrContactRadius, ReducesToHertzWithoutSurfaceEnergy) {
  EXPECT_NEAR(jkr_contact_radius(1e-5, 0.0, 1e6, 2e-3, 0.0), std::sqrt(2e-3 * 1e-5), 1e-16);
  EXPECT_EQ(jkr_contact_radius(-1e-5, 0.0, 1e6, 2e-3, 0.0), 0.0);
}

// ---------------------------------------------------------------- evaluate()
ContactGeometry approach(double delta, double vn = 0.0) {
  return {Vec3::UnitZ(), delta, kRStar_m, 1e-4, Vec3(0, 0, vn)};
}

TEST(Evaluate, HertzNormalForceMatchesTheClosedForm) {
  const PairConstants pc = make_pair_constants(soil(), steel(), soil_steel());
  ContactHistory h;
  const double delta = 2e-5;
  const ContactResult res = evaluate(HertzMindlin{}, pc, approach(delta), h, 1e-5);
  ASSERT_TRUE(res.active);
  const double fn = 4.0 / 3.0 * pc.e_star_pa * std::sqrt(kRStar_m) * std::pow(delta, 1.5);
  EXPECT_NEAR(res.normal_force_n, fn, 1e-12 * fn);
  EXPECT_NEAR(res.force_on_i.z(), fn, 1e-12 * fn);
  EXPECT_NEAR(res.rolling_limit_n, fn, 1e-12 * fn);
  EXPECT_FALSE(evaluate(HertzMindlin{}, pc, approach(-1e-9), h, 1e-5).active);
}

TEST(Evaluate, NormalDampingOpposesTheNormalVelocity) {
  const PairConstants pc = make_pair_constants(soil(), steel(), soil_steel());
  const double delta = 2e-5, v = 0.3;
  ContactHistory h1, h2, h0;
  const double f0 = evaluate(HertzMindlin{}, pc, approach(delta), h0, 1e-5).normal_force_n;
  const double f_in = evaluate(HertzMindlin{}, pc, approach(delta, -v), h1, 1e-5).normal_force_n;
  const double f_out = evaluate(HertzMindlin{}, pc, approach(delta, +v), h2, 1e-5).normal_force_n;
  const double s_n = 2 * pc.e_star_pa * std::sqrt(kRStar_m * delta);
  const double c = -2 * std::sqrt(5.0 / 6.0) * pc.beta * std::sqrt(s_n * 1e-4);
  EXPECT_NEAR(f_in - f0, c * v, 1e-10 * c * v);   // approaching: pushed back harder
  EXPECT_NEAR(f0 - f_out, c * v, 1e-10 * c * v);  // separating: held back
}

TEST(Evaluate, JkrFormsAtTouchingAndBreaksBelowCriticalOverlap) {
  const PairConstants pc = make_pair_constants(soil(), soil(), soil_soil());
  const double dc = jkr_critical_overlap(pc.gamma_j_m2, pc.e_star_pa, kRStar_m);
  ContactHistory h;
  // approaching from outside: no force at δ < 0
  EXPECT_FALSE(evaluate(HertzMindlinJKR{}, pc, approach(0.5 * dc), h, 1e-5).active);
  EXPECT_FALSE(h.touching);
  // touching: attractive −(8/3) π γ R*
  ContactResult r0 = evaluate(HertzMindlinJKR{}, pc, approach(0.0), h, 1e-5);
  ASSERT_TRUE(r0.active);
  EXPECT_NEAR(r0.normal_force_n / (kPi * pc.gamma_j_m2 * kRStar_m), -8.0 / 3.0, 1e-9);
  // pulled apart: holds at 0.99 δ_c, in tension
  ContactResult r1 = evaluate(HertzMindlinJKR{}, pc, approach(0.99 * dc), h, 1e-5);
  ASSERT_TRUE(r1.active);
  // on the stable branch between the force minimum (−3 π γ R*) and the turning point (−5/3)
  const double f1 = r1.normal_force_n / (kPi * pc.gamma_j_m2 * kRStar_m);
  EXPECT_GT(f1, -3.0);
  EXPECT_LT(f1, -5.0 / 3.0);
  // breaks beyond δ_c and does not re-form until touching again
  EXPECT_FALSE(evaluate(HertzMindlinJKR{}, pc, approach(1.01 * dc), h, 1e-5).active);
  EXPECT_FALSE(evaluate(HertzMindlinJKR{}, pc, approach(0.5 * dc), h, 1e-5).active);
  EXPECT_TRUE(evaluate(HertzMindlinJKR{}, pc, approach(1e-9), h, 1e-5).active);
}

TEST(Evaluate, JkrQuasiStaticLoopReachesMinus3PiGammaRAndSnapsOffAtCriticalOverlap) {
  // Displacement control: approach from outside (no force until touching, then the jump to
  // −8/3 π γ R*), load to δ = 0.05 R*, then pull apart in small steps until the contact breaks.
  const PairConstants pc = make_pair_constants(soil(), soil(), soil_soil());
  const double pgr = kPi * pc.gamma_j_m2 * kRStar_m;
  const double dc = jkr_critical_overlap(pc.gamma_j_m2, pc.e_star_pa, kRStar_m);
  const double step = 1e-4 * std::abs(dc);
  ContactHistory h;
  double delta = 0.5 * dc;
  for (; delta < 0; delta += step)
    ASSERT_FALSE(evaluate(HertzMindlinJKR{}, pc, approach(delta), h, 1e-6).active);
  const ContactResult jump = evaluate(HertzMindlinJKR{}, pc, approach(delta), h, 1e-6);
  ASSERT_TRUE(jump.active);
  EXPECT_NEAR(jump.normal_force_n / pgr, -8.0 / 3.0, 1e-3);
  for (; delta < 0.05 * kRStar_m; delta += step)
    evaluate(HertzMindlinJKR{}, pc, approach(delta), h, 1e-6);
  double f_min = 0, last_delta = 0;
  for (;; delta -= step) {
    const ContactResult r = evaluate(HertzMindlinJKR{}, pc, approach(delta), h, 1e-6);
    if (!r.active) break;
    f_min = std::min(f_min, r.normal_force_n);
    last_delta = delta;
  }
  EXPECT_NEAR(f_min / pgr, -3.0, 1e-6);      // the pull-off force of the force law
  EXPECT_NEAR(last_delta, dc, 1.01 * step);  // snaps off at δ_c
  EXPECT_LT(delta, dc);
}

TEST(Evaluate, JkrCoulombLimitIsLammpsRule) {
  // |F_JKR + 2·3πγR*|: positive throughout the contact, so a cohesive contact has friction in
  // tension (LAMMPS; peer-findings.md item 1).
  const PairConstants pc = make_pair_constants(soil(), soil(), soil_soil());
  ContactHistory h;
  const ContactResult r0 = evaluate(HertzMindlinJKR{}, pc, approach(0.0), h, 1e-5);
  EXPECT_NEAR(r0.rolling_limit_n / (kPi * pc.gamma_j_m2 * kRStar_m), 6.0 - 8.0 / 3.0, 1e-9);
}

TEST(Evaluate, JkrInTensionDampsAndCapsWithTheContactRadius) {
  // At δ = 0 the contact is in tension (F = −8/3 π γ R*). Normal damping uses S_n = 2 E* a,
  // and a large tangential displacement is capped at μs |F_JKR + 6 π γ R*|.
  const PairConstants pc = make_pair_constants(soil(), soil(), soil_soil());
  const double pgr = kPi * pc.gamma_j_m2 * kRStar_m, v = 0.05, m_star = 1e-4;
  ContactHistory h0, h1;
  const ContactResult r0 = evaluate(HertzMindlinJKR{}, pc, approach(0.0), h0, 1e-6);
  const ContactResult r1 = evaluate(HertzMindlinJKR{}, pc, approach(0.0, v), h1, 1e-6);
  const double a = r0.contact_radius_m;
  EXPECT_NEAR(a, std::cbrt(4 * kPi * pc.gamma_j_m2 * kRStar_m * kRStar_m / pc.e_star_pa),
              1e-12 * a);
  const double c_n = -2 * std::sqrt(5.0 / 6.0) * pc.beta * std::sqrt(2 * pc.e_star_pa * a * m_star);
  EXPECT_NEAR(r0.normal_force_n - r1.normal_force_n, c_n * v, 1e-9 * c_n * v);
  ContactHistory h;
  h.touching = true;
  h.contact_radius_m = a;
  h.xi = Vec3(1e-3, 0, 0);
  const ContactResult r = evaluate(HertzMindlinJKR{}, pc, approach(0.0), h, 1e-6);
  EXPECT_LT(r.normal_force_n, 0);  // in tension ...
  EXPECT_NEAR(-r.force_on_i.x(), pc.mu_s * (6.0 - 8.0 / 3.0) * pgr,
              1e-9 * pgr);  // ... with friction
  EXPECT_NEAR(8 * pc.g_star_pa * a * h.xi.norm(), pc.mu_s * (6.0 - 8.0 / 3.0) * pgr, 1e-9 * pgr);
}

TEST(Evaluate, TangentialSpringThenCoulombCap) {
  const PairConstants pc = make_pair_constants(soil(), steel(), soil_steel());
  const double delta = 2e-5, dt = 1e-6;
  ContactHistory h;
  ContactGeometry g = approach(delta);
  const double a = std::sqrt(kRStar_m * delta);
  const double fn = 4.0 / 3.0 * pc.e_star_pa * a * delta;
  // a small tangential displacement: elastic, F_t = −8 G* a ξ (no velocity now)
  h.xi = Vec3(1e-7, 0, 0);
  ContactResult r = evaluate(HertzMindlin{}, pc, g, h, dt);
  EXPECT_NEAR(r.force_on_i.x(), -8 * pc.g_star_pa * a * 1e-7, 1e-9 * fn);
  // a large one: capped at μs F_n, ξ rescaled onto the limit
  h.xi = Vec3(0, 1e-3, 0);
  r = evaluate(HertzMindlin{}, pc, g, h, dt);
  EXPECT_NEAR(r.force_on_i.head<2>().norm(), pc.mu_s * fn, 1e-12 * fn);
  EXPECT_LT(r.force_on_i.y(), 0);
  EXPECT_NEAR(8 * pc.g_star_pa * a * h.xi.norm(), pc.mu_s * fn, 1e-12 * fn);
}

TEST(Evaluate, HistoryIsRotatedIntoTheTangentPlaneKeepingItsLength) {
  const PairConstants pc = make_pair_constants(soil(), steel(), soil_steel());
  ContactHistory h;
  h.xi = Vec3(1e-7, 0, 0);
  ContactGeometry g = approach(2e-5);
  const double tilt = 0.1;  // the contact normal turned by 0.1 rad about y
  g.n = Vec3(std::sin(tilt), 0, std::cos(tilt));
  evaluate(HertzMindlin{}, pc, g, h, 1e-6);
  EXPECT_NEAR(h.xi.dot(g.n), 0.0, 1e-20);
  EXPECT_NEAR(h.xi.norm(), 1e-7, 1e-19);
}

TEST(RollingTorque, OpposesTheSpinWithConstantMagnitude) {
  const Vec3 w(0, 3.0, 4.0);  // |ω| = 5
  const Vec3 t = rolling_torque(0.2, 10.0, 0.004, w);
  EXPECT_NEAR(t.norm(), 0.2 * 10.0 * 0.004, 1e-15);
  EXPECT_NEAR(t.normalized().dot(w.normalized()), -1.0, 1e-15);
  // the same magnitude at another speed (type A is constant)
  EXPECT_NEAR(rolling_torque(0.2, 10.0, 0.004, 1e-3 * w).norm(), t.norm(), 1e-15);
  EXPECT_EQ(rolling_torque(0.2, 10.0, 0.004, Vec3::Zero()), Vec3::Zero());
}

TEST(ModelVariant, JkrPairsGetTheJkrModel) {
  EXPECT_TRUE(std::holds_alternative<HertzMindlinJKR>(
      model_for(make_pair_constants(soil(), soil(), soil_soil()))));
  EXPECT_TRUE(std::holds_alternative<HertzMindlin>(
      model_for(make_pair_constants(soil(), steel(), soil_steel()))));
}

TEST(Damping, TangentialCoefficientFromTheNormalOneIsTheMindlinDamper) {
  // c_t = c_n sqrt(4 G*/E*) (one square root per contact) must equal the damper of the tangential
  // stiffness, 2 sqrt(5/6) (−β) sqrt(8 G* a m*), for unlike materials, and with EEPA's tangential
  // multiplier η (G* × η) too.
  PairProperties p{0.3, 0.5, 0.1, 0.0};
  PairProperties eepa = p;
  eepa.law = NormalLaw::eepa;
  eepa.eepa.tangential_multiplier = 0.4;
  for (const PairProperties& props : {p, eepa}) {
    for (const auto& [a, b] : {std::pair{soil(), soil()}, std::pair{soil(), steel()}}) {
      const PairConstants pc = make_pair_constants(a, b, props);
      const double contact_radius = 3e-4, m_star = 2e-5;
      const double direct = -2.0 * std::sqrt(5.0 / 6.0) * pc.beta *
                            std::sqrt(8.0 * pc.g_star_pa * contact_radius * m_star);
      const double c_t = ViscoelasticDamping{}.tangential_coefficient(pc, contact_radius, m_star);
      EXPECT_GT(direct, 0.0);
      EXPECT_NEAR(c_t, direct, 4e-16 * direct) << a.name << "-" << b.name;
    }
  }
}

}  // namespace
}  // namespace auger::dem
