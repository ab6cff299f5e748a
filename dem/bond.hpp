#pragma once
// Parallel bonds between two spheres (Potyondy & Cundall 2004, "A bonded-particle model for rock",
// Int. J. Rock Mech. Min. Sci. 41:1329-1364, §2.3): the intact, cemented state of a soil.
// Decisions and tests in dem/BONDS.md.
//
// A bond is a short elastic cylinder of radius R̄ = λ̄ min(R_i, R_j) centred on the bond point (the
// contact point of the pair), stress-free in the configuration where it formed. It carries a
// normal force F̄n, a shear force F̄s, a twisting moment M̄t and a bending moment M̄b, updated
// incrementally from the relative motion of the two spheres at the bond point:
//   ΔF̄n = −k̄n A ΔUn,   ΔF̄s = −k̄s A ΔUs,   ΔM̄t = −k̄s J Δθt,   ΔM̄b = −k̄n I Δθb,
// with A = π R̄², I = π R̄⁴/4, J = π R̄⁴/2, ΔU the relative displacement of i's bond point against
// j's over the step (normal part ΔUn along n, shear part ΔUs) and Δθ = (ω_i − ω_j) Δt split into
// twist (along n) and bend. The stored shear force and bending moment turn with the pair: each step
// they are rotated by the rotation that carries the old normal onto the new one, then about the new
// normal by the pair's mean spin (ω_i + ω_j)·n Δt / 2, so a bonded pair moving as a rigid body
// keeps its loads (objectivity).
//
// The largest stresses on the bond's periphery (beam theory, tension positive):
//   σ_max = −F̄n/A + |M̄b| R̄/I,      τ_max = |F̄s|/A + |M̄t| R̄/J.
// The bond breaks, irreversibly, in the step where σ_max ≥ σ̄c or τ_max ≥ τ̄c; from then on the pair
// interacts by its ordinary contact law only. While intact the bond acts in parallel with the
// contact law (Potyondy & Cundall's parallel bond beside the linear contact); the caller adds both.
//
// The bond is conservative (its strain energy below is recovered in full) unless damping_ratio > 0,
// which adds a viscous force −c v at the bond point with c = 2 ζ sqrt(m* k) for the normal and the
// shear stiffness (k = k̄n A, k̄s A), a damping that is not in the stored elastic force.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace auger::dem {

/// Material of a parallel bond (per pair type).
struct BondParameters {
  double normal_stiffness_pa_m =
      0;  // k̄n: normal stress per unit relative normal displacement, Pa/m
  double shear_stiffness_pa_m = 0;  // k̄s: shear stress per unit relative shear displacement, Pa/m
  double radius_multiplier = 1;     // λ̄: bond radius R̄ = λ̄ min(R_i, R_j)
  double tensile_strength_pa = 0;   // σ̄c
  double shear_strength_pa = 0;     // τ̄c
  double damping_ratio = 0;         // ζ, fraction of critical; 0 = elastic (conservative)
  /// r_f ≥ 1: the bond softens after its strength (linear softening to zero load at r_f times the
  /// strength point, by a scalar damage of its stiffness); 1 = brittle (breaks at its strength).
  double softening_ratio = 1;
};

/// Cross-section of the bond cylinder.
struct BondSection {
  double radius_m = 0, area_m2 = 0, inertia_m4 = 0, polar_m4 = 0;  // R̄, A, I, J
  static BondSection of(const BondParameters& p, double radius_i_m, double radius_j_m) {
    BondSection s;
    s.radius_m = p.radius_multiplier * std::min(radius_i_m, radius_j_m);
    const double r2 = s.radius_m * s.radius_m;
    s.area_m2 = std::numbers::pi * r2;
    s.inertia_m4 = std::numbers::pi * r2 * r2 / 4.0;
    s.polar_m4 = 2.0 * s.inertia_m4;
    return s;
  }
};

/// State of one bond, carried from step to step. Loads act on sphere i; j gets the opposite.
struct BondState {
  Eigen::Vector3d shear_force = Eigen::Vector3d::Zero();  // F̄s on i, N, in the bond plane
  Eigen::Vector3d bend_moment = Eigen::Vector3d::Zero();  // M̄b on i, N·m, in the bond plane
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // n at the last update (zero: never updated)
  double normal_force_n = 0;                         // F̄n, N, > 0 compressive (pushes i from j)
  double twist_moment_nm = 0;                        // M̄t on i about n, N·m
  /// Largest max(σ_max/σ̄c, τ_max/τ̄c) of the undamaged loads above so far (softening only; the
  /// damage follows from it).
  double peak_ratio = 0;
  bool intact = true;
};

