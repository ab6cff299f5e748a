// EEPA contact law (dem/contact_eepa.hpp, dem/CONTACT_LAWS.md "EEPA") against its closed forms,
// through the engine's piece (evaluate with HertzMindlinEEPA), its config and its time step.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/error.hpp"
#include "dem/contact.hpp"
#include "dem/time_step.hpp"
#include "dem/verification_laws.hpp"

namespace auger::dem {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRadius_m = 0.004;  // the paper's soil spheres
constexpr double kRStar_m = kRadius_m / 2;

Material soil() { return {"soil", 1.0e6, 0.35, 1570}; }

PairProperties eepa_pair(double lambda_p, double f0, double gamma, double e = 1.0) {
  PairProperties p{e, 0.36, 0.0, 0.0};
  p.law = NormalLaw::eepa;
  p.eepa.plasticity_ratio = lambda_p;
  p.eepa.pulloff_force_n = f0;
  p.eepa.surface_energy_j_m2 = gamma;
  return p;
}

// Quasi-static normal force from evaluate() at overlap d (no velocity: no damping).
double force_at(const PairConstants& pc, ContactHistory& h, double d) {
  const ContactResult r =
      evaluate(HertzMindlinEEPA{}, pc, {Vec3::UnitZ(), d, kRStar_m, 1e-4, Vec3::Zero()}, h, 1e-6);
  return r.active ? r.normal_force_n : 0.0;
}

class Eepa : public ::testing::Test {
 protected:
  PairConstants pc = make_pair_constants(soil(), soil(), eepa_pair(0.6, -1e-4, 2.0));
  EepaLaw law = eepa_law(pc, kRStar_m);
  double dmax = 0.02 * kRStar_m;
};

TEST_F(Eepa, LoadingCurveIsF0PlusK1DeltaN) {
  // k1 of n = 3/2 is Hertz's (4/3) E* sqrt(R*)
  EXPECT_NEAR(law.k1, 4.0 / 3.0 * pc.e_star_pa * std::sqrt(kRStar_m), 1e-9 * law.k1);
  ContactHistory h;
  for (int i = 1; i <= 100; ++i) {
    const double d = dmax * i / 100.0;
    EXPECT_NEAR(force_at(pc, h, d), -1e-4 + law.k1 * std::pow(d, 1.5), 1e-12);
    EXPECT_DOUBLE_EQ(h.max_overlap_m, d);
  }
}

TEST_F(Eepa, UnloadingFollowsK2ToDeltaPAndReloadingRetracesIt) {
  ContactHistory h;
  for (int i = 1; i <= 100; ++i) force_at(pc, h, dmax * i / 100.0);
  const double k2 = law.k1 / (1 - 0.6);
  EXPECT_NEAR(k2, law.k2(), 1e-9 * k2);
  const double dp = eepa_plastic_overlap_m(dmax, 0.6, 1.5);
  EXPECT_NEAR(dp, std::pow(0.6, 2.0 / 3.0) * dmax, 1e-15);
  // at δp the unloading line gives back f0 exactly
  EXPECT_NEAR(eepa_force_n(law, dp, dmax), law.f0_n, 1e-12);
  std::vector<double> down, up;
  const EepaBranches b = eepa_branches(law, dmax);
  ASSERT_GT(b.delta_min_m, 0);
  for (int i = 99; i >= 1; --i) {
    const double d = dmax * i / 100.0;
    const double f = force_at(pc, h, d);
    down.push_back(f);
    if (d >= b.delta_min_m) {
      EXPECT_NEAR(f, law.f0_n + k2 * (std::pow(d, 1.5) - std::pow(dp, 1.5)), 1e-12) << d;
    }
    EXPECT_DOUBLE_EQ(h.max_overlap_m, dmax);  // δmax is kept while unloading
  }
  for (int i = 1; i <= 99; ++i) up.push_back(force_at(pc, h, dmax * i / 100.0));
  std::reverse(up.begin(), up.end());
  for (std::size_t k = 0; k < up.size(); ++k) EXPECT_DOUBLE_EQ(up[k], down[k]);
  // past δmax the loading curve takes over again and δmax grows
  EXPECT_NEAR(force_at(pc, h, 1.1 * dmax), law.f0_n + law.k1 * std::pow(1.1 * dmax, 1.5), 1e-12);
  EXPECT_DOUBLE_EQ(h.max_overlap_m, 1.1 * dmax);
}

TEST_F(Eepa, AdhesiveBranchRunsFromFminAtDeltaMinToF0AtContact) {
  const EepaBranches b = eepa_branches(law, dmax);
  const double fmin = law.f0_n - 1.5 * kPi * 2.0 * std::sqrt(kRStar_m * dmax);
  EXPECT_NEAR(b.f_min_n, fmin, 1e-15);
  ASSERT_GT(b.delta_min_m, 0);
  EXPECT_NEAR(eepa_force_n(law, b.delta_min_m, dmax), fmin, 1e-9 * std::abs(fmin));
  EXPECT_NEAR(eepa_force_n(law, 1e-12 * dmax, dmax), law.f0_n, 1e-9);
  // continuous across δ_min (unloading line above, adhesive branch below)
  const double eps = 1e-9 * b.delta_min_m;
  EXPECT_NEAR(eepa_force_n(law, b.delta_min_m + eps, dmax),
              eepa_force_n(law, b.delta_min_m - eps, dmax), 1e-9);
  // k_adh δ_min^χ = f0 − f_min
  EXPECT_NEAR(b.k_adh * std::pow(b.delta_min_m, 1.5), law.f0_n - fmin, 1e-12);
  EXPECT_DOUBLE_EQ(b.pulloff_n, fmin);
}

TEST_F(Eepa, DissipatedWorkOfALoadUnloadCycleEqualsItsClosedForm) {
  // Integrate F dδ through evaluate() (trapezoid, fine steps) and compare with the integrals.
  ContactHistory h;
  const int steps = 20000;
  double w_in = 0, w_out = 0, f_prev = force_at(pc, h, 1e-30);
  for (int i = 1; i <= steps; ++i) {
    const double f = force_at(pc, h, dmax * i / steps);
    w_in += 0.5 * (f + f_prev) * dmax / steps;
    f_prev = f;
  }
  for (int i = steps - 1; i >= 1; --i) {
    const double f = force_at(pc, h, dmax * i / steps);
    w_out += 0.5 * (f + f_prev) * dmax / steps;
    f_prev = f;
  }
  w_out += 0.5 * (law.f0_n + f_prev) * dmax / steps;  // the last interval to δ = 0 (F → f0)
  EXPECT_NEAR(w_in, eepa_loading_work_j(law, dmax), 1e-6 * eepa_loading_work_j(law, dmax));
  EXPECT_NEAR(w_out, eepa_unloading_work_j(law, dmax),
              1e-5 * std::abs(eepa_unloading_work_j(law, dmax)));
  // independent form without adhesion: W_diss = k1 δm^(n+1)/(n+1) − k2 [(δm^(n+1) − δp^(n+1))/(n+1)
  // − δp^n (δm − δp)]
  EepaLaw plain = law;
  plain.f0_n = 0;
  plain.gamma_j_m2 = 0;
  const double n = 1.5, k2 = plain.k2(), dp = eepa_plastic_overlap_m(dmax, 0.6, n);
  const double diss = plain.k1 * std::pow(dmax, n + 1) / (n + 1) -
                      k2 * ((std::pow(dmax, n + 1) - std::pow(dp, n + 1)) / (n + 1) -
                            std::pow(dp, n) * (dmax - dp));
  EXPECT_NEAR(eepa_loading_work_j(plain, dmax) - eepa_unloading_work_j(plain, dmax), diss,
              1e-9 * diss);
  EXPECT_GT(diss, 0.3 * eepa_loading_work_j(plain, dmax));  // λp = 0.6 keeps less than 70 %
}

TEST_F(Eepa, PullOffGrowsWithTheLargestOverlap) {
  double last = 0;
  for (double frac : {0.002, 0.005, 0.01, 0.02, 0.05}) {
    const double dm = frac * kRStar_m;
    ContactHistory h;
    for (int i = 1; i <= 200; ++i) force_at(pc, h, dm * i / 200.0);
    double most_tensile = 0;
    for (int i = 199; i >= 1; --i)
      most_tensile = std::min(most_tensile, force_at(pc, h, dm * i / 200.0));
    const EepaBranches b = eepa_branches(law, dm);
    EXPECT_NEAR(most_tensile, b.pulloff_n, 0.02 * std::abs(b.pulloff_n)) << frac;
    EXPECT_LT(most_tensile, last) << frac;  // more tensile than after a smaller δmax
    last = most_tensile;
  }
  // at large δmax the pull-off is the law's f_min = f0 − (3/2) π Δγ sqrt(R* δmax)
  EXPECT_DOUBLE_EQ(eepa_branches(law, 0.05 * kRStar_m).pulloff_n,
                   eepa_min_force_n(law, 0.05 * kRStar_m));
  // a small δmax without reaching f_min: the end of the unloading line, f0 − k2 δp^n
  const double small = 1e-7 * kRStar_m;
  const EepaBranches s = eepa_branches(law, small);
  EXPECT_EQ(s.delta_min_m, 0.0);
  EXPECT_NEAR(s.pulloff_n, law.f0_n - law.k2() * 0.6 * std::pow(small, 1.5), 1e-18);
}

TEST_F(Eepa, SignsStateAndBreak) {
  ContactHistory h;
  // separated: no force, nothing kept
  EXPECT_EQ(force_at(pc, h, -1e-6), 0.0);
  EXPECT_FALSE(h.touching);
  const ContactResult r = evaluate(HertzMindlinEEPA{}, pc,
                                   {Vec3::UnitZ(), dmax, kRStar_m, 1e-4, Vec3::Zero()}, h, 1e-6);
  EXPECT_TRUE(r.active);
  EXPECT_GT(r.normal_force_n, 0);  // repulsive on loading
  EXPECT_GT(r.force_on_i.z(), 0);  // pushes i along +n
  EXPECT_NEAR(r.contact_radius_m, std::sqrt(kRStar_m * dmax), 1e-15);
  // unloaded into tension, the friction/rolling limit stays positive: |F − 2 pull-off|
  const ContactResult t = evaluate(
      HertzMindlinEEPA{}, pc, {Vec3::UnitZ(), 0.3 * dmax, kRStar_m, 1e-4, Vec3::Zero()}, h, 1e-6);
  ASSERT_LT(t.normal_force_n, 0);
  EXPECT_NEAR(t.rolling_limit_n, t.normal_force_n - 2 * eepa_branches(law, dmax).pulloff_n, 1e-12);
  EXPECT_GT(t.rolling_limit_n, 0);
  // δ ≤ 0 breaks the contact and forgets δmax
  EXPECT_EQ(force_at(pc, h, 0.0), 0.0);
  EXPECT_FALSE(h.touching);
  EXPECT_EQ(h.max_overlap_m, 0.0);
  EXPECT_TRUE(h.xi.isZero());
  EXPECT_EQ(interaction_range_m(pc, kRStar_m), 0.0);  // the adhesive branch ends at δ = 0
  EXPECT_TRUE(std::holds_alternative<HertzMindlinEEPA>(model_for(pc)));
}

TEST(EepaLaw, WithoutPlasticityAndAdhesionItIsHertz) {
  const PairConstants e = make_pair_constants(soil(), soil(), eepa_pair(0.0, 0.0, 0.0));
  const PairConstants hz = make_pair_constants(soil(), soil(), {1.0, 0.36, 0.0, 0.0});
  ContactHistory he, hh;
  for (int i = 1; i <= 50; ++i) {
    const double d = 1e-6 * i;
    const ContactGeometry g{Vec3::UnitZ(), d, kRStar_m, 1e-4, Vec3(1e-3, 0, -1e-3)};
    const ContactResult a = evaluate(HertzMindlinEEPA{}, e, g, he, 1e-5);
    const ContactResult b = evaluate(HertzMindlin{}, hz, g, hh, 1e-5);
    EXPECT_NEAR(a.normal_force_n, b.normal_force_n, 1e-12 * std::abs(b.normal_force_n));
    EXPECT_NEAR((a.force_on_i - b.force_on_i).norm(), 0.0, 1e-12 * b.force_on_i.norm());
  }
}

TEST(EepaLaw, TangentialMultiplierAndLoadingModulusScaleTheSprings) {
  PairProperties p = eepa_pair(0.5, 0.0, 0.0);
  const PairConstants base = make_pair_constants(soil(), soil(), p);
  p.eepa.tangential_multiplier = 0.5;
  p.eepa.loading_modulus_pa = 3e6;
  const PairConstants c = make_pair_constants(soil(), soil(), p);
  EXPECT_DOUBLE_EQ(c.g_star_pa, 0.5 * base.g_star_pa);
  EXPECT_DOUBLE_EQ(c.e_star_pa, 3e6);
  EXPECT_DOUBLE_EQ(c.e_star_materials_pa, base.e_star_pa);
}

// ---------------------------------------------------------------- impacts
TEST(EepaImpact, RestitutionWithoutAdhesionIsTheClosedFormAtEverySpeed) {
  // f0 = Δγ = 0, e = 1 (no viscous damping): every length scales with δmax, so the
  // restitution is speed-independent: e² = [1 − λp^((n+1)/n) − (n+1) λp (1 − λp^(1/n))] / (1 − λp).
  for (double lp : {0.2, 0.5, 0.8}) {
    const double n = 1.5;
    const double e_closed = std::sqrt(
        (1 - std::pow(lp, (n + 1) / n) - (n + 1) * lp * (1 - std::pow(lp, 1 / n))) / (1 - lp));
    for (double v : {0.05, 0.5, 2.0}) {
      const NormalImpactResult r = simulate_normal_impact(soil(), soil(), eepa_pair(lp, 0.0, 0.0),
                                                          false, kRadius_m, v, 2000);
      ASSERT_GT(r.contact_time_s, 0);
      EXPECT_NEAR(r.restitution, e_closed, 0.01 * e_closed) << "λp " << lp << " v " << v;
    }
  }
}

TEST(EepaImpact, AdhesionLowersSlowImpactsRestitutionMostSoItRisesWithSpeed) {
  // The plastic loss alone is speed-independent (above). Adhesion adds a loss that is large
  // against a slow impact's energy: f0 pulls the pair deeper than its kinetic energy alone
  // would (KE = f0 δmax + k1 δmax^(n+1)/(n+1)), and the tensile end of the unloading line or the
  // adhesive branch gives back less. So the restitution rises with the impact speed towards the
  // adhesion-free value; a slow impact with strong adhesion is captured. Two spheres and a wall.
  const double lp = 0.5, n = 1.5;
  const double e_plain = std::sqrt(
      (1 - std::pow(lp, (n + 1) / n) - (n + 1) * lp * (1 - std::pow(lp, 1 / n))) / (1 - lp));
  for (bool wall : {false, true}) {
    const PairProperties p = eepa_pair(lp, -2e-4, 1.0);
    double last = 0;
    for (double v : {0.01, 0.1, 0.5, 2.0}) {
      const NormalImpactResult r =
          simulate_normal_impact(soil(), soil(), p, wall, kRadius_m, v, 2000);
      ASSERT_GT(r.contact_time_s, 0) << v;
      EXPECT_GT(r.restitution, last) << "wall " << wall << " v " << v;
      EXPECT_LT(r.restitution, e_plain) << "wall " << wall << " v " << v;
      last = r.restitution;
    }
    EXPECT_GT(last, 0.98 * e_plain) << "wall " << wall;  // fast: the plastic loss dominates
  }
  const NormalImpactResult stuck = simulate_normal_impact(soil(), soil(), eepa_pair(lp, -2e-3, 5.0),
                                                          false, kRadius_m, 0.01, 2000);
  EXPECT_LT(stuck.contact_time_s, 0) << "captured, restitution " << stuck.restitution;
}

// ---------------------------------------------------------------- time step
TEST(EepaTimeStep, TheRulesUseTheUnloadingModulus) {
  const PairConstants e = make_pair_constants(soil(), soil(), eepa_pair(0.75, 0.0, 0.0));
  EXPECT_DOUBLE_EQ(step_modulus_pa(e), e.e_star_pa / 0.25);
  const double m = 1570 * 4.0 / 3.0 * kPi * std::pow(kRadius_m, 3);
  EXPECT_DOUBLE_EQ(pair_contact_time_s(e, m / 2, kRStar_m, 1.0),
                   hertz_contact_time_s(m / 2, kRStar_m, 4 * e.e_star_pa, 1.0));
  EXPECT_NEAR(pair_rayleigh_step_s(e, 1e-4), 0.5e-4, 1e-18);  // sqrt(1 − λp) = 0.5
  // JKR and Hertz: exactly the plain rules
  const PairConstants j = make_pair_constants(soil(), soil(), {0.65, 0.36, 0.2, 5.85});
  EXPECT_EQ(pair_rayleigh_step_s(j, 1e-4), 1e-4);
  EXPECT_EQ(pair_contact_time_s(j, m / 2, kRStar_m, 1.0),
            hertz_contact_time_s(m / 2, kRStar_m, j.e_star_pa, 1.0));
  // The unloading contact time is shorter than the loading one: an impact resolved by 10 steps
  // of the Hertz time at k1 is resolved by (1 − λp)^(2/5) × 10 = 5.7 at k2.
  EXPECT_NEAR(pair_contact_time_s(e, m / 2, kRStar_m, 1.0) /
                  hertz_contact_time_s(m / 2, kRStar_m, e.e_star_pa, 1.0),
              std::pow(0.25, 0.4), 1e-12);
}

TEST(EepaTimeStep, AnImpactAtTheRuleStepIsStableAndResolved) {
  // At 10 steps of the rule's contact time the simulated restitution matches a fine step.
  const PairProperties p = eepa_pair(0.9, 0.0, 0.0);
  const NormalImpactResult coarse =
      simulate_normal_impact(soil(), soil(), p, false, kRadius_m, 1.0, 10);
  const NormalImpactResult fine =
      simulate_normal_impact(soil(), soil(), p, false, kRadius_m, 1.0, 2000);
  ASSERT_GT(coarse.contact_time_s, 0);
  EXPECT_NEAR(coarse.restitution, fine.restitution, 0.1 * fine.restitution);
}

// ---------------------------------------------------------------- config
Config with(const std::vector<std::string>& sets) { return Config::from_string("", "test", sets); }

TEST(EepaConfig, ModelEepaReadsTheEepaTable) {
  const Config c = with(
      {"pairs.soil_soil.model=\"eepa\"", "pairs.soil_soil.surface_energy_j_m2=0",
       "pairs.soil_soil.eepa.plasticity_ratio=0.7", "pairs.soil_soil.eepa.pulloff_force_n=-1e-3",
       "pairs.soil_soil.eepa.surface_energy_j_m2=20", "pairs.soil_soil.eepa.exponent=1.0",
       "pairs.soil_soil.eepa.adhesive_exponent=2.0",
       "pairs.soil_soil.eepa.tangential_multiplier=0.4"});
  const PairProperties p = read_pair(c, "soil_soil");
  EXPECT_EQ(p.law, NormalLaw::eepa);
  EXPECT_DOUBLE_EQ(p.eepa.plasticity_ratio, 0.7);
  EXPECT_DOUBLE_EQ(p.eepa.pulloff_force_n, -1e-3);
  EXPECT_DOUBLE_EQ(p.eepa.surface_energy_j_m2, 20);
  EXPECT_DOUBLE_EQ(p.eepa.exponent, 1.0);
  EXPECT_DOUBLE_EQ(p.eepa.adhesive_exponent, 2.0);
  EXPECT_DOUBLE_EQ(p.eepa.tangential_multiplier, 0.4);
  const PairConstants pc = make_pair_constants(soil(), soil(), p);
  EXPECT_TRUE(pc.eepa);
  EXPECT_FALSE(pc.jkr);
  // the default stays today's law
  EXPECT_EQ(read_pair(Config::defaults(), "soil_soil").law, NormalLaw::hertz_jkr);
  EXPECT_TRUE(make_pair_constants(soil(), soil(), read_pair(Config::defaults(), "soil_soil")).jkr);
}

TEST(EepaConfig, BadValuesNameTheKey) {
  const std::vector<std::string> eepa = {"pairs.soil_soil.model=\"eepa\"",
                                         "pairs.soil_soil.surface_energy_j_m2=0"};
  auto message = [&](std::vector<std::string> extra) -> std::string {
    std::vector<std::string> s = eepa;
    s.insert(s.end(), extra.begin(), extra.end());
    try {
      read_pair(with(s), "soil_soil");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message({"pairs.soil_soil.eepa.plasticity_ratio=1.0"})
                .find("pairs.soil_soil.eepa.plasticity_ratio"),
            std::string::npos);
  EXPECT_NE(message({"pairs.soil_soil.eepa.plasticity_ratio=-0.1"}).find("plasticity_ratio"),
            std::string::npos);
  EXPECT_NE(message({"pairs.soil_soil.eepa.pulloff_force_n=0.01"})
                .find("pairs.soil_soil.eepa.pulloff_force_n"),
            std::string::npos);
  EXPECT_NE(message({"pairs.soil_soil.eepa.exponent=3"}).find("pairs.soil_soil.eepa.exponent"),
            std::string::npos);
  EXPECT_NE(message({"pairs.soil_soil.eepa.adhesive_exponent=0.5"}).find("adhesive_exponent"),
            std::string::npos);
  EXPECT_NE(
      message({"pairs.soil_soil.eepa.surface_energy_j_m2=-1"}).find("eepa.surface_energy_j_m2"),
      std::string::npos);
  EXPECT_NE(message({"pairs.soil_soil.eepa.tangential_multiplier=0"}).find("tangential_multiplier"),
            std::string::npos);
  EXPECT_NE(message({"pairs.soil_soil.eepa.loading_modulus_pa=-5"}).find("loading_modulus_pa"),
            std::string::npos);
  // a JKR surface energy beside model = "eepa" is ambiguous: refused, naming the key
  EXPECT_NE(message({"pairs.soil_soil.surface_energy_j_m2=5.85"})
                .find("pairs.soil_soil.surface_energy_j_m2"),
            std::string::npos);
  EXPECT_THROW(read_pair(with({"pairs.soil_soil.model=\"dmt\""}), "soil_soil"), InputError);
  // programmatic pairs are checked too
  PairProperties bad = eepa_pair(1.0, 0.0, 0.0);
  EXPECT_THROW(make_pair_constants(soil(), soil(), bad), InputError);
  bad = eepa_pair(0.5, 0.0, 0.0);
  bad.surface_energy_j_m2 = 1.0;
  EXPECT_THROW(make_pair_constants(soil(), soil(), bad), InputError);
}

}  // namespace
}  // namespace auger::dem
