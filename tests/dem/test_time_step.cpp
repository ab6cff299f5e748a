// The one time-step rule (dem/time_step.hpp choose_time_step) and its JKR adhesion limit.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "core/config.hpp"
#include "core/error.hpp"
#include "dem/contact_jkr.hpp"
#include "dem/particles.hpp"
#include "dem/scenario_cone.hpp"
#include "dem/scenario_drill.hpp"
#include "dem/soil.hpp"
#include "dem/time_step.hpp"

namespace auger::dem {
namespace {

// The seed paper's soil (Table 2, Table 10) and a soil sphere of the cone calibration (2.5 mm).
Material paper_soil() { return {"soil", 1.0e6, 0.35, 1570.0}; }
PairProperties paper_pair(double gamma = 5.85, JkrBreak b = JkrBreak::edem) {
  PairProperties p;
  p.restitution = 0.65;
  p.static_friction = 0.36;
  p.surface_energy_j_m2 = gamma;
  p.jkr_break = b;
  return p;
}

TEST(JkrAdhesionStep, SeparationWorkIsTheIntegralOfTheForceAlongTheStableBranch) {
  for (JkrBreak b : {JkrBreak::edem, JkrBreak::lammps}) {
    const PairConstants pc = make_pair_constants(paper_soil(), paper_soil(), paper_pair(5.85, b));
    const double rs = 0.00125, g = pc.gamma_j_m2, e = pc.e_star_pa;
    // trapezoid over a from the zero-load radius down to the break radius on the stable branch
    const double a0 = std::cbrt(9.0 * std::numbers::pi * g * rs * rs / e);
    const double dc = std::cbrt(pc.jkr_break_cube * rs);
    const double ab = jkr_contact_radius(dc, g, e, rs, 0.0);
    ASSERT_LT(ab, a0);
    constexpr int kN = 200000;
    double w = 0;
    for (int i = 0; i < kN; ++i) {
      const double a1 = ab + (a0 - ab) * i / kN, a2 = ab + (a0 - ab) * (i + 1) / kN;
      w -= 0.5 * (jkr_force(a1, g, e, rs) + jkr_force(a2, g, e, rs)) *
           (jkr_overlap(a2, g, e, rs) - jkr_overlap(a1, g, e, rs));
    }
    EXPECT_GT(w, 0);
    EXPECT_NEAR(jkr_separation_work_j(pc, rs) / w, 1.0, 1e-6) << static_cast<int>(b);
  }
  // LAMMPS's break comes earlier (about half the separation): less work.
  const PairConstants edem = make_pair_constants(paper_soil(), paper_soil(), paper_pair());
  const PairConstants lammps =
      make_pair_constants(paper_soil(), paper_soil(), paper_pair(5.85, JkrBreak::lammps));
  EXPECT_LT(jkr_separation_work_j(lammps, 0.00125), jkr_separation_work_j(edem, 0.00125));
  // Hertz pairs have no adhesion work and no limit.
  const PairConstants hertz = make_pair_constants(paper_soil(), paper_soil(), paper_pair(0.0));
  EXPECT_EQ(jkr_separation_work_j(hertz, 0.00125), 0.0);
  EXPECT_TRUE(std::isinf(jkr_adhesion_step_s(hertz, 1e-4, 0.00125, 3.0)));
}

TEST(JkrAdhesionStep, StepsAcrossTheAdhesiveRangeAtTheEscapeSpeed) {
  const PairConstants pc = make_pair_constants(paper_soil(), paper_soil(), paper_pair());
  const double r = 0.0025, m = sphere_mass_kg(r, 1570.0);
  const double t_r = rayleigh_step_s(r, 1570.0, 1.0e6, 0.35);
  const double lim = jkr_adhesion_step_s(pc, 0.5 * m, 0.5 * r, 3.0);
  // Definition: |δ_c| / (N sqrt(2 W / m*)).
  const double dc = std::abs(std::cbrt(pc.jkr_break_cube * 0.5 * r));
  const double v_esc = std::sqrt(2.0 * jkr_separation_work_j(pc, 0.5 * r) / (0.5 * m));
  EXPECT_NEAR(lim, dc / (3.0 * v_esc), 1e-15);
  EXPECT_NEAR(dc * 1e6, 66.8, 0.1);  // the paper soil's δ_c at R* = 1.25 mm
  EXPECT_NEAR(v_esc, 0.526, 0.001);  // m/s
  // At the seed paper's 25 % T_R such a contact crosses |δ_c| in 1.52 steps; N = 3 asks for 12.7 %
  // T_R.
  EXPECT_NEAR(dc / (v_esc * 0.25 * t_r), 1.523, 0.002);
  EXPECT_NEAR(lim / t_r, 0.1269, 0.0005);
  // Halving N doubles the step; the step fraction scales as (γ / (E* R*))^(-1/6): 64 γ halves it.
  EXPECT_NEAR(jkr_adhesion_step_s(pc, 0.5 * m, 0.5 * r, 1.5) / lim, 2.0, 1e-12);
  const PairConstants strong =
      make_pair_constants(paper_soil(), paper_soil(), paper_pair(64 * 5.85));
  EXPECT_NEAR(lim / jkr_adhesion_step_s(strong, 0.5 * m, 0.5 * r, 3.0), 2.0, 1e-9);
}

StepRule rule_for(double gamma, double adhesion_steps) {
  const double r = 0.0025, m = sphere_mass_kg(r, 1570.0);
  StepRule rule;
  rule.rayleigh_s = rayleigh_step_s(r, 1570.0, 1.0e6, 0.35);
  rule.fraction = 0.25;
  rule.jkr_adhesion_steps = adhesion_steps;
  rule.contacts.push_back(
      {make_pair_constants(paper_soil(), paper_soil(), paper_pair(gamma)), 0.5 * m, 0.5 * r, 0.5});
  return rule;
}

TEST(ChooseTimeStep, TheJkrLimitCapsTheRayleighFraction) {
  const StepRule hertz = rule_for(0.0, 3.0);
  const ChosenStep h = choose_time_step(hertz);
  EXPECT_EQ(h.dt_s, 0.25 * hertz.rayleigh_s);
  EXPECT_EQ(h.constraint, "dem.time_step_fraction");
  EXPECT_TRUE(std::isinf(h.jkr_limit_s));

  const StepRule jkr = rule_for(5.85, 3.0);
  const ChosenStep j = choose_time_step(jkr);
  EXPECT_EQ(j.constraint, "dem.jkr_adhesion_steps");
  EXPECT_EQ(j.dt_s, j.jkr_limit_s);
  EXPECT_NEAR(j.check.fraction, 0.1269, 0.0005);
  EXPECT_GT(j.check.steps_per_contact, 10);  // the finer step also resolves the Hertz contact

  // N = 0 switches the limit off: the seed paper's 25 % T_R.
  const ChosenStep off = choose_time_step(rule_for(5.85, 0.0));
  EXPECT_EQ(off.dt_s, 0.25 * jkr.rayleigh_s);
  EXPECT_EQ(off.constraint, "dem.time_step_fraction");
  // A smaller fraction than the limit wins.
  StepRule fine = rule_for(5.85, 3.0);
  fine.fraction = 0.05;
  EXPECT_EQ(choose_time_step(fine).constraint, "dem.time_step_fraction");
}

TEST(ChooseTimeStep, AnExplicitStepIsKeptAndWarnedAboveTheJkrLimit) {
  StepRule rule = rule_for(5.85, 3.0);
  rule.given_key = "cone.time_step_s";
  rule.given_s = 0.2 * rule.rayleigh_s;
  const ChosenStep c = choose_time_step(rule);
  EXPECT_EQ(c.dt_s, rule.given_s);
  EXPECT_EQ(c.constraint, "cone.time_step_s");
  ASSERT_FALSE(c.warnings.empty());
  EXPECT_NE(c.warnings.front().find("cone.time_step_s"), std::string::npos) << c.warnings.front();
  EXPECT_NE(c.warnings.front().find("dem.jkr_adhesion_steps"), std::string::npos)
      << c.warnings.front();
  // below the limit: no JKR warning
  rule.given_s = 0.5 * c.jkr_limit_s;
  for (const std::string& w : choose_time_step(rule).warnings)
    EXPECT_EQ(w.find("JKR"), std::string::npos) << w;
  // above 0.4 T_R: refused naming the key
  rule.given_s = 0.45 * rule.rayleigh_s;
  try {
    choose_time_step(rule);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cone.time_step_s"), std::string::npos) << e.what();
  }
}

TEST(ChooseTimeStep, ConeAndDrillUseTheRuleWithTheSoilsPairs) {
  // The built-in soil is the paper's JKR soil: its step is the adhesion limit, not 25 % T_R.
  const Config cfg = Config::defaults();
  const SoilSpec soil = read_soil(cfg);
  const double t_r = soil_rayleigh_step_s(soil);
  const ChosenStep cone = cone_time_step(read_cone(cfg));
  EXPECT_EQ(cone.constraint, "dem.jkr_adhesion_steps");
  EXPECT_LT(cone.dt_s, 0.25 * t_r);
  EXPECT_GT(cone.dt_s, 0.08 * t_r);
  const ChosenStep drill = drill_time_step(read_drill(cfg));
  EXPECT_EQ(drill.dt_s, cone.dt_s);  // same soil, same smallest contact
  // Without cohesion both are the plain fraction.
  const Config loose = Config::load(std::nullopt, {"pairs.soil_soil.surface_energy_j_m2=0"});
  EXPECT_EQ(cone_time_step(read_cone(loose)).constraint, "dem.time_step_fraction");
  EXPECT_EQ(cone_time_step(read_cone(loose)).dt_s, 0.25 * soil_rayleigh_step_s(read_soil(loose)));
  // The limit off by key.
  const Config off = Config::load(std::nullopt, {"dem.jkr_adhesion_steps=0"});
  EXPECT_EQ(drill_time_step(read_drill(off)).constraint, "dem.time_step_fraction");
}

}  // namespace
}  // namespace auger::dem
