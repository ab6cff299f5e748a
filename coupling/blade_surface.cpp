#include "coupling/blade_surface.hpp"

#include <cmath>
#include <numbers>

namespace auger::coupling {

HelixFrame helix_frame(const HelixPoint& h, double pitch_m) {
  return meshes::HelixChart::of_pitch(pitch_m).frame(h.r_m, h.theta_rad);
}

SurfaceKind surface_kind(const HelixPoint& h, const meshes::HelicoidParam& b) {
  if (h.s_m >= 0.25 * b.thickness_m) return SurfaceKind::upper;
  if (h.s_m <= -0.25 * b.thickness_m) return SurfaceKind::lower;
  constexpr double kEndBand_rad = 0.02;
  return h.r_m > 0.5 * (b.r_inner_m + b.r_outer_m) && h.theta_rad > kEndBand_rad &&
                 h.theta_rad < 2.0 * std::numbers::pi * b.turns - kEndBand_rad
             ? SurfaceKind::rim
             : SurfaceKind::end;
}

Eigen::Vector3d surface_normal(const HelixPoint& h, const meshes::HelicoidParam& b) {
  const HelixFrame e = helix_frame(h, b.pitch_m);
  switch (surface_kind(h, b)) {
    case SurfaceKind::upper:
      return e.normal;
    case SurfaceKind::lower:
      return -e.normal;
    case SurfaceKind::rim:
      return e.radial;
    case SurfaceKind::end:
      break;
  }
  return h.theta_rad < std::numbers::pi * b.turns ? Eigen::Vector3d(-e.along) : e.along;
}

}  // namespace auger::coupling
