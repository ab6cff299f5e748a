#pragma once
// The auger blade as a parametric surface, for the hexahedral FE mesh (fem/ builds the deal.II
// mesh from it) and for checks. Header-only, no deal.II.
//
// Mid-surface (right-handed helicoid, axis +z, z grows with the counter-clockwise angle θ seen
// from above):   X(r, θ) = (r cos θ, r sin θ, Z(θ)),   r ∈ [r_inner, r_outer], θ ∈ [0, 2π turns],
//   Z(θ) = z_start + (p0 θ + (p1 − p0) θ² / (2Θ)) / (2π),  Θ = 2π turns,
// i.e. the local pitch p(θ) = 2π dZ/dθ changes linearly from p0 = pitch_m at θ = 0 to
// p1 = pitch_end_m at θ = Θ (p1 = 0 means constant pitch).
// Unit normal (∂X/∂r × ∂X/∂θ normalised, pointing to +z):
//   n = (r e_z − Z'(θ) e_θ) / sqrt(r² + Z'²),  e_θ = (−sin θ, cos θ, 0).
// point(r, θ, s) = X(r, θ) + s (t/2) n,  s ∈ [−1, 1] through the thickness (s = +1 the upper,
// soil-lifting face). A plate of normal thickness t has volume t·A + (t³/12)∫K dA, K < 0 (the helicoid is a
// minimal surface, so the first-order term of the offset volume vanishes; see meshes/README.md).
#include <Eigen/Core>
#include <cmath>
#include <numbers>

namespace auger::meshes {

struct HelicoidParam {
  double r_inner_m = 0;    // root radius (where the blade is welded to the shaft)
  double r_outer_m = 0;    // flight radius
  double pitch_m = 0;      // pitch at θ = 0 (lead per turn)
  double thickness_m = 0;  // plate thickness, normal to the mid-surface
  double turns = 0;
  double z_start_m = 0;    // mid-surface height at θ = 0
  double pitch_end_m = 0;  // pitch at the last turn's end; 0 = constant pitch

  double theta_end() const { return 2 * std::numbers::pi * turns; }
  double pitch_at(double theta) const {
    const double p1 = pitch_end_m > 0 ? pitch_end_m : pitch_m;
    return pitch_m + (p1 - pitch_m) * theta / theta_end();
  }
  /// dZ/dθ = p(θ) / 2π, m/rad.
  double dz_dtheta(double theta) const { return pitch_at(theta) / (2 * std::numbers::pi); }
  /// Z(θ): the mid-surface height.
  double z_mid(double theta) const {
    const double p1 = pitch_end_m > 0 ? pitch_end_m : pitch_m;
    return z_start_m + (pitch_m * theta + (p1 - pitch_m) * theta * theta / (2 * theta_end())) /
                           (2 * std::numbers::pi);
  }
  Eigen::Vector3d mid_point(double r, double theta) const {
    return {r * std::cos(theta), r * std::sin(theta), z_mid(theta)};
  }
  /// Unit normal of the mid-surface, +z side.
  Eigen::Vector3d normal(double r, double theta) const {
    const double c = dz_dtheta(theta);
    const Eigen::Vector3d e_theta(-std::sin(theta), std::cos(theta), 0.0);
    return (Eigen::Vector3d(0, 0, r) - c * e_theta) / std::sqrt(r * r + c * c);
  }
  /// Point at radius r, angle θ and s ∈ [−1, 1] through the thickness.
  Eigen::Vector3d point(double r, double theta, double s_through_thickness) const {
    return mid_point(r, theta) + (s_through_thickness * thickness_m / 2) * normal(r, theta);
  }
  /// Mid-surface area element |∂X/∂r × ∂X/∂θ| = sqrt(r² + Z'²).
  double area_element(double r, double theta) const {
    const double c = dz_dtheta(theta);
    return std::sqrt(r * r + c * c);
  }
};

}  // namespace auger::meshes
