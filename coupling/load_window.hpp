#pragma once
// Load windows: one set of per-triangle forces for the FE model, chosen from a DEM time series.
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "coupling/loads.hpp"

namespace auger::coupling {

/// A DEM time series of per-triangle forces on the blade, in the frame that turns with it.
struct LoadSeries {
  std::vector<double> time_s;                       // per sample, increasing
  std::vector<std::vector<Eigen::Vector3d>> force;  // [sample][triangle], N, on the blade
  std::vector<Eigen::Vector3d> centroid;            // [triangle], m
  std::vector<double> area_m2;                      // [triangle], m²
  std::vector<double> wear_volume_m3;  // [triangle], m³ over the whole run (may be empty)
  /// RunError unless the arrays agree in size and the times increase.
  void check() const;
};

enum class LoadWindow {
  kPeakTorque,  // the forces at the sample of largest |torque about the axis| (one instant: in
                // balance)
  kMean,        // time average (trapezoidal in time) over the window
  kEnvelope,    // per triangle, the force of largest magnitude in the window (instants differ:
                // conservative for stress, not one physical state)
};
LoadWindow load_window_from_string(const std::string& name);  // "peak_torque" | "mean" | "envelope"
const char* to_string(LoadWindow w);

/// Torque of sample k about the axis: Σ ((x_i − p) × F_i) · axis_dir (unit), N·m.
double sample_torque(const LoadSeries& s, std::size_t k, const Eigen::Vector3d& axis_point,
                     const Eigen::Vector3d& axis_dir);

struct WindowChoice {
  std::size_t first = 0, last = 0;  // samples inside [t_begin, t_end]
  std::size_t peak_sample = 0;      // sample of largest |torque| in the window
  double peak_time_s = 0, peak_torque_nm = 0;
};
WindowChoice choose_window(const LoadSeries& s, const Eigen::Vector3d& axis_point,
                           const Eigen::Vector3d& axis_dir,
                           double t_begin_s = -std::numeric_limits<double>::infinity(),
                           double t_end_s = std::numeric_limits<double>::infinity());

/// The loads of the window: centroids, areas and wear copied, forces as `kind` says.
/// RunError when no sample lies in [t_begin, t_end].
TriangleLoads select_window(const LoadSeries& s, LoadWindow kind, const Eigen::Vector3d& axis_point,
                            const Eigen::Vector3d& axis_dir,
                            double t_begin_s = -std::numeric_limits<double>::infinity(),
                            double t_end_s = std::numeric_limits<double>::infinity());

}  // namespace auger::coupling
