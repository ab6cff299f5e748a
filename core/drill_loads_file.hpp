#pragma once
// The layout of `drill_loads.h5`, the file that carries a drilling run's per-triangle loads from
// the DEM (writer: dem/scenario_drill.cpp) to the coupling step (reader: coupling/drill_loads.hpp,
// used by `auger fem --loads RUN_DIR` and so by optimize/drill_chain.cpp's FEM runs). Writer,
// readers and test stand-ins take the names from here, so they cannot drift apart.
//
// Frame: the auger mesh's own frame, axis +z, the tip's lowest point at z = 0 (the DEM moves the
// mesh; these are its reference positions). Forces act ON the auger (soil on steel), N.
// Arrays are HDF5 datasets of doubles, n rows × 3 columns for vectors (io::H5Results::write_array).
namespace auger::drill_loads {

inline constexpr const char* kFileName = "drill_loads.h5";

// Root attributes.
inline constexpr const char* kConfigAttribute =
    "config_toml";  // the run's whole config (io::H5Results)
inline constexpr const char* kPeakTorqueSample =
    "peak_torque_sample";  // row of loads/ at the peak torque
inline constexpr const char* kPeakTorqueTime = "peak_torque_time_s";

// Time series of the run (io::H5Results::define_series group) and the drilling phase of each row.
inline constexpr const char* kSeriesGroup = "series";
inline constexpr const char* kSeriesPhase =
    "series_phase";  // 0 approach, 1 cutting, 2 dwell, 3 withdraw

// Per triangle of the auger mesh (n triangles, in the mesh's order).
inline constexpr const char* kCentroid = "triangles/centroid_m";  // n × 3
inline constexpr const char* kVertices =
    "triangles/vertices_m";                                // n × 9: corners 0, 1, 2 (x, y, z each)
inline constexpr const char* kArea = "triangles/area_m2";  // n
inline constexpr const char* kPart = "triangles/part";     // n: meshes::AugerPart
inline constexpr const char* kWearVolume =
    "triangles/wear_volume_m3";                                      // n: Archard volume, whole run
inline constexpr const char* kWearDepth = "triangles/wear_depth_m";  // n: volume / area
inline constexpr const char* kNormalImpulse = "triangles/normal_impulse_ns";
inline constexpr const char* kSlidingDistance = "triangles/sliding_distance_m";

// Load series (only with drill.load_series = true): k samples.
inline constexpr const char* kTime = "loads/time_s";    // k
inline constexpr const char* kForce = "loads/force_n";  // (k · n) × 3: sample-major
inline constexpr const char* kPeakTorqueForce = "loads/peak_torque_force_n";  // n × 3
inline constexpr const char* kMeanForce = "loads/mean_force_n";               // n × 3
inline constexpr const char* kEnvelopeForce =
    "loads/envelope_force_n";  // n × 3: largest |F| per triangle
inline constexpr const char* kMeanPressure =
    "loads/mean_pressure_pa";  // n: |mean F · normal| / area

}  // namespace auger::drill_loads
