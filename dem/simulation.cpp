// The step of the DEM engine (dem/simulation.hpp): what one velocity Verlet step does, in order
// (factory, first half, neighbour list, forces, second half, guard, hooks). The pieces live in
//   sim_factory.cpp    set-up: materials, pairs, templates, spheres, clumps, the particle factory
//   sim_pairs.cpp      neighbour list upkeep and the sphere-sphere pair loop (the hot kernel)
//   sim_walls.cpp      planes, cylinders and meshes: set-up, contact and reactions, wear
//   sim_integrate.cpp  velocity Verlet halves for free spheres and clumps, the instability guard
//   sim_bonds.cpp      parallel bonds: formation, update, loads, the bonded step limit
//   sim_diagnostics.cpp energies, contact counts, memory per sphere
//   checkpoint.cpp     the versioned checkpoint and the bed CSV
// and sim_kernels.hpp (private) holds what the hot loops of several of them share.
#include "dem/simulation.hpp"

#include "dem/sim_kernels.hpp"

namespace auger::dem {

// ------------------------------------------------------------------ stepping
void Simulation::step() {
  if (step_ == 0 && !list_valid_) {
    ensure_neighbors();
    first_evaluation_ =
        true;  // forces of the initial state: bonds give their loads, do not advance
    compute_forces();
    first_evaluation_ = false;
  }
  insert_from_factory();
  if (c_.size() == 0) {
    // Free spheres only: two parallel regions per step (drift + check, forces + kick).
    if (first_half_fused()) rebuild(step_ - last_sort_step_ >= settings_.sort_interval_steps);
    time_s_ += settings_.time_step_s;
    const bool bad = pair_forces(true);
    ++step_;
    if (bad) guard();  // names the first bad sphere
  } else {
    first_half();
    ensure_neighbors();
    time_s_ += settings_.time_step_s;
    compute_forces();
    const bool bad = second_half();
    ++step_;
    if (bad) guard();  // names the first bad sphere
  }
  if (heal_.pressure_pa > 0 && time_s_ >= next_heal_check_s_ - 0.5 * settings_.time_step_s)
    heal_bonds();
  for (auto& h : hooks_) h(*this);
}

void Simulation::run(std::int64_t steps) {
  for (std::int64_t k = 0; k < steps; ++k) step();
}

void Simulation::compute_forces() {
  // The rolling laws' scalar 1/I of every clump, for the pair and the wall contacts.
  clump_inv_inertia_.resize(c_.size());
  for (std::size_t c = 0; c < c_.size(); ++c) clump_inv_inertia_[c] = 3.0 / c_.inertia[c].sum();
  pair_forces(false);
  wall_forces();
  const int n = static_cast<int>(s_.size());
  const Vector3 g = settings_.gravity_m_s2;
#pragma omp parallel for schedule(static) if (n >= kMinParallelSpheres)
  for (int i = 0; i < n; ++i)
    if (s_.clump[i] < 0) s_.f[i] += s_.mass[i] * g;
  if (c_.size() == 0) return;
  // Gather member forces; torques about the clump COM (sphere-centre torque plus lever arm).
  for_each_clump([&](int c, const int* member, const int* end) {
    Vector3 f = c_.mass[c] * g, t = Vector3::Zero();
    for (; member != end; ++member) {
      const int i = *member;
      f += s_.f[i];
      t += s_.torque[i] + (s_.x[i] - c_.x[c]).cross(s_.f[i]);
    }
    c_.f[c] = f;
    c_.torque[c] = t;
  });
}

}  // namespace auger::dem