/// Fraction of its undamaged load a bond carries: 1 up to its strength, then (linear softening
/// with r = peak_ratio) (r_f − r) / (r (r_f − 1)), so that on a monotonic pull the load falls
/// linearly from the strength to zero at r_f times the strength point and unloads along the secant.
inline double bond_load_fraction(const BondState& s, const BondParameters& p) {
  const double r = s.peak_ratio, rf = p.softening_ratio;
  if (!(r > 1) || !(rf > 1)) return 1.0;
  return std::max(0.0, (rf - r) / (r * (rf - 1)));
}

/// The pair's motion at the bond point, filled by the caller each step.
struct BondKinematics {
  Eigen::Vector3d n;      // unit normal from j to i, now
  Eigen::Vector3d v_rel;  // velocity of i's bond point minus j's (incl. the ω × r terms), m/s
  Eigen::Vector3d omega_i, omega_j;  // angular velocities, rad/s
  double lever_i_m, lever_j_m;  // centre of i (j) → bond point; their sum is the centre distance
  double mass_star_kg;          // m_i m_j / (m_i + m_j) (damping only)
};

/// What one update gives: the load on i and on j (j's force is −force_on_i) and the peak stresses.
struct BondLoad {
  Eigen::Vector3d force_on_i = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_on_i = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_on_j = Eigen::Vector3d::Zero();
  double tensile_stress_pa = 0;  // σ_max of the updated bond (also when it broke in this step)
  double shear_stress_pa = 0;    // τ_max
  bool broke = false;            // true in the one step where the bond breaks
};

/// Peak stresses of a bond state (beam theory on the bond's periphery, tension positive).
inline void bond_stresses(const BondState& s, const BondSection& x, double& sigma_pa,
                          double& tau_pa) {
  sigma_pa = -s.normal_force_n / x.area_m2 + s.bend_moment.norm() * x.radius_m / x.inertia_m4;
  tau_pa = s.shear_force.norm() / x.area_m2 + std::abs(s.twist_moment_nm) * x.radius_m / x.polar_m4;
}

/// Elastic energy stored in the bond, J.
inline double bond_strain_energy_j(const BondState& s, const BondParameters& p,
                                   const BondSection& x) {
  const double kn = p.normal_stiffness_pa_m, ks = p.shear_stiffness_pa_m;
  return bond_load_fraction(s, p) * (s.normal_force_n * s.normal_force_n / (2 * kn * x.area_m2) +
                                     s.shear_force.squaredNorm() / (2 * ks * x.area_m2) +
                                     s.twist_moment_nm * s.twist_moment_nm / (2 * ks * x.polar_m4) +
                                     s.bend_moment.squaredNorm() / (2 * kn * x.inertia_m4));
}

/// Advances an intact bond by one step dt and returns its load. A broken bond gives no load.
inline BondLoad update_bond(BondState& s, const BondParameters& p, const BondSection& x,
                            const BondKinematics& k, double dt) {
  using Eigen::Vector3d;
  BondLoad out;
  if (!s.intact) return out;
  const Vector3d& n = k.n;
  // Turn the stored in-plane vectors with the pair: tilt (old normal → new), then spin about n.
  if (s.normal.squaredNorm() > 0) {
    const Eigen::Quaterniond tilt = Eigen::Quaterniond::FromTwoVectors(s.normal, n);
    const double spin = 0.5 * (k.omega_i + k.omega_j).dot(n) * dt;
    const Eigen::Matrix3d turn = (Eigen::AngleAxisd(spin, n) * tilt).toRotationMatrix();
    s.shear_force = turn * s.shear_force;
    s.bend_moment = turn * s.bend_moment;
    s.shear_force -= s.shear_force.dot(n) * n;  // round-off back into the plane
    s.bend_moment -= s.bend_moment.dot(n) * n;
  }
  s.normal = n;
  // Increments from the relative motion over the step.
  const double v_n = k.v_rel.dot(n);
  const Vector3d v_t = k.v_rel - v_n * n;
  const Vector3d w_rel = k.omega_i - k.omega_j;
  const double w_twist = w_rel.dot(n);
  const Vector3d w_bend = w_rel - w_twist * n;
  const double kn = p.normal_stiffness_pa_m, ks = p.shear_stiffness_pa_m;
  s.normal_force_n -= kn * x.area_m2 * v_n * dt;
  s.shear_force -= ks * x.area_m2 * dt * v_t;
  s.twist_moment_nm -= ks * x.polar_m4 * w_twist * dt;
  s.bend_moment -= kn * x.inertia_m4 * dt * w_bend;
  bond_stresses(s, x, out.tensile_stress_pa, out.shear_stress_pa);
  double keep = 1;  // the fraction of its load a softening bond still carries
  if (p.softening_ratio > 1) {
    s.peak_ratio = std::max({s.peak_ratio, out.tensile_stress_pa / p.tensile_strength_pa,
                             out.shear_stress_pa / p.shear_strength_pa});
    if (s.peak_ratio >= p.softening_ratio) {
      s.intact = false;  // softened to no load: broken for good
      out.broke = true;
      return out;
    }
    keep = bond_load_fraction(s, p);
    out.tensile_stress_pa *= keep;  // the stresses it carries
    out.shear_stress_pa *= keep;
  } else if (out.tensile_stress_pa >= p.tensile_strength_pa ||
             out.shear_stress_pa >= p.shear_strength_pa) {
    s.intact = false;  // broken for good: no load from now on
    out.broke = true;
    return out;
  }
  Vector3d f_shear = keep * s.shear_force;
  double f_normal = keep * s.normal_force_n;
  if (p.damping_ratio > 0) {
    const double c = 2.0 * p.damping_ratio * std::sqrt(k.mass_star_kg * x.area_m2);
    f_normal -= keep * c * std::sqrt(kn) * v_n;
    f_shear -= keep * c * std::sqrt(ks) * v_t;
  }
  out.force_on_i = f_normal * n + f_shear;
  const Vector3d moment = keep * (s.twist_moment_nm * n + s.bend_moment);
  // Lever from i's centre to the bond point is −l_i n, from j's centre +l_j n.
  out.torque_on_i = -k.lever_i_m * n.cross(f_shear) + moment;
  out.torque_on_j = -k.lever_j_m * n.cross(f_shear) - moment;
  return out;
}

