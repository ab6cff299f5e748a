#include "dem/repose_angle.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.hpp"
#include "io/plot.hpp"

namespace auger::dem {

ReposeMeasurement measure_repose_angle(const std::vector<Eigen::Vector3d>& x,
                                       const std::vector<double>& r, const ReposeOptions& opt) {
  if (x.size() != r.size()) throw RunError("repose angle: positions and radii differ in length");
  if (!(opt.column_width_m > 0) || !(opt.s_max_m > opt.s_min_m) ||
      !(opt.lower_fraction >= 0 && opt.upper_fraction <= 1 &&
        opt.lower_fraction < opt.upper_fraction)) {
    throw RunError("repose angle: invalid measurement options");
  }
  const int lateral_axis = opt.flow_axis == 0 ? 1 : 0;
  const int n_col =
      std::max(1, static_cast<int>(std::ceil((opt.s_max_m - opt.s_min_m) / opt.column_width_m)));
  std::vector<double> top(n_col, -std::numeric_limits<double>::infinity());
  double r_sum = 0;
  std::size_t r_count = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double s = x[i][opt.flow_axis], l = x[i][lateral_axis];
    if (s < opt.s_min_m || s >= opt.s_max_m || l < opt.lateral_min_m || l > opt.lateral_max_m)
      continue;
    const int c = std::min(n_col - 1, static_cast<int>((s - opt.s_min_m) / opt.column_width_m));
    top[c] = std::max(top[c], x[i][2] + r[i]);
    r_sum += r[i], ++r_count;
  }
  if (r_count == 0) throw RunError("repose angle: no particles inside the measurement region");
  const double r_mean = r_sum / static_cast<double>(r_count);
  ReposeMeasurement m;
  double zmin = std::numeric_limits<double>::infinity(), zmax = -zmin;
  for (int c = 0; c < n_col; ++c) {
    // An empty column is bare floor: the soil ran out past it.
    if (!std::isfinite(top[c])) top[c] = opt.floor_z_m;
    const double s = opt.s_min_m + (c + 0.5) * opt.column_width_m;
    m.profile.emplace_back(s, top[c]);
    zmin = std::min(zmin, top[c]);
    zmax = std::max(zmax, top[c]);
  }
  // The toe is the floor where a column is empty or only a thin run-out remains.
  zmin = std::max(std::min(zmin, zmax), opt.floor_z_m);
  m.crest_z_m = zmax;
  m.toe_z_m = zmin;
  const double lo = zmin + opt.lower_fraction * (zmax - zmin);
  const double hi = zmin + opt.upper_fraction * (zmax - zmin);
  m.band_lo_z_m = lo;
  m.band_hi_z_m = hi;
  double sw = 0, ss = 0, sz = 0, sss = 0, ssz = 0;
  std::vector<std::pair<double, double>> used;
  for (auto [s, z] : m.profile) {
    if (z < lo || z > hi) continue;
    used.emplace_back(s, z);
    sw += 1, ss += s, sz += z, sss += s * s, ssz += s * z;
  }
  m.columns_used = static_cast<int>(used.size());
  if (zmax - zmin < 4 * r_mean) {
    throw RunError(
        fmt::format("repose angle: crest and toe differ by {:.4f} m, less than two particle "
                    "diameters: no heap to measure",
                    zmax - zmin));
  }
  // The steepest step between neighbouring columns: a heap that kept a near-vertical face (a
  // cohesive block that slid out and stands, an irregular wedge) has one; a flowing heap does not.
  double step = 0;
  for (std::size_t k = 1; k < m.profile.size(); ++k)
    step = std::max(step, std::abs(m.profile[k].second - m.profile[k - 1].second));
  m.steepest_step_deg = std::atan(step / opt.column_width_m) * 180.0 / std::numbers::pi;
  if (used.size() < 3 || step > kStandingStepDiameters * 2 * r_mean) {
    // A standing face: the line fit through the band would average a cliff with the plateaus
    // around it (a meaningless, often shallow angle); the steepest step gives the angle instead.
    m.standing_face = true;
    m.slope = -step / opt.column_width_m;
    m.r2 = 0;
    m.angle_deg = m.steepest_step_deg;
    m.intercept_m = NAN;
    return m;
  }
  const double det = sw * sss - ss * ss;
  if (!(std::abs(det) > 0)) throw RunError("repose angle: surface points all in one column");
  m.slope = (sw * ssz - ss * sz) / det;
  const double a = (sz - m.slope * ss) / sw;
  m.intercept_m = a;
  const double zbar = sz / sw;
  double ss_res = 0, ss_tot = 0;
  for (auto [s, z] : used) {
    ss_res += std::pow(z - (a + m.slope * s), 2);
    ss_tot += std::pow(z - zbar, 2);
  }
  m.r2 = ss_tot > 0 ? 1 - ss_res / ss_tot : 0;
  m.angle_deg = std::atan(std::abs(m.slope)) * 180.0 / std::numbers::pi;
  return m;
}

void write_repose_profile_svg(const std::filesystem::path& path, const ReposeMeasurement& m,
                              const std::string& title) {
  io::Plot p;
  p.title = m.standing_face
                ? fmt::format("{}: standing face, steepest step {:.1f}°", title, m.angle_deg)
                : fmt::format("{}: {:.2f}° (R² {:.3f}, {} columns)", title, m.angle_deg, m.r2,
                              m.columns_used);
  p.x_label = "distance from the back wall, mm";
  p.y_label = "surface height, mm";
  io::PlotSeries surface{"surface (highest sphere top per column)", {}, {}, true};
  double s_lo = HUGE_VAL, s_hi = -HUGE_VAL;
  for (auto [s, z] : m.profile) {
    surface.x.push_back(1e3 * s);
    surface.y.push_back(1e3 * z);
    if (z >= m.band_lo_z_m && z <= m.band_hi_z_m)
      s_lo = std::min(s_lo, s), s_hi = std::max(s_hi, s);
  }
  p.series.push_back(surface);
  if (!m.profile.empty()) {
    const double s0 = 1e3 * m.profile.front().first, s1 = 1e3 * m.profile.back().first;
    p.series.push_back(
        {"fitting band (lower)", {s0, s1}, {1e3 * m.band_lo_z_m, 1e3 * m.band_lo_z_m}, false});
    p.series.push_back(
        {"fitting band (upper)", {s0, s1}, {1e3 * m.band_hi_z_m, 1e3 * m.band_hi_z_m}, false});
  }
  if (!m.standing_face && s_lo <= s_hi) {
    p.series.push_back(
        {fmt::format("fitted line, {:.2f}°", m.angle_deg),
         {1e3 * s_lo, 1e3 * s_hi},
         {1e3 * (m.intercept_m + m.slope * s_lo), 1e3 * (m.intercept_m + m.slope * s_hi)},
         false});
  }
  io::write_svg_plot(path, p);
}

std::pair<double, double> mean_and_spread(const std::vector<double>& v) {
  if (v.empty()) return {NAN, NAN};
  double mean = 0;
  for (double a : v) mean += a;
  mean /= static_cast<double>(v.size());
  if (v.size() < 2) return {mean, 0.0};
  double var = 0;
  for (double a : v) var += (a - mean) * (a - mean);
  return {mean, std::sqrt(var / static_cast<double>(v.size() - 1))};
}

}  // namespace auger::dem
