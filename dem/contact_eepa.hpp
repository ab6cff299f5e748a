#pragma once
// Edinburgh Elasto-Plastic Adhesion (EEPA) closed forms: Thakur, Morrissey, Sun, Chen & Ooi
// (2014), Granular Matter 16:383–400; Morrissey (2013), PhD thesis, University of Edinburgh.
// Decisions and the source of each formula: dem/CONTACT_LAWS.md, "EEPA".
//
// Normal force (> 0 repulsive) at overlap δ > 0 of a contact whose largest overlap so far is
// δmax ≥ δ:
//   loading           F = f0 + k1 δ^n                       (δ = δmax: the virgin curve)
//   unloading/reload  F = f0 + k2 (δ^n − δp^n)               (δ_min ≤ δ < δmax)
//   adhesive          F = f0 − k_adh δ^χ                     (0 < δ < δ_min)
// with k2 = k1 / (1 − λp) (λp = 1 − k1/k2, the plasticity ratio), the plastic overlap
// δp^n = λp δmax^n (the unloading line meets the loading curve at δmax), the most tensile force
// f_min = f0 − (3/2) π Δγ a(δmax), a(δ) = sqrt(R* δ) (JKR's pull-off on the patch the contact
// was flattened to), δ_min where the unloading line reaches f_min,
//   δ_min^n = δp^n − (f0 − f_min) / k2        (no adhesive branch when this is ≤ 0)
// and k_adh = (f0 − f_min) / δ_min^χ, so the adhesive branch starts at (δ_min, f_min) and
// ends at (0, f0). The contact breaks at δ = 0. Equivalently F = min(loading, max(unloading,
// adhesive)), which is how eepa_force evaluates it.
#include <algorithm>
#include <cmath>
#include <numbers>

namespace auger::dem {

/// The constants of one EEPA contact (k1 depends on R*, see eepa_loading_stiffness).
struct EepaLaw {
  double n = 1.5;         // loading/unloading exponent
  double chi = 1.5;       // adhesive branch exponent χ
  double f0_n = 0;        // constant pull-off force f0 ≤ 0, N
  double gamma_j_m2 = 0;  // surface energy Δγ ≥ 0, J/m²
  double lambda_p = 0;    // plasticity ratio in [0, 1)
  double k1 = 0;          // loading stiffness, N/m^n
  double r_star_m = 0;    // effective radius, m
  double k2() const { return k1 / (1.0 - lambda_p); }
};

/// x^p for x ≥ 0 with the exponents of the law; exact sqrt forms for p = 1.5 and 1.
inline double eepa_pow(double x, double p) {
  if (p == 1.5) return x * std::sqrt(x);
  if (p == 1.0) return x;
  return std::pow(x, p);
}

/// k1 = (4/3) E_load R*^(2−n): Hertz's loading curve for n = 3/2 (k1 = (4/3) E* sqrt(R*)); for
/// other n the same modulus with the length R* making the units N/m^n.
inline double eepa_loading_stiffness(double loading_modulus_pa, double n, double r_star_m) {
  return 4.0 / 3.0 * loading_modulus_pa * eepa_pow(r_star_m, 2.0 - n);
}

/// δp = λp^(1/n) δmax: where the unloading line from δmax reaches F = f0.
inline double eepa_plastic_overlap_m(double delta_max_m, double lambda_p, double n) {
  return std::pow(lambda_p, 1.0 / n) * delta_max_m;
}

/// f_min = f0 − (3/2) π Δγ sqrt(R* δmax) ≤ f0, N: the pull-off the law aims for.
inline double eepa_min_force_n(const EepaLaw& law, double delta_max_m) {
  return law.f0_n - 1.5 * std::numbers::pi * law.gamma_j_m2 * std::sqrt(law.r_star_m * delta_max_m);
}

/// The unloading branch and the adhesive branch from a given δmax.
struct EepaBranches {
  double delta_p_n = 0;    // δp^n = λp δmax^n, m^n
  double f_min_n = 0;      // f_min, N
  double delta_min_m = 0;  // start of the adhesive branch (0: none), m
  double k_adh = 0;        // adhesive stiffness, N/m^χ (0 when there is no adhesive branch)
  /// The most tensile force the contact transmits (its pull-off), ≤ f0: f_min with an adhesive
  /// branch, else the end of the unloading line f0 − k2 δp^n.
  double pulloff_n = 0;
};

inline EepaBranches eepa_branches(const EepaLaw& law, double delta_max_m) {
  EepaBranches b;
  const double k2 = law.k2();
  b.delta_p_n = law.lambda_p * eepa_pow(delta_max_m, law.n);
  b.f_min_n = eepa_min_force_n(law, delta_max_m);
  const double dmin_n = b.delta_p_n - (law.f0_n - b.f_min_n) / k2;
  if (dmin_n > 0) {
    b.delta_min_m = std::pow(dmin_n, 1.0 / law.n);
    b.k_adh = (law.f0_n - b.f_min_n) / eepa_pow(b.delta_min_m, law.chi);  // 0 when Δγ = 0
    b.pulloff_n = b.f_min_n;
  } else {
    b.pulloff_n = law.f0_n - k2 * b.delta_p_n;
  }
  return b;
}

/// F(δ; δmax) for 0 < δ ≤ δmax (> 0 repulsive), N, with the branches `b` of that δmax
/// (eepa_branches): the loading curve at δ ≥ δmax, else the unloading line down to δ_min, else
/// the adhesive branch.
inline double eepa_force_n(const EepaLaw& law, double delta_m, double delta_max_m,
                           const EepaBranches& b) {
  const double dn = eepa_pow(delta_m, law.n);
  if (delta_m >= delta_max_m) return law.f0_n + law.k1 * dn;
  const double unloading = law.f0_n + law.k2() * (dn - b.delta_p_n);
  if (delta_m >= b.delta_min_m) return unloading;
  return law.f0_n - b.k_adh * eepa_pow(delta_m, law.chi);
}

/// F(δ; δmax) for 0 < δ ≤ δmax (> 0 repulsive), N.
inline double eepa_force_n(const EepaLaw& law, double delta_m, double delta_max_m) {
  return eepa_force_n(law, delta_m, delta_max_m, eepa_branches(law, delta_max_m));
}

/// Work done on the contact along the virgin loading curve from 0 to δ: ∫ F dδ, J.
inline double eepa_loading_work_j(const EepaLaw& law, double delta_m) {
  return law.f0_n * delta_m + law.k1 * eepa_pow(delta_m, law.n + 1.0) / (law.n + 1.0);
}

/// Work the contact gives back when unloaded from δmax to separation (δ = 0): the integral of
/// the unloading line from δ_min to δmax plus the adhesive branch from 0 to δ_min, J.
inline double eepa_unloading_work_j(const EepaLaw& law, double delta_max_m) {
  const EepaBranches b = eepa_branches(law, delta_max_m);
  const double k2 = law.k2(), n = law.n, lo = b.delta_min_m;
  const double line = law.f0_n * (delta_max_m - lo) +
                      k2 * ((eepa_pow(delta_max_m, n + 1) - eepa_pow(lo, n + 1)) / (n + 1) -
                            b.delta_p_n * (delta_max_m - lo));
  const double adhesive = law.f0_n * lo - b.k_adh * eepa_pow(lo, law.chi + 1) / (law.chi + 1);
  return line + adhesive;
}

}  // namespace auger::dem
