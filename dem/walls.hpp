#pragma once
// Walls: infinite planes, static vertical cylinders and rigid triangle meshes with a prescribed
// motion (PHYSICS.md "Triangle-mesh geometry"). A mesh is stored in its reference frame with a
// static broad-phase grid; a sphere's centre is mapped into that frame, so a moving mesh never
// rebuilds its grid.
#include <string>
#include <vector>

#include "dem/particles.hpp"
#include "meshes/trimesh.hpp"

namespace auger::dem {

/// Rigid motion: a translation at constant velocity from `translation_start_s`, and a rotation
/// at constant angular speed about the axis through `axis_point_m` (reference position) along
/// `axis` from `rotation_start_s`. Positions: x(t) = R(θ(t)) (x_ref − p) + p + d(t), with
/// d(t) = displacement_offset_m + velocity (t − translation_start_s)⁺.
struct RigidMotion {
  Vector3 velocity_m_s = Vector3::Zero();
  double translation_start_s = 0;
  Vector3 axis_point_m = Vector3::Zero();
  Vector3 axis = Vector3::UnitZ();  // unit
  double angular_speed_rad_s = 0;   // right-hand rule about `axis`
  double rotation_start_s = 0;
  // Displacement reached before translation_start_s: a piecewise-constant velocity (feed, dwell,
  // withdraw) continues from where the previous piece ended.
  Vector3 displacement_offset_m = Vector3::Zero();

  Vector3 displacement(double t) const {
    return displacement_offset_m + velocity_m_s * std::max(0.0, t - translation_start_s);
  }
  double angle(double t) const { return angular_speed_rad_s * std::max(0.0, t - rotation_start_s); }
  Eigen::Matrix3d rotation(double t) const;
  Vector3 translational_velocity(double t) const {
    return t >= translation_start_s ? velocity_m_s : Vector3::Zero();
  }
  Vector3 angular_velocity(double t) const {
    return t >= rotation_start_s ? Vector3(angular_speed_rad_s * axis) : Vector3::Zero();
  }
  /// The axis point at time t (moves with the translation).
  Vector3 axis_point(double t) const { return axis_point_m + displacement(t); }
  /// Velocity of the wall material at world point x.
  Vector3 velocity_at(const Vector3& x, double t) const {
    return translational_velocity(t) + angular_velocity(t).cross(x - axis_point(t));
  }
  bool moving() const { return velocity_m_s.squaredNorm() > 0 || angular_speed_rad_s != 0; }
};

/// An infinite plane; spheres live on the side `normal` points to. Only translation applies.
struct PlaneWall {
  std::string name;
  Vector3 point_m = Vector3::Zero();  // a point of the plane at t = 0
  Vector3 normal = Vector3::UnitZ();  // unit, into the domain
  int material = 0;
  RigidMotion motion;
  Vector3 force_n = Vector3::Zero();  // reaction on the wall of the last step, N
};

/// A static vertical cylinder, the side wall of a soil bin (LIGGGHTS `wall/gran zcylinder`;
/// dem/PERFORMANCE.md "Analytic bin"): the surface ρ = radius_m about the vertical line through
/// (axis_x_m, axis_y_m), for centres with z in [z_lo_m, z_hi_m]. A sphere touches it from the
/// side its centre is on (inside: normal towards the axis), as a two-sided mesh bin did; a centre
/// above z_hi_m or below z_lo_m feels no wall (the rim has no edge contact). Cheaper than a
/// triangulated bin (one distance per sphere instead of tens of triangles) and exactly round.
struct CylinderWall {
  std::string name;
  double axis_x_m = 0, axis_y_m = 0;
  double radius_m = 0;
  double z_lo_m = 0, z_hi_m = 0;
  int material = 0;
  // Reaction of the last step on the wall: −ΣF and Σ (x_c − p) × (−F) about p = (axis_x, axis_y, 0)
  // (the frame a static mesh bin reported its torque in).
  Vector3 force_n = Vector3::Zero();
  Vector3 torque_nm = Vector3::Zero();
};

/// A rigid triangle mesh (tool, blade, bin) with per-triangle load and wear accumulators.
struct MeshWall {
  std::string name;
  meshes::TriMesh mesh;  // reference frame (t = 0)
  int material = 0;
  RigidMotion motion;

  // Reaction of the last step on the mesh: −ΣF and Σ (x_c − p) × (−F) about the axis point.
  Vector3 force_n = Vector3::Zero();
  Vector3 torque_nm = Vector3::Zero();
  // Per triangle, accumulated over the run (PHYSICS.md): Σ F_n Δt and Σ |F_t| Δt (impulses,
  // N·s; divide by a window to get mean loads), sliding distance Σ |v_t| Δt (m), Archard wear
  // volume Q = Σ W F_n |v_t| Δt (m³). `load_*` are the loads of the last step (N, world frame).
  std::vector<double> normal_impulse_ns, tangential_impulse_ns, sliding_distance_m, wear_volume_m3;
  std::vector<Vector3> load_n;  // force on triangle t in the last step

  // Broad phase, reference frame: triangles whose bounding box, grown by `margin_m`, touches a
  // cell.
  Vector3 grid_origin = Vector3::Zero();
  double grid_cell_m = 1;
  int gx = 0, gy = 0, gz = 0;
  std::vector<int> cell_start, cell_triangles;
  double margin_m = 0;

  /// Set up the accumulators and the broad-phase grid. `margin_m` ≥ the largest sphere radius
  /// plus interaction range; `cell_m` of about a sphere diameter (the grid uses cells of half
  /// that, grown while the grid would exceed its memory bound).
  void prepare(double margin_m, double cell_m);
  /// Candidate triangles for a sphere centre `x_ref` in the reference frame (empty when far).
  std::pair<const int*, const int*> candidates(const Vector3& x_ref) const;
  double triangle_area_m2(int t) const;
};

}  // namespace auger::dem
