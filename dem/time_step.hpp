#pragma once
// Time-step rules (PHYSICS.md "Time step").
//
// The step must resolve the fastest elastic wave (Rayleigh step, over the smallest sphere) and
// each collision (Hertz contact time at the fastest expected impact speed). A step above
// 0.4 T_R is refused; fewer than 10 steps per contact draws a warning and fewer than 5 is
// refused. The seed paper's 0.25 T_R with 4 mm soil spheres gives T_R = 0.533 ms,
// Δt = 0.133 ms and about 7–10 steps per contact between 0.5 and 2 m/s: the warning.
#include <string>
#include <string_view>
#include <vector>

#include "dem/materials.hpp"

namespace auger::dem {

/// Rayleigh time step T_R = π R sqrt(ρ / G) / (0.1631 ν + 0.8766), s.
double rayleigh_step_s(double radius_m, double density_kg_m3, double shear_modulus_pa,
                       double poisson_ratio);

/// Duration of an elastic Hertz impact at normal speed v:
/// t_c = 2 I (15 m* / (16 E* sqrt(R*)))^(2/5) v^(-1/5) = 2.868 (m*² / (R* E*² v))^(1/5),
/// I = ∫₀¹ (1 − x^(5/2))^(-1/2) dx = Γ(2/5) Γ(1/2) / ((5/2) Γ(9/10)) (PHYSICS.md rounds the
/// constant to 2.87).
double hertz_contact_time_s(double m_star_kg, double r_star_m, double e_star_pa,
                            double impact_speed_m_s);
/// The constant 2 I (15/16)^(2/5) = 2.8683 of hertz_contact_time_s.
double hertz_contact_time_constant();

/// EEPA pairs (dem/CONTACT_LAWS.md, "EEPA", time step): the stiffest spring of the law is the
/// unloading/reloading line, k2 = k1 / (1 − λp), with k1 = (4/3) E_load sqrt(R*) the Hertz
/// loading stiffness for n = 3/2. So both time-step rules are applied with the modulus
/// E_load / (1 − λp): the contact time of a Hertz impact at speed v with that modulus (which
/// evaluates k2 at the overlap that impact reaches), and the Rayleigh step with G scaled by
/// (E_load / E*_materials) / (1 − λp). For Hertz and JKR pairs both equal the plain rules.
/// The modulus of the pair's stiffest normal spring: E* (Hertz, JKR) or E_load / (1 − λp).
double step_modulus_pa(const PairConstants& pc);
/// hertz_contact_time_s with step_modulus_pa(pc).
double pair_contact_time_s(const PairConstants& pc, double m_star_kg, double r_star_m,
                           double impact_speed_m_s);
/// The Rayleigh step `rayleigh_s` of the material scaled for the pair's stiffest spring:
/// rayleigh_s · sqrt(E*_materials / step_modulus_pa(pc)) (unchanged for Hertz and JKR).
double pair_rayleigh_step_s(const PairConstants& pc, double rayleigh_s);

/// Largest step fraction of T_R that is accepted, and the steps-per-contact thresholds.
inline constexpr double kMaxRayleighFraction = 0.4;
/// Upper end of dem.jkr_adhesion_steps (100 steps over |δ_c|: about 0.3 % T_R).
inline constexpr double kMaxJkrAdhesionSteps = 100.0;
inline constexpr double kWarnStepsPerContact = 10.0;
inline constexpr double kMinStepsPerContact = 5.0;

struct TimeStepCheck {
  double rayleigh_s = 0;         // T_R over the smallest sphere
  double dt_s = 0;               // the step checked
  double fraction = 0;           // dt / T_R
  double contact_time_s = 0;     // shortest Hertz contact time at the fastest impact speed
  double steps_per_contact = 0;  // contact_time / dt
  std::string warning;           // non-empty when 5 ≤ steps per contact < 10
};

/// Check `dt_s` against the Rayleigh step and the contact time. `what` names the setting in
/// messages (e.g. "dem.time_step_fraction"). InputError (naming both numbers) when
/// dt > 0.4 T_R or fewer than 5 steps resolve a contact; a warning string below 10.
TimeStepCheck check_time_step(double dt_s, double rayleigh_s, double contact_time_s,
                              std::string_view what = "time step");

// ------------------------------------------------------------------ JKR adhesion limit
// A JKR contact holds in tension over the adhesive range from δ = 0 down to δ_c < 0, where
// its force jumps to zero. The energy a contact gives back when it breaks or snaps on sets the
// speeds of a cohesive packing: a pair bound at zero load escapes from the well with
// v_esc = sqrt(2 W / m*), W the work to pull it apart to δ_c. At the seed paper's 25 % T_R
// such a pair crosses |δ_c| in 1.4–1.5 steps (for every soil of this project: the number scales as
// (γ / (E* R*))^(-1/6)), and the cone index of the JKR soils reads 12–17 % below its converged
// value (dem/VALIDATION.md "Time step of the JKR soils"). The adhesion limit asks for
// `steps` steps over |δ_c| at v_esc: Δt ≤ |δ_c| / (steps · v_esc) (dem.jkr_adhesion_steps).

/// W = −∫ F dδ from the zero-load contact (a0³ = 9 π γ R*² / E*) to the break δ_c of the pair's
/// jkr_break rule, along the stable branch, J (> 0). With c = sqrt(π γ / E*) the integrand in a
/// has the antiderivative (8 E*/(15 R*²)) a⁵ − (8 c E*/(3 R*)) a^(7/2) + 2 c² E* a².
double jkr_separation_work_j(const PairConstants& pc, double r_star_m);
/// |δ_c| / (steps · sqrt(2 W / m*)), s; +inf for a pair without JKR or steps ≤ 0.
double jkr_adhesion_step_s(const PairConstants& pc, double m_star_kg, double r_star_m,
                           double steps);

// ------------------------------------------------------------------ the one step rule
/// One kind of contact the step must resolve: the pair, the effective mass and radius of its
/// smallest contact, and the fastest normal impact speed expected for it (Hertz contact time).
struct StepContact {
  PairConstants pc;
  double m_star_kg = 0, r_star_m = 0, impact_speed_m_s = 0;
};

/// What a scenario's step is made of (step_rule fills it from the settings).
struct StepRule {
  double rayleigh_s = 0;          // T_R of the smallest sphere (pair_rayleigh_step_s for EEPA)
  double given_s = 0;             // the scenario's explicit step (> 0), else the rule below
  std::string given_key;          // its key ("drill.time_step_s"); "" when the scenario has none
  double fraction = 0.25;         // dem.time_step_fraction of T_R
  double jkr_adhesion_steps = 0;  // dem.jkr_adhesion_steps (0: no JKR limit)
  std::vector<StepContact> contacts;
};

struct ChosenStep {
  double dt_s = 0;
  /// What set Δt: the explicit key, "dem.time_step_fraction" or "dem.jkr_adhesion_steps".
  std::string constraint;
  double jkr_limit_s = 0;  // the smallest JKR adhesion limit of the contacts (+inf: none)
  TimeStepCheck check;     // against the shortest Hertz contact time of the contacts
  /// Non-empty when an explicit step is above the JKR adhesion limit (the cohesive response is
  /// then not converged in Δt), or the check's warning.
  std::vector<std::string> warnings;
};

/// Δt = given_s, else min(fraction · T_R, JKR adhesion limit); then check_time_step against
/// T_R and the shortest contact time. InputError as check_time_step (naming the key that set Δt).
ChosenStep choose_time_step(const StepRule& rule);

/// The step rule's settings of [dem] (read with the rest of [dem] by read_dem,
/// dem/run_settings.hpp).
struct StepSettings {
  double fraction = 0.25;         // dem.time_step_fraction of T_R
  double jkr_adhesion_steps = 0;  // dem.jkr_adhesion_steps (0: no JKR limit)
};

/// StepRule with rayleigh_s, the scenario's explicit step `given_s` under `given_key` (ignored
/// when given_key is empty) and the fraction and JKR limit of `settings`; contacts left to the
/// caller.
StepRule step_rule(const StepSettings& settings, double rayleigh_s, double given_s = 0,
                   std::string_view given_key = {});

}  // namespace auger::dem
