// Time-step rules (PHYSICS.md "Time step").
#include "dem/time_step.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.hpp"
#include "dem/contact_jkr.hpp"

namespace auger::dem {

double rayleigh_step_s(double radius_m, double density_kg_m3, double shear_modulus_pa,
                       double poisson_ratio) {
  // Rayleigh-wave speed fit v_R ≈ (0.1631 ν + 0.8766) sqrt(G/ρ); T_R = π R / v_R.
  return std::numbers::pi * radius_m * std::sqrt(density_kg_m3 / shear_modulus_pa) /
         (0.1631 * poisson_ratio + 0.8766);
}

double hertz_contact_time_constant() {
  // Half period of m* δ'' = −(4/3) E* sqrt(R*) δ^(3/2): t_c = 2 I δ_max / v with
  // δ_max = (15 m* v² / (16 E* sqrt(R*)))^(2/5).
  const double integral = std::tgamma(0.4) * std::tgamma(0.5) / (2.5 * std::tgamma(0.9));
  return 2.0 * integral * std::pow(15.0 / 16.0, 0.4);
}

double hertz_contact_time_s(double m_star_kg, double r_star_m, double e_star_pa,
                            double impact_speed_m_s) {
  return hertz_contact_time_constant() *
         std::pow(m_star_kg * m_star_kg / (r_star_m * e_star_pa * e_star_pa * impact_speed_m_s),
                  0.2);
}

double step_modulus_pa(const PairConstants& pc) {
  return pc.eepa ? pc.e_star_pa / (1.0 - pc.eepa_lambda_p) : pc.e_star_pa;
}

double pair_contact_time_s(const PairConstants& pc, double m_star_kg, double r_star_m,
                           double impact_speed_m_s) {
  return hertz_contact_time_s(m_star_kg, r_star_m, step_modulus_pa(pc), impact_speed_m_s);
}

double pair_rayleigh_step_s(const PairConstants& pc, double rayleigh_s) {
  if (!pc.eepa) return rayleigh_s;
  return rayleigh_s * std::sqrt(pc.e_star_materials_pa / step_modulus_pa(pc));
}

TimeStepCheck check_time_step(double dt_s, double rayleigh_s, double contact_time_s,
                              std::string_view what) {
  TimeStepCheck c;
  c.rayleigh_s = rayleigh_s;
  c.dt_s = dt_s;
  c.fraction = dt_s / rayleigh_s;
  c.contact_time_s = contact_time_s;
  c.steps_per_contact = contact_time_s / dt_s;
  if (!(dt_s > 0) || !std::isfinite(dt_s)) {
    throw InputError(
        fmt::format("{}: time step {:.4g} s: expected a positive time step", what, dt_s));
  }
  if (c.fraction > kMaxRayleighFraction) {
    throw InputError(
        fmt::format("{}: time step {:.4g} s is {:.3f} of the Rayleigh step {:.4g} s: expected at "
                    "most {} T_R = {:.4g} s",
                    what, dt_s, c.fraction, rayleigh_s, kMaxRayleighFraction,
                    kMaxRayleighFraction * rayleigh_s));
  }
  if (c.steps_per_contact < kMinStepsPerContact) {
    throw InputError(fmt::format(
        "{}: time step {:.4g} s resolves the Hertz contact time {:.4g} s with only {:.1f} steps: "
        "expected at least {} (a step of at most {:.4g} s)",
        what, dt_s, contact_time_s, c.steps_per_contact, kMinStepsPerContact,
        contact_time_s / kMinStepsPerContact));
  }
  if (c.steps_per_contact < kWarnStepsPerContact) {
    c.warning = fmt::format(
        "time step {:.4g} s ({:.3f} T_R) resolves the fastest Hertz contact ({:.4g} s) with only "
        "{:.1f} steps; {} or more are advised (a step of at most {:.4g} s)",
        dt_s, c.fraction, contact_time_s, c.steps_per_contact, kWarnStepsPerContact,
        contact_time_s / kWarnStepsPerContact);
  }
  return c;
}

double jkr_separation_work_j(const PairConstants& pc, double r_star_m) {
  if (!pc.jkr) return 0.0;
  const double e = pc.e_star_pa, c = pc.jkr_c, r = r_star_m;
  const auto antiderivative = [&](double a) {
    return 8.0 * e / (15.0 * r * r) * std::pow(a, 5) -
           8.0 * c * e / (3.0 * r) * a * a * a * std::sqrt(a) + 2.0 * c * c * e * a * a;
  };
  const double a0 = std::cbrt(9.0 * c * c * r * r);
  const double dc = std::cbrt(pc.jkr_break_cube * r);  // δ_c < 0
  const double a_break = jkr_contact_radius_from_c(dc, c, r, 0.0);
  // ∫ F dδ from δ_c to δ0 is negative (tension all the way): W is its opposite.
  return antiderivative(a_break) - antiderivative(a0);
}

double jkr_adhesion_step_s(const PairConstants& pc, double m_star_kg, double r_star_m,
                           double steps) {
  if (!pc.jkr || !(steps > 0)) return std::numeric_limits<double>::infinity();
  const double w = jkr_separation_work_j(pc, r_star_m);
  const double v_esc = std::sqrt(2.0 * w / m_star_kg);
  return std::abs(std::cbrt(pc.jkr_break_cube * r_star_m)) / (steps * v_esc);
}

ChosenStep choose_time_step(const StepRule& rule) {
  ChosenStep out;
  out.jkr_limit_s = std::numeric_limits<double>::infinity();
  double tc = std::numeric_limits<double>::infinity();
  for (const StepContact& k : rule.contacts) {
    out.jkr_limit_s = std::min(out.jkr_limit_s, jkr_adhesion_step_s(k.pc, k.m_star_kg, k.r_star_m,
                                                                    rule.jkr_adhesion_steps));
    tc = std::min(tc, pair_contact_time_s(k.pc, k.m_star_kg, k.r_star_m, k.impact_speed_m_s));
  }
  if (rule.given_s > 0) {
    out.dt_s = rule.given_s;
    out.constraint = rule.given_key;
  } else {
    out.dt_s = rule.fraction * rule.rayleigh_s;
    out.constraint = "dem.time_step_fraction";
    if (out.jkr_limit_s < out.dt_s) {
      out.dt_s = out.jkr_limit_s;
      out.constraint = "dem.jkr_adhesion_steps";
    }
  }
  out.check = check_time_step(out.dt_s, rule.rayleigh_s, tc, out.constraint);
  if (rule.given_s > 0 && rule.given_s > out.jkr_limit_s * (1 + 1e-12)) {
    out.warnings.push_back(fmt::format(
        "{} = {:.4g} s is above the JKR adhesion limit {:.4g} s (dem.jkr_adhesion_steps = {}): a "
        "cohesive "
        "contact crosses its adhesive range in {:.1f} steps and the cohesive loads move with Δt",
        rule.given_key, rule.given_s, out.jkr_limit_s, rule.jkr_adhesion_steps,
        rule.jkr_adhesion_steps * out.jkr_limit_s / rule.given_s));
  }
  if (!out.check.warning.empty()) out.warnings.push_back(out.check.warning);
  return out;
}

StepRule step_rule(const StepSettings& settings, double rayleigh_s, double given_s,
                   std::string_view given_key) {
  StepRule r;
  r.rayleigh_s = rayleigh_s;
  r.given_key = std::string(given_key);
  if (!given_key.empty()) r.given_s = given_s;
  r.fraction = settings.fraction;
  r.jkr_adhesion_steps = settings.jkr_adhesion_steps;
  return r;
}

}  // namespace auger::dem
