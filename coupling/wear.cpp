// Wear depth and life (see wear.hpp).
#include "coupling/wear.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace auger::coupling {

std::vector<double> wear_depth_m(const TriangleLoads& loads) {
  loads.check();
  std::vector<double> depth(loads.size(), 0.0);
  if (loads.wear_volume_m3.empty()) return depth;
  for (std::size_t i = 0; i < loads.size(); ++i)
    if (loads.area_m2[i] > 0) depth[i] = loads.wear_volume_m3[i] / loads.area_m2[i];
  return depth;
}

WearLife wear_life(const TriangleLoads& loads, double holes_per_run, double allowance_m) {
  if (!(holes_per_run > 0) || !std::isfinite(holes_per_run))
    throw RunError(
        fmt::format("wear life: holes per run = {}: expected a positive number", holes_per_run));
  if (!(allowance_m > 0) || !std::isfinite(allowance_m))
    throw RunError(
        fmt::format("wear life: allowance = {} m: expected a positive number", allowance_m));
  if (loads.wear_volume_m3.empty())
    throw RunError("wear life: the DEM loads carry no wear volumes");
  const std::vector<double> depth = wear_depth_m(loads);
  WearLife life;
  for (std::size_t i = 0; i < depth.size(); ++i) {
    const double per_hole = depth[i] / holes_per_run;
    if (per_hole > life.max_depth_per_hole_m) {
      life.max_depth_per_hole_m = per_hole;
      life.worst_triangle = static_cast<int>(i);
    }
  }
  life.holes_to_allowance = life.max_depth_per_hole_m > 0 ? allowance_m / life.max_depth_per_hole_m
                                                          : std::numeric_limits<double>::infinity();
  return life;
}

}  // namespace auger::coupling
