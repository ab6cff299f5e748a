#pragma once
// Private to the engine's translation units (dem/sim_*.cpp, dem/checkpoint.cpp): what several of
// them share and the hot loops need inline: the parallel threshold, the per-step wall data of the
// fused pair loop, the clump loop. Not part of the public interface (dem/simulation.hpp).
#include <cstdint>
#include <limits>
#include <vector>

#include "dem/simulation.hpp"

namespace auger::dem {

/// Below this many spheres the loops run on one thread: a parallel region costs more than the
/// work (and much more on an oversubscribed machine).
inline constexpr int kMinParallelSpheres = 2048;

/// Whether a sphere's state is sane: its position finite and inside the domain box [lo, hi],
/// its squared speed `v2` at most `vmax2`, its angular velocity finite (a NaN fails every
/// comparison, an infinity the finite bounds). One expression without branches: the fused kick
/// tests every sphere every step, and Simulation::guard names the first that fails by the same
/// test.
inline bool sphere_state_ok(const Vector3& x, double v2, const Vector3& omega, const Vector3& lo,
                            const Vector3& hi, double vmax2) {
  constexpr double big = std::numeric_limits<double>::max();
  const double x2 = x.squaredNorm(), w2 = omega.squaredNorm();
  return (x2 <= big) & (v2 <= big) & (w2 <= big) & (v2 <= vmax2) & (x.x() >= lo.x()) &
         (x.y() >= lo.y()) & (x.z() >= lo.z()) & (x.x() <= hi.x()) & (x.y() <= hi.y()) &
         (x.z() <= hi.z());
}

/// Reorder `a` so that new slot k holds old slot order[k].
template <class T>
void permute_vector(std::vector<T>& a, const std::vector<int>& order) {
  std::vector<T> out(a.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = std::move(a[order[k]]);
  a.swap(out);
}

struct Simulation::WallStep {
  struct MeshFrame {
    Eigen::Matrix3d r;
    Vector3 p_ref, p_world;
    // The world-frame box around the mesh's broad-phase grid (its eight corners moved with the
    // mesh, a nanometre wider for round-off): a sphere centre outside it has no candidates, so
    // it is skipped without its transform to the reference frame.
    Vector3 lo, hi;
  };
  int nthreads = 1;
  std::vector<Vector3> plane_reaction, plane_point;
  std::vector<Vector3> cylinder_force, cylinder_torque;  // per thread × cylinder
  std::vector<MeshFrame> frames;
  const std::uint32_t* near = nullptr;     // Simulation::near_walls_, or null: check every wall
  std::vector<std::uint8_t> plane_moving;  // per plane: moving (never skipped)
  bool any_plane_moving = false;
};

template <class F>
void Simulation::for_each_clump(F&& f) {
  // Clumps in parallel: no two clumps share a member sphere, so the members' writes never race.
  ensure_clump_index();
  const int nc = static_cast<int>(c_.size());
  const int* start = clump_member_start_.data();
  const int* members = clump_members_.data();
#pragma omp parallel for schedule(static) if (s_.size() >= \
                                              static_cast <std::size_t>(kMinParallelSpheres))
  for (int c = 0; c < nc; ++c) f(c, members + start[c], members + start[c + 1]);
}

}  // namespace auger::dem
