// Load windows from a DEM time series (peak-torque instant, time average, envelope of maxima).
#include "coupling/load_window.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <cmath>

#include "core/error.hpp"

namespace auger::coupling {

void LoadSeries::check() const {
  const std::size_t n = centroid.size();
  if (force.size() != time_s.size())
    throw RunError(
        fmt::format("load series: {} times but {} force samples", time_s.size(), force.size()));
  if (area_m2.size() != n || (!wear_volume_m3.empty() && wear_volume_m3.size() != n))
    throw RunError(fmt::format("load series: {} triangles but {} areas and {} wear volumes", n,
                               area_m2.size(), wear_volume_m3.size()));
  for (std::size_t k = 0; k < force.size(); ++k) {
    if (force[k].size() != n)
      throw RunError(
          fmt::format("load series: sample {} has {} forces (expected {}, one per triangle)", k,
                      force[k].size(), n));
    if (k > 0 && !(time_s[k] > time_s[k - 1]))
      throw RunError(fmt::format("load series: times must increase (sample {} at {} s after {} s)",
                                 k, time_s[k], time_s[k - 1]));
  }
}

LoadWindow load_window_from_string(const std::string& name) {
  if (name == "peak_torque") return LoadWindow::kPeakTorque;
  if (name == "mean") return LoadWindow::kMean;
  if (name == "envelope") return LoadWindow::kEnvelope;
  throw InputError(
      fmt::format("load window '{}': expected \"peak_torque\", \"mean\" or \"envelope\"", name));
}

const char* to_string(LoadWindow w) {
  switch (w) {
    case LoadWindow::kPeakTorque:
      return "peak_torque";
    case LoadWindow::kMean:
      return "mean";
    case LoadWindow::kEnvelope:
      return "envelope";
  }
  return "?";
}

double sample_torque(const LoadSeries& s, std::size_t k, const Eigen::Vector3d& axis_point,
                     const Eigen::Vector3d& axis_dir) {
  const Eigen::Vector3d e = axis_dir.normalized();
  double t = 0;
  for (std::size_t i = 0; i < s.centroid.size(); ++i)
    t += (s.centroid[i] - axis_point).cross(s.force[k][i]).dot(e);
  return t;
}

WindowChoice choose_window(const LoadSeries& s, const Eigen::Vector3d& axis_point,
                           const Eigen::Vector3d& axis_dir, double t_begin_s, double t_end_s) {
  s.check();
  if (!(axis_dir.norm() > 0)) throw RunError("load window: the axis direction is zero");
  WindowChoice w;
  bool any = false;
  double best = -1;
  for (std::size_t k = 0; k < s.time_s.size(); ++k) {
    if (s.time_s[k] < t_begin_s || s.time_s[k] > t_end_s) continue;
    if (!any) w.first = k;
    w.last = k;
    any = true;
    const double t = sample_torque(s, k, axis_point, axis_dir);
    if (std::abs(t) > best) {
      best = std::abs(t);
      w.peak_sample = k;
      w.peak_time_s = s.time_s[k];
      w.peak_torque_nm = t;
    }
  }
  if (!any)
    throw RunError(fmt::format(
        "load window: no sample between {} s and {} s ({} samples{})", t_begin_s, t_end_s,
        s.time_s.size(),
        s.time_s.empty() ? ""
                         : fmt::format(" from {} s to {} s", s.time_s.front(), s.time_s.back())));
  return w;
}

TriangleLoads select_window(const LoadSeries& s, LoadWindow kind, const Eigen::Vector3d& axis_point,
                            const Eigen::Vector3d& axis_dir, double t_begin_s, double t_end_s) {
  const WindowChoice w = choose_window(s, axis_point, axis_dir, t_begin_s, t_end_s);
  const std::size_t n = s.centroid.size();
  TriangleLoads out;
  out.centroid = s.centroid;
  out.area_m2 = s.area_m2;
  out.wear_volume_m3 = s.wear_volume_m3;
  out.force.assign(n, Eigen::Vector3d::Zero());
  switch (kind) {
    case LoadWindow::kPeakTorque:
      out.force = s.force[w.peak_sample];
      break;
    case LoadWindow::kMean: {
      if (w.first == w.last) {
        out.force = s.force[w.first];
        break;
      }
      // Trapezoidal rule: (1/T) Σ (F_k + F_{k+1}) Δt_k / 2, so uneven sampling is weighted right.
      const double span = s.time_s[w.last] - s.time_s[w.first];
      for (std::size_t k = w.first; k < w.last; ++k) {
        const double half_dt = 0.5 * (s.time_s[k + 1] - s.time_s[k]) / span;
        for (std::size_t i = 0; i < n; ++i)
          out.force[i] += half_dt * (s.force[k][i] + s.force[k + 1][i]);
      }
      break;
    }
    case LoadWindow::kEnvelope:
      for (std::size_t i = 0; i < n; ++i) {
        double best = -1;
        for (std::size_t k = w.first; k <= w.last; ++k)
          if (const double m = s.force[k][i].squaredNorm(); m > best) {
            best = m;
            out.force[i] = s.force[k][i];
          }
      }
      break;
  }
  return out;
}

}  // namespace auger::coupling
