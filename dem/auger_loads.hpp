#pragma once
// Auger loads as the seed paper defines them (its Figure 13; PHYSICS.md "Auger loads").
//
// Mapping of our signs onto the paper's axes: every contact force F_i that the soil exerts on the
// auger at point x_i is resolved in the cylindrical frame that turns with the blade at that point:
//   e_r     radial unit vector from the axis to x_i,
//   e_theta = omega_hat × e_r, the direction in which the blade moves there,
//   f_hat   the feed direction (down into the soil).
//   Fx = −Σ F_i·e_theta   horizontal resistance, > 0 when it opposes the rotation
//   Fy = −Σ F_i·f_hat     vertical resistance, > 0 when it opposes the feed (soil pushes back up)
//   Fz = −Σ F_i·e_r       lateral resistance, > 0 inward
//   M  = −Σ ((x_i − p) × F_i)·omega_hat   drive torque, > 0 when the soil resists the rotation
//   P  = M ω + Fy v,  P_paper[kW] = M[N m] n[rpm] / 9550.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

namespace auger::dem {

struct AugerLoads {
  double torque_nm = 0;  // M
  double fx_n = 0, fy_n = 0, fz_n = 0;
  double total_n() const { return std::sqrt(fx_n * fx_n + fy_n * fy_n + fz_n * fz_n); }
  double power_w(double omega_rad_s, double feed_m_s) const {
    return torque_nm * omega_rad_s + fy_n * feed_m_s;
  }
};

/// The seed paper's power in kW from a torque in N m and a speed in rpm.
inline double paper_power_kw(double torque_nm, double speed_rpm) {
  return torque_nm * speed_rpm / 9550.0;
}
inline double rpm_to_rad_s(double rpm) { return rpm * 2.0 * std::numbers::pi / 60.0; }

/// Accumulates contact forces on the auger into AugerLoads.
class AugerLoadAccumulator {
 public:
  /// `axis_point` on the auger axis, `omega_hat` unit rotation vector, `feed_hat` unit feed
  /// direction.
  AugerLoadAccumulator(const Eigen::Vector3d& axis_point, const Eigen::Vector3d& omega_hat,
                       const Eigen::Vector3d& feed_hat)
      : p_(axis_point), w_(omega_hat.normalized()), f_(feed_hat.normalized()) {}

  /// Force `force_on_auger` (N) acting at `point` (m).
  void add(const Eigen::Vector3d& point, const Eigen::Vector3d& force_on_auger) {
    const Eigen::Vector3d d = point - p_;
    const Eigen::Vector3d radial = d - d.dot(w_) * w_;
    const double rn = radial.norm();
    loads_.torque_nm -= d.cross(force_on_auger).dot(w_);
    loads_.fy_n -= force_on_auger.dot(f_);
    if (rn > kOnAxis_m) {
      const Eigen::Vector3d e_r = radial / rn;
      const Eigen::Vector3d e_t = w_.cross(e_r);
      loads_.fx_n -= force_on_auger.dot(e_t);
      loads_.fz_n -= force_on_auger.dot(e_r);
    }
  }
  const AugerLoads& loads() const { return loads_; }
  void reset() { loads_ = AugerLoads{}; }

 private:
  static constexpr double kOnAxis_m = 1e-9;  // a contact on the axis has no radial direction
  Eigen::Vector3d p_, w_, f_;
  AugerLoads loads_;
};

}  // namespace auger::dem
