#pragma once
// Wear life from the DEM's per-triangle Archard wear volume (PHYSICS.md: dQ = W F_n |v_t| Δt,
// wear depth = Q / A_triangle).
#include <vector>

#include "coupling/loads.hpp"

namespace auger::coupling {

struct WearLife {
  double max_depth_per_hole_m = 0;  // deepest wear of one triangle per drilled hole
  int worst_triangle = -1;          // that triangle (-1 when nothing wore)
  double holes_to_allowance = 0;    // allowance / max depth per hole; +infinity when nothing wore
};

/// Wear depth of each triangle over the run, Q_i / A_i (m); 0 for a triangle of zero area.
std::vector<double> wear_depth_m(const TriangleLoads& loads);

/// `holes_per_run`: how many holes the DEM run drilled (1 for one full hole; 0.5 when it covers
/// half the depth). `allowance_m`: wear depth the blade may lose before it is worn out.
/// RunError when the loads carry no wear volumes; the values are checked (> 0).
WearLife wear_life(const TriangleLoads& loads, double holes_per_run, double allowance_m);

}  // namespace auger::coupling
