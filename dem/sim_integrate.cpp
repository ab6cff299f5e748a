// Time integration of the DEM engine (dem/simulation.hpp): velocity Verlet for free spheres
// (the fused first half with the displacement check) and for rigid clumps (the member index,
// rotate_free, the members moved with their clump), and the instability guard.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.hpp"
#include "dem/clump.hpp"
#include "dem/pair_lanes.hpp"
#include "dem/sim_kernels.hpp"
#include "dem/simulation.hpp"

namespace auger::dem {

namespace {
/// Velocity Verlet half kick by `h` seconds of free sphere i with its force and torque.
inline void half_kick(SphereArrays& s, int i, double h) {
  s.v[i] += (h / s.mass[i]) * s.f[i];
  s.omega[i] += (h * s.inv_inertia[i]) * s.torque[i];
}
/// The same for clump c (its angular momentum, in the world frame).
inline void half_kick(ClumpArrays& clumps, int c, double h) {
  clumps.v[c] += (h / clumps.mass[c]) * clumps.f[c];
  clumps.angular_momentum[c] += h * clumps.torque[c];
}
}  // namespace

// ------------------------------------------------------------------ clumps
void Simulation::ensure_clump_index() {
  // Clump c's members are clump_members_[clump_member_start_[c] .. [c + 1]), in ascending sphere
  // slot: the order the serial gather over all spheres summed them in, so the parallel gather
  // per clump adds the same numbers in the same order (bit for bit).
  if (clump_index_valid_) return;
  const std::size_t nc = c_.size(), n = s_.size();
  clump_member_start_.assign(nc + 1, 0);
  for (std::size_t i = 0; i < n; ++i)
    if (s_.clump[i] >= 0) ++clump_member_start_[static_cast<std::size_t>(s_.clump[i]) + 1];
  for (std::size_t c = 0; c < nc; ++c) clump_member_start_[c + 1] += clump_member_start_[c];
  clump_members_.resize(static_cast<std::size_t>(clump_member_start_[nc]));
  std::vector<int> fill(clump_member_start_.begin(), clump_member_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    if (s_.clump[i] >= 0)
      clump_members_[static_cast<std::size_t>(fill[static_cast<std::size_t>(s_.clump[i])]++)] =
          static_cast<int>(i);
  clump_index_valid_ = true;
}

bool Simulation::first_half_fused() {
  const double dt = settings_.time_step_s, h = 0.5 * dt;
  const int n = static_cast<int>(s_.size());
  const double limit2 = 0.25 * settings_.skin_m * settings_.skin_m;
  const bool have_ref = list_valid_ && x_ref_.size() == s_.size();
  int moved = have_ref ? 0 : 1;
#pragma omp parallel for schedule(static) reduction(max : moved) if (n >= kMinParallelSpheres)
  for (int i = 0; i < n; ++i) {
    half_kick(s_, i, h);
    s_.x[i] += dt * s_.v[i];
    if (have_ref && (s_.x[i] - x_ref_[i]).squaredNorm() > limit2) moved = 1;
  }
  return moved != 0;
}

// ------------------------------------------------------------------ integration
void Simulation::first_half() {
  // Velocity Verlet: half kick with the last forces, then drift.
  const double dt = settings_.time_step_s, h = 0.5 * dt;
  const int n = static_cast<int>(s_.size());
#pragma omp parallel for schedule(static) if (n >= kMinParallelSpheres)
  for (int i = 0; i < n; ++i) {
    if (s_.clump[i] >= 0) continue;
    half_kick(s_, i, h);
    s_.x[i] += dt * s_.v[i];
  }
  if (c_.size() == 0) return;
  // Clumps in groups of 8: kick and drift, the rotations of the group in SIMD lanes
  // (rotate_free_lanes: rotate_free's bits), then each clump's members, with ω once per clump.
  ensure_clump_index();
  const int nc = static_cast<int>(c_.size());
  const int* start = clump_member_start_.data();
  const int* members = clump_members_.data();
  member_arm_.resize(clump_members_.size());
  Vector3* arms = member_arm_.data();
  constexpr int kGroup = 8;
  const int groups = (nc + kGroup - 1) / kGroup;
#pragma omp parallel for schedule(static) if (n >= kMinParallelSpheres)
  for (int g = 0; g < groups; ++g) {
    const int c0 = g * kGroup, c1 = std::min(nc, c0 + kGroup);
    for (int c = c0; c < c1; ++c) {
      half_kick(c_, c, h);
      c_.x[c] += dt * c_.v[c];
    }
    rotate_free_lanes(&c_.q[c0], &c_.angular_momentum[c0], &c_.inertia[c0], c1 - c0, dt);
    Vector3 omega[kGroup];
    omega_lanes(&c_.q[c0], &c_.angular_momentum[c0], &c_.inertia[c0], c1 - c0, omega);
    for (int c = c0; c < c1; ++c) {
      const Vector3 w = omega[c - c0];
      for (int m = start[c]; m < start[c + 1]; ++m) {
        const int i = members[m];
        const Vector3 arm = c_.q[c] * s_.body_offset[i];
        arms[m] = arm;
        s_.x[i] = c_.x[c] + arm;
        s_.v[i] = c_.v[c] + w.cross(arm);
        s_.omega[i] = w;
      }
    }
  }
  member_arm_valid_ = true;
}

bool Simulation::second_half() {
  const double h = 0.5 * settings_.time_step_s;
  const int n = static_cast<int>(s_.size());
  const Vector3 lo = settings_.domain_lo_m, hi = settings_.domain_hi_m;
  const double vmax2 = settings_.max_speed_m_s * settings_.max_speed_m_s;
  int bad = 0;
#pragma omp parallel for schedule(static) reduction(max : bad) if (n >= kMinParallelSpheres)
  for (int i = 0; i < n; ++i) {
    if (s_.clump[i] >= 0) continue;
    half_kick(s_, i, h);
    if (!sphere_state_ok(s_.x[i], s_.v[i].squaredNorm(), s_.omega[i], lo, hi, vmax2)) bad = 1;
  }
  if (c_.size() == 0) return bad != 0;
  ensure_clump_index();
  // The levers of first_half when they are still those of this index (a re-sort between the
  // halves renumbers the members); else from the orientation, which has not changed since.
  const bool have_arms = member_arm_valid_ && member_arm_.size() == clump_members_.size();
  const int nc = static_cast<int>(c_.size());
  const int* start = clump_member_start_.data();
  const int* members = clump_members_.data();
  const Vector3* arms = member_arm_.data();
  // Clumps in groups of 8: the kick, ω of the group in SIMD lanes (omega_lanes: the bits of
  // ClumpArrays::omega), then the members.
  constexpr int kGroup = 8;
  const int groups = (nc + kGroup - 1) / kGroup;
#pragma omp parallel for schedule(static) reduction(max : bad) if (n >= kMinParallelSpheres)
  for (int g = 0; g < groups; ++g) {
    const int c0 = g * kGroup, c1 = std::min(nc, c0 + kGroup);
    for (int c = c0; c < c1; ++c) half_kick(c_, c, h);
    Vector3 omega[kGroup];
    omega_lanes(&c_.q[c0], &c_.angular_momentum[c0], &c_.inertia[c0], c1 - c0, omega);
    for (int c = c0; c < c1; ++c) {
      const Vector3 w = omega[c - c0];
      for (int m = start[c]; m < start[c + 1]; ++m) {
        const int i = members[m];
        const Vector3 arm = have_arms ? arms[m] : Vector3(c_.q[c] * s_.body_offset[i]);
        const Vector3 v = c_.v[c] + w.cross(arm);
        s_.v[i] = v;
        s_.omega[i] = w;
        if (!sphere_state_ok(s_.x[i], v.squaredNorm(), w, lo, hi, vmax2)) bad = 1;
      }
    }
  }
  return bad != 0;
}

void Simulation::guard() const {
  const int n = static_cast<int>(s_.size());
  const Vector3 lo = settings_.domain_lo_m, hi = settings_.domain_hi_m;
  const double vmax2 = settings_.max_speed_m_s * settings_.max_speed_m_s;
  int bad = n;
#pragma omp parallel for schedule(static) reduction(min : bad) if (n >= kMinParallelSpheres)
  for (int i = 0; i < n; ++i) {
    if (!sphere_state_ok(s_.x[i], s_.v[i].squaredNorm(), s_.omega[i], lo, hi, vmax2) && i < bad)
      bad = i;
  }
  if (bad == n) return;
  const int i = bad;
  const Vector3& x = s_.x[i];
  const std::string where =
      fmt::format("step {} (t = {:.6g} s), sphere {} at ({:.6g}, {:.6g}, {:.6g}) m", step_, time_s_,
                  s_.id[i], x.x(), x.y(), x.z());
  constexpr double big = std::numeric_limits<double>::max();
  if (!(x.squaredNorm() <= big) || !(s_.v[i].squaredNorm() <= big) ||
      !(s_.omega[i].squaredNorm() <= big))
    throw RunError(where + ": position or velocity is not finite (NaN/inf); reduce the time step");
  if (!((x.array() >= lo.array()).all() && (x.array() <= hi.array()).all()))
    throw RunError(
        where +
        fmt::format(": left the domain [({:.6g}, {:.6g}, {:.6g}), ({:.6g}, {:.6g}, {:.6g})] m",
                    lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()));
  const double speed = s_.v[i].norm();
  throw RunError(
      where + fmt::format(": speed {:.6g} m/s exceeds dem.max_speed_m_s = {:.6g} (kinetic energy "
                          "blow-up {:.3g} J; reduce the time step)",
                          speed, settings_.max_speed_m_s, 0.5 * s_.mass[i] * speed * speed));
}

}  // namespace auger::dem
