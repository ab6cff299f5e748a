#pragma once
// JKR closed forms and the contact-radius solver (PHYSICS.md "Hertz–Mindlin with JKR cohesion").
//
// With γ the surface energy, E* and R* the effective modulus and radius:
//   F(a) = −4 sqrt(π γ E*) a^(3/2) + (4 E* / (3 R*)) a³            (repulsive > 0)
//   δ(a) = a² / R* − 2 sqrt(π γ a / E*)
// δ(a) has its minimum (the turning point) at a_t³ = π γ R*² / (4 E*); the stable branch is
// a > a_t. The contact breaks at δ_c = δ(a_c) with a_c³ = (9 π γ R*² / (2 E*)) (3/4 − 1/sqrt 2),
// which is less negative than δ(a_t), so the stable branch has a root for every δ ≥ δ_c.
// That is EDEM's rule (F(a_c) = −(3/2) π γ R*, δ_c within 0.4 % of the turning point, the end of
// the stable branch under fixed grips). LAMMPS's pair granular jkr (2022) ends the contact
// earlier, at a³ = 9 π γ R*² / (4 E*), where the force is the pull-off force −3 π γ R* of a
// load-controlled test: `pairs.<name>.jkr_break` chooses (dem/CONTACT_LAWS.md "JKR break").
#include <algorithm>
#include <cmath>
#include <numbers>

