// Diagnostics of the DEM engine (dem/simulation.hpp): energies and momenta, contacts per
// sphere, bytes of engine state per sphere.
#include <algorithm>

#include "dem/simulation.hpp"

namespace auger::dem {

// ------------------------------------------------------------------ diagnostics
SystemEnergy Simulation::energy() const {
  SystemEnergy e;
  for (std::size_t i = 0; i < s_.size(); ++i) {
    if (s_.clump[i] >= 0) continue;
    const double m = s_.mass[i];
    e.translational_j += 0.5 * m * s_.v[i].squaredNorm();
    e.rotational_j += 0.5 * s_.omega[i].squaredNorm() / s_.inv_inertia[i];
    e.potential_j -= m * settings_.gravity_m_s2.dot(s_.x[i]);
    e.momentum += m * s_.v[i];
    e.angular_momentum += m * s_.x[i].cross(s_.v[i]) + s_.omega[i] / s_.inv_inertia[i];
  }
  for (std::size_t c = 0; c < c_.size(); ++c) {
    const double m = c_.mass[c];
    e.translational_j += 0.5 * m * c_.v[c].squaredNorm();
    e.rotational_j += 0.5 * c_.angular_momentum[c].dot(c_.omega(c));
    e.potential_j -= m * settings_.gravity_m_s2.dot(c_.x[c]);
    e.momentum += m * c_.v[c];
    e.angular_momentum += m * c_.x[c].cross(c_.v[c]) + c_.angular_momentum[c];
  }
  return e;
}

std::vector<int> Simulation::contact_counts() const {
  std::vector<int> count(s_.size(), 0);
  for (std::size_t i = 0; i + 1 < list_.offsets.size(); ++i)
    for (int k = list_.offsets[i]; k < list_.offsets[i + 1]; ++k)
      if (list_.touching[k]) ++count[i], ++count[list_.partner[k]];
  for (const WallContact& e : wall_contacts_) count[e.sphere] += e.history.touching;
  for (std::size_t i = 0; i < s_.size() && i < mesh_history_.size(); ++i)
    count[i] += static_cast<int>(mesh_history_[i].size());
  return count;
}

double Simulation::mean_contacts() const {
  const auto c = contact_counts();
  if (c.empty()) return 0;
  double s = 0;
  for (int k : c) s += k;
  return s / static_cast<double>(c.size());
}

double Simulation::bytes_per_sphere() const {
  const double n = std::max<double>(1.0, static_cast<double>(s_.size()));
  // Wall contacts: the entries held (the step's and the per-thread buffers) and the mesh lists'
  // headers and contents.
  double walls = static_cast<double>(wall_contacts_.capacity());
  for (const auto& b : wall_contacts_out_) walls += static_cast<double>(b.capacity());
  walls *= sizeof(WallContact);
  for (const auto& l : mesh_history_)
    walls += static_cast<double>(l.capacity() * sizeof(MeshContact));
  double spill = 0;  // the pair loop's per-thread spill windows
  for (std::size_t t = 0; t < thread_f_.size(); ++t)
    spill +=
        static_cast<double>((thread_f_[t].capacity() + thread_t_[t].capacity()) * sizeof(Vector3));
  walls += static_cast<double>(near_walls_.capacity() * sizeof(std::uint32_t));  // near-wall bits
  return SphereArrays::bytes_per_sphere() + list_.bytes_per_sphere() + sizeof(Vector3) /* x_ref */ +
         sizeof(std::vector<MeshContact>) + (walls + spill) / n;
}

}  // namespace auger::dem
