#pragma once
// What `auger fem` draws and reports about a blade analysis, as plain functions (the command in
// apps/cmd_fem.cpp only wires them): the unrolled stress and safety maps of the FE solution, the
// DEM window's wear and pressure per flight triangle (maps and a ParaView .vtp), and the summary
// entries that locate a point on the blade in helix coordinates.
#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "coupling/blade_map.hpp"
#include "coupling/drill_loads.hpp"
#include "meshes/helicoid.hpp"

namespace auger::coupling {

/// A point of the blade in helix coordinates: {r_m, theta_deg (unwrapped from the flight start),
/// s_m (offset from the mid-surface), z_m}.
nlohmann::json helix_json(const Eigen::Vector3d& x, double pitch_m);

/// Summary entry of one map: its file and the critical point drawn in it
/// ({file, value, at_m, r_m, theta_deg, z_m, surface, label}).
nlohmann::json map_json(const std::string& file, const BladeMap& map, const MapPeak& peak,
                        double pitch_m);

/// One FE cell's stress on the unrolled blade (fem::CellStress as plain data): its box in
/// r × θ, its largest von Mises stress with the point, and the largest through the thickness at
/// each of n × n in-plane sample positions (index i + n j, i across the width, j along).
struct StressCell {
  double r_lo_m = 0, r_hi_m = 0;
  double theta_lo_rad = 0, theta_hi_rad = 0;
  double max_von_mises_pa = 0;
  Eigen::Vector3d at_m = Eigen::Vector3d::Zero();
  int samples_1d = 0;
  std::vector<double> sample_max_pa;
};
struct StressField {
  std::vector<StressCell> cells;
  std::vector<double> sample_points_1d;  // reference coordinates (0 … 1) of the samples in a cell
  double yield_pa = 0;
  double required_safety_factor = 0;
};

/// stress_map.svg and safety_map.svg in `dir`: the FE cells on the unrolled blade (θ × r), each
/// drawn as n × n tiles coloured by the largest von Mises stress through the thickness (the
/// safety map: yield / stress, coloured from the smallest factor to 3 × max(required, smallest)).
/// Returns {"stress": map_json, "safety": map_json}. RunError when a cell's samples do not match
/// the sample points.
nlohmann::json write_stress_maps(const std::filesystem::path& dir, const StressField& field,
                                 const meshes::HelicoidParam& blade, const std::string& subtitle);

/// Per flight triangle of the DEM window: wear depth per hole (m) and normal pressure |F·n|/A (Pa).
struct DemFields {
  std::vector<double> wear_per_hole_m, pressure_pa;
};
DemFields dem_fields(const BladeLoads& d, double holes_per_run);

/// The flight triangles (FE frame) with the window force, normal pressure and wear as cell data,
/// for ParaView; their centroids as points when the triangles are not known.
void write_dem_vtp(const std::filesystem::path& file, const BladeLoads& d, const DemFields& f);

/// wear_map.svg and pressure_map.svg in `dir`: the DEM flight triangles on the unrolled blade in
/// three panels, upper face (θ × r, with the end faces), lower face (θ × r) and outer rim
/// (θ × s); a shallow run's maps stop a quarter past the last loaded triangle (at least 90°).
/// Returns {"wear": map_json, "pressure": map_json}.
nlohmann::json write_dem_maps(const std::filesystem::path& dir, const BladeLoads& d,
                              const DemFields& f, const std::string& subtitle);

}  // namespace auger::coupling