namespace auger::dem {

/// F(a), N (> 0 repulsive).
inline double jkr_force(double a, double gamma, double e_star, double r_star) {
  return -4.0 * std::sqrt(std::numbers::pi * gamma * e_star) * a * std::sqrt(a) +
         4.0 * e_star / (3.0 * r_star) * a * a * a;
}

/// δ(a), m (> 0 overlapping).
inline double jkr_overlap(double a, double gamma, double e_star, double r_star) {
  return a * a / r_star - 2.0 * std::sqrt(std::numbers::pi * gamma * a / e_star);
}

/// a_c = [ (9 π γ R*² / (2 E*)) (3/4 − 1/sqrt 2) ]^(1/3): where F(a_c) = −(3/2) π γ R*.
inline double jkr_critical_contact_radius(double gamma, double e_star, double r_star) {
  return std::cbrt(9.0 * std::numbers::pi * gamma * r_star * r_star / (2.0 * e_star) *
                   (0.75 - 1.0 / std::numbers::sqrt2));
}

/// δ_c = δ(a_c) < 0: the separation (beyond touching) at which a JKR contact breaks.
inline double jkr_critical_overlap(double gamma, double e_star, double r_star) {
  return jkr_overlap(jkr_critical_contact_radius(gamma, e_star, r_star), gamma, e_star, r_star);
}

/// Turning point of δ(a): a_t³ = π γ R*² / (4 E*); the stable branch is a > a_t.
inline double jkr_turning_contact_radius(double gamma, double e_star, double r_star) {
  return std::cbrt(std::numbers::pi * gamma * r_star * r_star / (4.0 * e_star));
}

/// The pieces of jkr_contact_radius_from_c, also used by the contact lanes (dem/pair_lanes.cpp),
/// which must do the same operations. In s = sqrt(a): right of the turning point, h'(s) > 0 ...
[[gnu::always_inline]] inline bool jkr_right_of_turning(double s, double c, double r_star) {
  return 4.0 * s * s * s > 2.0 * c * r_star;
}
/// ... the start above the root, s_hi = max((4 c R*)^(1/3), (2 R* δ)^(1/4)) ...
inline double jkr_newton_upper_start(double overlap, double c, double r_star) {
  return std::max(std::cbrt(4.0 * c * r_star),
                  std::sqrt(std::sqrt(2.0 * r_star * std::max(overlap, 0.0))));
}
/// ... and one Newton step of h(s) = s⁴/R* − 2 c s − δ (inv_r = 1/R*).
[[gnu::always_inline]] inline double jkr_newton_step(double s, double overlap, double c,
                                                     double inv_r) {
  const double s3 = s * s * s;
  const double h = s3 * s * inv_r - 2.0 * c * s - overlap;
  const double dh = 4.0 * s3 * inv_r - 2.0 * c;
  return s - h / dh;
}

/// The contact radius a(δ) on the stable branch, relative accuracy better than 1e-10.
///
/// Solved in s = sqrt(a), where δ(a) = δ becomes the quartic h(s) = s⁴/R* − 2 c s − δ = 0 with
/// c = sqrt(π γ / E*). h is convex for s > 0, so Newton started at or above the root descends
/// monotonically onto it; a start below the root but right of the turning point
/// (h'(s) = 4 s³/R* − 2 c > 0) overshoots above it in one step and then descends. Any other
/// start is replaced by an upper bound, s_hi = max((4 c R*)^(1/3), (2 R* δ)^(1/4)), where
/// h(s_hi) ≥ 0. From the previous step's radius (`a_guess`) this takes two or three iterations.
/// Newton is quadratic: once a step is below 1e-8 s, the error left after it is ~1e-15 s.
/// For δ below the turning point (no root: the caller should have broken the contact at δ_c)
/// it returns a_t.
inline double jkr_contact_radius_from_c(double overlap, double c, double r_star, double a_guess) {
  double s = a_guess > 0 ? std::sqrt(a_guess) : 0.0;
  if (!jkr_right_of_turning(s, c, r_star)) s = jkr_newton_upper_start(overlap, c, r_star);
  constexpr double kRelStepTolerance = 1e-8;
  constexpr int kMaxNewtonIterations = 60;
  // One division per iteration (the Newton step); 1/R* once.
  const double inv_r = 1.0 / r_star;
  for (int it = 0; it < kMaxNewtonIterations; ++it) {
    double s_new = jkr_newton_step(s, overlap, c, inv_r);
    if (!jkr_right_of_turning(s_new, c, r_star)) {
      // Left of the turning point: only when there is no root (δ < δ(a_t)) or by round-off.
      const double s_turn = std::cbrt(0.5 * c * r_star);
      const double h_turn = s_turn * s_turn * s_turn * s_turn * inv_r - 2.0 * c * s_turn - overlap;
      if (h_turn >= 0) return s_turn * s_turn;
      s_new = 0.5 * (s + s_turn);
    }
    const double step = std::abs(s_new - s);
    s = s_new;
    if (step <= kRelStepTolerance * s) break;
  }
  return s * s;
}

/// a(δ) on the stable branch (see jkr_contact_radius_from_c), started from `a_guess`
/// (0: no guess).
inline double jkr_contact_radius(double overlap, double gamma, double e_star, double r_star,
                                 double a_guess) {
  return jkr_contact_radius_from_c(overlap, std::sqrt(std::numbers::pi * gamma / e_star), r_star,
                                   a_guess);
}

/// u of the break radius a_c³ = u π γ R*² / E*: EDEM's a_c (the default) ...
inline constexpr double kJkrBreakEdemU = 4.5 * (0.75 - 1.0 / std::numbers::sqrt2);
/// ... and LAMMPS's (a_c = a0 / 4^(1/3), where F = −3 π γ R*).
inline constexpr double kJkrBreakLammpsU = 2.25;

/// δ_c = k R*^(1/3) with k = (π γ / E*)^(2/3) (u^(2/3) − 2 u^(1/6)) (from a_c³ = u π γ R*² / E*;
/// u = kJkrBreakEdemU unless given); k < 0. Lets the hot loop test δ < δ_c as δ³ < k³ R* without
/// a cube root.
inline double jkr_break_coefficient(double gamma, double e_star, double u = kJkrBreakEdemU) {
  return std::cbrt(std::pow(std::numbers::pi * gamma / e_star, 2)) *
         (std::cbrt(u * u) - 2.0 * std::pow(u, 1.0 / 6.0));
}

}  // namespace auger::dem
