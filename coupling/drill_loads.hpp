#pragma once
// A drilling run's blade loads for the FE model: `RUN_DIR/drill_loads.h5` (layout:
// core/drill_loads_file.hpp) read into plain data, kept for the flight triangles, moved into the
// FE frame, with the triangles' corners and outward normals, and reduced to one load window.
//
// Frames: the DEM mesh frame has the tip at z = 0; the FE blade's mid-surface starts at z = 0
// (helix angle 0 on the +x axis). They differ by the flight's start height, z_start of the run's
// helicoid.
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "coupling/load_window.hpp"
#include "coupling/loads.hpp"
#include "coupling/settings.hpp"
#include "meshes/helicoid.hpp"

namespace auger::coupling {

/// The datasets of drill_loads.h5 as stored (mesh frame, every auger triangle).
struct DrillLoadsFile {
  std::filesystem::path path;
  std::string config_toml;                // the run's config
  std::vector<Eigen::Vector3d> centroid;  // [triangle], m
  std::vector<std::array<Eigen::Vector3d, 3>>
      corners;  // [triangle]; empty in files written before they were stored
  std::vector<double> area_m2, wear_volume_m3;  // [triangle]
  std::vector<int> part;                        // [triangle]: meshes::AugerPart
  std::vector<double> time_s;                   // [sample]
  std::vector<Eigen::Vector3d> force;           // [sample · triangles + triangle], N, on the auger
  std::size_t triangles() const { return centroid.size(); }
};

/// Read `file`. InputError naming the file and the dataset when one is missing, is not HDF5, or
/// the per-triangle and per-sample datasets disagree in size.
DrillLoadsFile read_drill_loads_file(const std::filesystem::path& file);

/// The blade's loads from a drilling run, in the FE frame.
struct BladeLoads {
  meshes::HelicoidParam blade;  // the blade the run drilled with (z_start_m: its DEM-frame start)
  LoadSeries series;            // flight triangles only, FE frame
  TriangleLoads window;         // the chosen load window of `series`
  WindowChoice choice;
  std::string window_name;
  /// The flight triangles' corners (FE frame), in the order of `window`; empty when the file has
  /// none and the run's mesh could not be rebuilt from its config (the maps then draw tiles of
  /// each triangle's area at its centroid).
  std::vector<std::array<Eigen::Vector3d, 3>> corners;
  std::vector<Eigen::Vector3d>
      normal;  // outward unit normals (estimated from the surface without corners)
  /// Where the corners came from: "stored" (the file), "rebuilt" (the run's config, every centroid
  /// matched) or "none".
  std::string corners_source;
  std::size_t triangles() const { return series.centroid.size(); }
};

/// The flight triangles of `f` in the FE frame, their corners and normals, and the window of
/// `settings`. Files without stored corners: the run's auger rebuilt from its config is accepted
/// when every centroid matches the stored one to 1e-9 m (else a warning, and normals from the
/// surface each centroid lies on). InputError for a run without flight triangles.
BladeLoads blade_loads(const DrillLoadsFile& f, const CouplingSettings& settings);

/// blade_loads(read_drill_loads_file(run_dir / drill_loads.h5), settings); InputError naming
/// `run_dir` when it has no drill_loads.h5.
BladeLoads read_blade_loads(const std::filesystem::path& run_dir, const CouplingSettings& settings);

}  // namespace auger::coupling
