#pragma once
// Small cases and comparisons shared by the quick and the slow DEM tests (test_*.cpp, slow_*.cpp).
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "dem/simulation.hpp"

namespace auger::dem::test_support {

/// `name` in the folder `folder` (made if missing) under the system's temporary directory.
inline std::filesystem::path temp_path(const std::string& folder, const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / folder;
  std::filesystem::create_directories(dir);
  return dir / name;
}

/// The message of the `Error` (InputError, RunError) that f throws; "" when it throws none.
template <class Error>
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

/// Bit-identical sphere state (positions, velocities, spins, ids) of two simulations.
inline bool same_state(const Simulation& a, const Simulation& b) {
  const auto &s = a.spheres(), &t = b.spheres();
  if (s.size() != t.size()) return false;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.x[i] != t.x[i] || s.v[i] != t.v[i] || s.omega[i] != t.omega[i] || s.id[i] != t.id[i])
      return false;
  return true;
}

/// A Ø60 mm bin of ~1700 spheres of 2.5 mm (cone-to-particle diameter ratio 4), cohesionless
/// (γ = 0 soil-soil: the cone index then follows the overburden, q_c ∝ depth), pushed 25 mm deep
/// at 0.1 m/s from 15 mm above the surface.
inline Config small_cone(std::vector<std::string> extra = {}) {
  std::vector<std::string> sets{"scenario.kind=\"cone\"",
                                "cone.bin_diameter_m=0.06",
                                "cone.bin_height_m=0.12",
                                "soil.radius_m=0.0025",
                                "soil.clump_weights=[1.0, 0.0, 0.0, 0.0]",
                                "soil.bed_depth_m=0.07",
                                "pairs.soil_soil.surface_energy_j_m2=0.0",
                                "cone.depth_m=0.025",
                                "cone.speed_m_s=0.1",
                                "cone.start_clearance_m=0.015",
                                "cone.settle_s=0.3",
                                "cone.sample_depth_m=0.005",
                                "cone.shaft_length_m=0.06",
                                "output.paraview=false"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return Config::from_string("", "test", sets);
}

/// A Ø30 mm auger in a Ø60 mm bin of ~450 spheres of 3 mm; 18 mm drilled at 0.1 m/s (the flight,
/// above the 10 mm tip, engages for the last 8 mm).
inline Config small_drill(const std::filesystem::path& cache, std::vector<std::string> extra = {}) {
  std::vector<std::string> sets{"scenario.kind=\"drill\"",
                                "auger.outer_diameter_m=0.03",
                                "auger.shaft_diameter_m=0.01",
                                "auger.pitch_m=0.02",
                                "auger.turns=1.5",
                                "auger.tip_length_m=0.01",
                                "auger.max_edge_m=0.004",
                                "auger.blade_thickness_m=0.002",
                                "auger.shaft_extension_m=0.02",
                                "drill.bin_diameter_m=0.06",
                                "drill.bin_height_m=0.06",
                                "soil.radius_m=0.003",
                                "soil.clump_weights=[1.0, 0.0, 0.0, 0.0]",
                                "soil.bed_depth_m=0.03",
                                "drill.depth_m=0.018",
                                "drill.feed_m_s=0.1",
                                "drill.start_clearance_m=0.012",
                                "drill.settle_s=0.25",
                                "drill.sample_interval_s=0.01",
                                "output.paraview=false",
                                "drill.bed_cache_dir=\"" + cache.string() + "\""};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return Config::from_string("", "test", sets);
}

}  // namespace auger::dem::test_support
