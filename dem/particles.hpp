#pragma once
// Particle state of the DEM engine, struct-of-arrays (ARCHITECTURE.md: hot data SoA, sorted by
// cell). A sphere is either free (clump < 0) or a member of a rigid clump; clumps keep their own
// centre-of-mass state and move their member spheres.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

namespace auger::dem {

using Vector3 = Eigen::Vector3d;

/// Volume (4/3) π r³ of a sphere of radius r, m³.
inline double sphere_volume_m3(double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; }
/// Mass of a sphere of radius r and density ρ, ρ · sphere_volume_m3(r), kg.
inline double sphere_mass_kg(double r, double density_kg_m3) {
  return density_kg_m3 * sphere_volume_m3(r);
}
/// The same mass as the engine gives its spheres (Simulation::add_sphere, the verify cases):
/// ρ (4/3) π r³ evaluated from ρ left to right, which differs from sphere_mass_kg in the last bit
/// for about half of all radii. Kept apart only so that results stay bit-identical with earlier
/// versions: every trajectory depends on the particle masses' bits, and the time-step rules'
/// Δt (JKR adhesion limit) on sphere_mass_kg's. One formula for both moves one or the other by
/// an ulp (then every cohesive run, or every run, differs from before).
inline double engine_sphere_mass_kg(double r, double density_kg_m3) {
  return density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
}
/// Moment of inertia (2/5) m r² of a solid sphere about its centre, kg m².
inline double sphere_inertia_kg_m2(double mass_kg, double r) { return 0.4 * mass_kg * r * r; }

/// Per-sphere arrays; index i is the sphere's slot (it changes when spheres are re-sorted by
/// cell), `id` is its stable identity (insertion order).
struct SphereArrays {
  std::vector<Vector3> x;       // centre, m
  std::vector<Vector3> v;       // velocity of the centre, m/s
  std::vector<Vector3> omega;   // angular velocity (a clump member carries its clump's), rad/s
  std::vector<Vector3> f;       // force of the current step, N
  std::vector<Vector3> torque;  // torque about the centre (free) or clump COM (member), N·m
  std::vector<double> radius;   // m
  std::vector<double> mass;     // kg: the sphere's own mass, or its clump's mass (PHYSICS.md m*)
  std::vector<double> inv_inertia;  // 1/(2/5 m r²) for free spheres, 0 for clump members, 1/(kg m²)
  std::vector<int> material;        // index into the simulation's material table
  std::vector<int> clump;           // -1: free sphere; else index into ClumpArrays
  std::vector<Vector3>
      body_offset;               // member: position relative to the clump COM in the body frame, m
  std::vector<std::int64_t> id;  // stable identity

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n);
  /// Reorder every array so that new slot k holds old slot order[k].
  void permute(const std::vector<int>& order);
  /// Bytes held per sphere by these arrays (for the benchmark's memory figure).
  static constexpr std::size_t bytes_per_sphere() {
    return 6 * sizeof(Vector3) + 3 * sizeof(double) + 2 * sizeof(int) + sizeof(std::int64_t);
  }
};

/// A rigid clump template: equal or unequal spheres at fixed offsets (PHYSICS.md multi-sphere).
struct ClumpTemplate {
  std::string name;
  std::vector<Vector3> centres;  // sphere centres in the template's own frame, m
  std::vector<double> radii;     // m
};

/// Mass properties of a template's union of spheres (overlaps counted once), unit density.
struct ClumpMassProperties {
  double volume_m3 = 0;
  Vector3 com = Vector3::Zero();                       // in the template frame
  Vector3 principal_inertia = Vector3::Zero();         // per unit density, m^5
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // columns: principal axes in template frame
  std::vector<Vector3> body_offsets;  // sphere centres in the principal (body) frame
};

/// Rigid clumps (bodies); the member spheres live in SphereArrays with clump = index.
struct ClumpArrays {
  std::vector<Vector3> x;                 // centre of mass, m
  std::vector<Vector3> v;                 // m/s
  std::vector<Eigen::Quaterniond> q;      // body → world rotation
  std::vector<Vector3> angular_momentum;  // world frame, kg m²/s
  std::vector<Vector3> inertia;           // principal moments, kg m²
  std::vector<double> mass;               // kg
  std::vector<int> template_id;
  std::vector<Vector3> f, torque;  // gathered from the members, N and N·m (world)

  std::size_t size() const { return x.size(); }
  /// Angular velocity in the world frame, ω = R I⁻¹ Rᵀ L (inline: the clump loops call it per
  /// clump twice a step).
  Vector3 omega(std::size_t c) const {
    const Vector3 l_body = q[c].conjugate() * angular_momentum[c];
    return q[c] * Vector3(l_body.cwiseQuotient(inertia[c]));
  }
};

}  // namespace auger::dem
