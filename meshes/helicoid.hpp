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
// soil-lifting face). A plate of normal thickness t has volume t·A + (t³/12)∫K dA, K < 0 (the
// helicoid is a minimal surface, so the first-order term of the offset volume vanishes; see
// meshes/README.md).
//
// HelixChart below is the same surface for one pitch, in the coordinates of the FE blade and of
// the blade maps: the flight starts at z = 0, and s is the offset along the normal in metres.
// fem/ maps its hexahedra through it (the deal.II manifold), coupling/ finds helix coordinates of
// DEM triangles and FE points with its pull_back. It is the one place of these formulas.
#include <Eigen/Core>
#include <Eigen/LU>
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

/// The constant-pitch helicoid as a chart of the flight solid:
///   X(r, θ, s) = (r cos θ, r sin θ, c θ) + s n(r, θ),  c = pitch / 2π,
///   n = (c sin θ, −c cos θ, r) / ρ,  ρ = sqrt(r² + c²)   (unit normal, +z side),
/// r the radius, θ the helix angle (θ = 0 on the +x axis at z = 0, unwrapped over the turns) and
/// s the offset from the mid-surface along n. c = 0: a flat annulus (s = z).
struct HelixChart {
  double c_m = 0;  // axial rise per radian, pitch / 2π

  static HelixChart of_pitch(double pitch_m) { return {pitch_m / (2.0 * std::numbers::pi)}; }

  Eigen::Vector3d point(double r, double th, double s) const {
    const double rho = std::hypot(r, c_m);
    return {r * std::cos(th) + s * c_m * std::sin(th) / rho,
            r * std::sin(th) - s * c_m * std::cos(th) / rho, c_m * th + s * r / rho};
  }
  /// ∂X/∂(r, θ, s) as columns. ∂n/∂r = (c sin θ, −c cos θ, r)(−r/ρ³) + (0, 0, 1)/ρ,
  /// ∂n/∂θ = (c cos θ, c sin θ, 0)/ρ.
  Eigen::Matrix3d jacobian(double r, double th, double s) const {
    const double rho = std::hypot(r, c_m), rho3 = rho * rho * rho;
    const double ct = std::cos(th), st = std::sin(th);
    Eigen::Matrix3d g;
    g(0, 0) = ct + s * (-c_m * st * r / rho3);
    g(1, 0) = st + s * (c_m * ct * r / rho3);
    g(2, 0) = s * (-r * r / rho3 + 1.0 / rho);
    g(0, 1) = -r * st + s * c_m * ct / rho;
    g(1, 1) = r * ct + s * c_m * st / rho;
    g(2, 1) = c_m;
    g(0, 2) = c_m * st / rho;
    g(1, 2) = -c_m * ct / rho;
    g(2, 2) = r / rho;
    return g;
  }
  /// Unit vectors at (r, θ): the normal n (+z side), the radial direction and the direction
  /// along the helix (growing θ).
  struct Frame {
    Eigen::Vector3d normal, radial, along;
  };
  Frame frame(double r, double th) const {
    const double rho = std::hypot(r, c_m);
    const double ct = std::cos(th), st = std::sin(th);
    return {{c_m * st / rho, -c_m * ct / rho, r / rho},
            {ct, st, 0},
            {-r * st / rho, r * ct / rho, c_m / rho}};
  }
  /// (r, θ, s) of a point x within half a pitch of the mid-surface: Newton on X(q) = x from the
  /// turn nearest z / c (θ unwrapped); c = 0: θ in [0, 2π), r the distance from the axis, s = z.
  Eigen::Vector3d pull_back(const Eigen::Vector3d& x) const {
    constexpr double kTwoPi = 2.0 * std::numbers::pi;
    const double r0 = std::hypot(x.x(), x.y());
    double th = std::atan2(x.y(), x.x());
    if (th < 0) th += kTwoPi;
    if (!(c_m > 0)) return {r0, th, x.z()};
    th += kTwoPi * std::round((x.z() / c_m - th) / kTwoPi);
    Eigen::Vector3d q(r0, th, (x.z() - c_m * th) * r0 / std::hypot(r0, c_m));
    constexpr int kMaxIterations = 30;
    constexpr double kRelativeTolerance = 1e-14;
    for (int it = 0; it < kMaxIterations; ++it) {
      const Eigen::Vector3d f = point(q[0], q[1], q[2]) - x;
      if (f.norm() <= kRelativeTolerance * (r0 + c_m + x.norm())) break;
      q -= jacobian(q[0], q[1], q[2]).partialPivLu().solve(f);
    }
    return q;
  }
};

}  // namespace auger::meshes