/// The shortest natural period of one bonded pair, s, from its linearised modes (the pair alone,
/// no contact law): normal ω² = k̄n A (1/m_i + 1/m_j), twist ω² = k̄s J (1/I_i + 1/I_j), and in each
/// plane through n the coupled shear–rotation–bending pair of modes: the shear spring k̄s A acts on
/// the bond point's slide Δ = u_i − l_i θ_i − u_j − l_j θ_j and the bending spring k̄n I on
/// θ_i − θ_j, so the nonzero ω² are the eigenvalues of
///   [[k̄s A a, √(k̄s A k̄n I) b], [√(k̄s A k̄n I) b, k̄n I d]],
///   a = 1/m_i + 1/m_j + l_i²/I_i + l_j²/I_j, b = l_j/I_j − l_i/I_i, d = 1/I_i + 1/I_j.
/// For two equal free spheres (l = R, I = 0.4 m R²) the shear–rotation mode is
/// ω² = 7 k̄s A/m: both spheres turn the same way while their centres slide apart, faster than the
/// slide alone (2 k̄s A/m). inertia_*: moments of inertia about the centres; lever_*: centre →
/// bond point (their sum is the centre distance).
inline double bond_shortest_period_s(const BondParameters& p, const BondSection& x,
                                     double mass_i_kg, double mass_j_kg, double inertia_i_kg_m2,
                                     double inertia_j_kg_m2, double lever_i_m, double lever_j_m) {
  const double ks = p.shear_stiffness_pa_m * x.area_m2, kb = p.normal_stiffness_pa_m * x.inertia_m4;
  const double a = 1 / mass_i_kg + 1 / mass_j_kg + lever_i_m * lever_i_m / inertia_i_kg_m2 +
                   lever_j_m * lever_j_m / inertia_j_kg_m2;
  const double b = lever_j_m / inertia_j_kg_m2 - lever_i_m / inertia_i_kg_m2;
  const double d = 1 / inertia_i_kg_m2 + 1 / inertia_j_kg_m2;
  const double g11 = ks * a, g22 = kb * d, g12 = std::sqrt(ks * kb) * b;
  const double in_plane =
      0.5 * (g11 + g22) + std::sqrt(0.25 * (g11 - g22) * (g11 - g22) + g12 * g12);
  const double omega2 =
      std::max({p.normal_stiffness_pa_m * x.area_m2 * (1 / mass_i_kg + 1 / mass_j_kg),
                p.shear_stiffness_pa_m * x.polar_m4 * d, in_plane});
  return 2.0 * std::numbers::pi / std::sqrt(omega2);
}

/// The formation rule: a bond forms between two spheres whose surface gap (negative when they
/// overlap) is at most max_gap_ratio · min(R_i, R_j).
inline bool bond_forms(double gap_m, double radius_i_m, double radius_j_m, double max_gap_ratio) {
  return gap_m <= max_gap_ratio * std::min(radius_i_m, radius_j_m);
}

}  // namespace auger::dem
