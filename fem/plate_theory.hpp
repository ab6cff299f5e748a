#pragma once
// Closed-form references for the FEM verification: a Kirchhoff annular plate clamped at its
// inner edge and free at its outer edge under uniform pressure, and an Euler–Bernoulli
// (with Timoshenko shear correction) cantilever under a tip load.

namespace auger::fem {

/// Annular plate, inner radius b clamped (w = w' = 0), outer radius a free (M_r = Q_r = 0),
/// uniform pressure q, flexural rigidity D = E t³ / (12 (1 − ν²)).
///
/// Kirchhoff: D ∇⁴w = q, axisymmetric general solution
///   w(r) = q r⁴/(64 D) + C1 + C2 ln ρ + C3 r² + C4 r² ln ρ,     ρ = r / a
/// with  Q_r(r) = −D d/dr(w'' + w'/r) = −q r/2 − 4 D C4 / r.
/// Q_r(a) = 0 gives C4 = −q a² / (8 D) (so Q_r = q (a² − r²)/(2 r), the statics of the free rim);
/// M_r(a) = −D (w'' + ν w'/r)|_a = 0 and w'(b) = 0 are two linear equations for C2, C3;
/// w(b) = 0 fixes C1. Then
///   w_max = w(a)                              (deflection of the free rim)
///   M_r(b) = −D w''(b)                        (w'(b) = 0)
///   σ_r,max = 6 |M_r(b)| / t²                 (surface stress at the clamp, the largest)
struct AnnularPlate {
  double r_inner_m, r_outer_m, thickness_m, youngs_modulus_pa, poisson_ratio, pressure_pa;

  double flexural_rigidity() const;
  /// Deflection w(r) in the direction of the pressure, m.
  double deflection_m(double r_m) const;
  /// Slope w'(r).
  double slope(double r_m) const;
  /// Radial bending moment per unit length M_r(r), N·m/m (sign as in the comment above).
  double radial_moment_n(double r_m) const;
  double max_deflection_m() const { return deflection_m(r_outer_m); }
  double max_radial_stress_pa() const;

 private:
  struct Constants {
    double c1, c2, c3, c4;
  };
  Constants constants() const;
};

/// Cantilever of length L, width b, thickness t (bending about the width axis), tip force P.
///   tip deflection  δ = P L³ / (3 E I) + P L / (κ G A),  I = b t³/12, A = b t, κ = 5/6
///   bending stress  σ(x) = 6 P (L − x) / (b t²)   at the surfaces, x from the root
struct Cantilever {
  double length_m, width_m, thickness_m, youngs_modulus_pa, poisson_ratio, tip_force_n;

  double second_moment_m4() const;
  double bending_deflection_m() const;  // P L³ / (3 E I)
  double shear_deflection_m() const;    // P L / (κ G A)
  double tip_deflection_m() const { return bending_deflection_m() + shear_deflection_m(); }
  double surface_stress_pa(double x_m) const;
};

}  // namespace auger::fem
