// Blade maps: helix coordinates invert the helicoid chart; the SVG writer puts the peak marker
// where the synthetic field peaks (pixel position checked against the panel frame), labels it with
// value and position, marks the minimum for a safety factor, and refuses bad input.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <regex>
#include <sstream>

#include "core/error.hpp"
#include "coupling/blade_map.hpp"

namespace cp = auger::coupling;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kPitch = 0.060, kRin = 0.0125, kRout = 0.040, kTurns = 2.5;

Eigen::Vector3d helicoid_point(double r, double th, double s) {
  const double c = kPitch / (2 * kPi), rho = std::hypot(r, c);
  return {r * std::cos(th) + s * c * std::sin(th) / rho,
          r * std::sin(th) - s * c * std::cos(th) / rho, c * th + s * r / rho};
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

double attribute(const std::string& element, const std::string& name) {
  const std::regex re(" " + name + "=\"([-0-9.eE+]+)\"");
  std::smatch m;
  if (!std::regex_search(element, m, re))
    throw std::runtime_error("no attribute " + name + " in " + element);
  return std::stod(m[1]);
}

std::string element_with_id(const std::string& svg, const std::string& id) {
  const auto at = svg.find("id=\"" + id + "\"");
  if (at == std::string::npos) throw std::runtime_error("no element " + id);
  const auto begin = svg.rfind('<', at), end = svg.find('>', at);
  return svg.substr(begin, end - begin + 1);
}

/// Grid of n_theta × n_r cells over the blade, value a Gaussian bump centred on cell (i0, j0)'s
/// centre.
cp::BladeMap synthetic(int i0, int j0, int n_theta = 60, int n_r = 8, double sign = 1.0) {
  cp::BladeMap m;
  m.title = "synthetic";
  m.x_lo = 0, m.x_hi = 2 * kPi * kTurns;
  m.panels.push_back({"upper face", "r (mm)", kRin, kRout, 1e3});
  m.value_label = "value (MPa)";
  m.value_unit = "MPa";
  m.value_display_scale = 1e-6;
  const double dth = (m.x_hi - m.x_lo) / n_theta, dr = (kRout - kRin) / n_r;
  const double th0 = (i0 + 0.5) * dth, r0 = kRin + (j0 + 0.5) * dr;
  for (int i = 0; i < n_theta; ++i)
    for (int j = 0; j < n_r; ++j) {
      const double th = (i + 0.5) * dth, r = kRin + (j + 0.5) * dr;
      cp::MapPatch p;
      p.corners = {{i * dth, kRin + j * dr},
                   {(i + 1) * dth, kRin + j * dr},
                   {(i + 1) * dth, kRin + (j + 1) * dr},
                   {i * dth, kRin + (j + 1) * dr}};
      p.value =
          sign * 100e6 * std::exp(-std::pow((th - th0) / 1.0, 2) - std::pow((r - r0) / 0.01, 2));
      p.mark = {th, r};
      p.at_m = helicoid_point(r, th, 0.0);
      m.patches.push_back(p);
    }
  return m;
}

}  // namespace

TEST(HelixCoordinates, InvertTheChartOnEveryTurnAndThroughTheThickness) {
  for (double th : {0.1, 2.0, 3.5, 7.0, 12.0, 15.6})
    for (double r : {kRin, 0.025, kRout})
      for (double s : {-0.0015, 0.0, 0.0015}) {
        const cp::HelixPoint h = cp::helix_coordinates(helicoid_point(r, th, s), kPitch);
        EXPECT_NEAR(h.r_m, r, 1e-12);
        EXPECT_NEAR(h.theta_rad, th, 1e-10);
        EXPECT_NEAR(h.s_m, s, 1e-12);
      }
  const cp::HelixPoint flat = cp::helix_coordinates({0.0, -0.02, 0.001}, 0.0);
  EXPECT_NEAR(flat.r_m, 0.02, 1e-15);
  EXPECT_NEAR(flat.theta_rad, 1.5 * kPi, 1e-12);
  EXPECT_NEAR(flat.s_m, 0.001, 1e-15);
}

TEST(BladeMap, PeakMarkerSitsOnTheSyntheticPeak) {
  const fs::path dir = fs::temp_directory_path() / "auger_test_blade_map_peak";
  fs::create_directories(dir);
  const int i0 = 37, j0 = 5, n_r = 8;
  const cp::BladeMap map = synthetic(i0, j0);
  const cp::MapPeak peak = cp::write_blade_map(dir / "map.svg", map);
  EXPECT_EQ(peak.patch, std::size_t(i0 * n_r + j0));
  EXPECT_NEAR(peak.value, 100e6, 1e-6);
  const std::string svg = slurp(dir / "map.svg");
  const std::string frame = element_with_id(svg, "frame-0"), marker = element_with_id(svg, "peak");
  const double fx = attribute(frame, "x"), fy = attribute(frame, "y"),
               fw = attribute(frame, "width"), fh = attribute(frame, "height");
  const double th0 = map.patches[peak.patch].mark.x(), r0 = map.patches[peak.patch].mark.y();
  // Frame = data range: θ left to right, r bottom to top.
  EXPECT_NEAR(attribute(marker, "cx"), fx + th0 / map.x_hi * fw, 0.01);
  EXPECT_NEAR(attribute(marker, "cy"), fy + (kRout - r0) / (kRout - kRin) * fh, 0.01);
  EXPECT_NEAR(peak.x_px, attribute(marker, "cx"), 0.01);
  // Label: value and position (r, θ in degrees, z on the helicoid).
  const double c = kPitch / (2 * kPi);
  EXPECT_NE(svg.find(fmt::format("max 100 MPa at r = {:.1f} mm, θ = {:.0f}°, z = {:.1f} mm",
                                 r0 * 1e3, th0 * 180 / kPi, c * th0 * 1e3)),
            std::string::npos)
      << peak.label;
  // The outline of the peak patch encloses the marker.
  const std::string outline = element_with_id(svg, "peak-patch");
  EXPECT_NE(outline.find(fmt::format(
                "M{:.2f} {:.2f}", fx + i0 * (map.x_hi / 60) / map.x_hi * fw,
                fy + (kRout - (kRin + j0 * (kRout - kRin) / n_r)) / (kRout - kRin) * fh)),
            std::string::npos)
      << outline;
  // Moving the bump moves the marker.
  const cp::MapPeak other = cp::write_blade_map(dir / "other.svg", synthetic(3, 1));
  EXPECT_EQ(other.patch, std::size_t(3 * n_r + 1));
  EXPECT_LT(other.x_px, peak.x_px);
  EXPECT_GT(other.y_px, peak.y_px);
  fs::remove_all(dir);
}

TEST(BladeMap, MinimumModeAndSecondPanel) {
  const fs::path dir = fs::temp_directory_path() / "auger_test_blade_map_min";
  fs::create_directories(dir);
  cp::BladeMap map = synthetic(10, 2, 60, 8, -1.0);  // a dip: the minimum is the critical value
  map.mark_minimum = true;
  map.panels.push_back({"outer edge", "s (mm)", -0.0015, 0.0015, 1e3});
  cp::MapPatch rim;
  rim.panel = 1;
  rim.corners = {{1.0, -0.0015}, {1.2, -0.0015}, {1.2, 0.0015}, {1.0, 0.0015}};
  rim.value = -200e6;
  rim.mark = {1.1, 0.0005};
  rim.at_m = helicoid_point(kRout, 1.1, 0.0005);
  map.patches.push_back(rim);
  const cp::MapPeak peak = cp::write_blade_map(dir / "map.svg", map);
  EXPECT_EQ(peak.patch, map.patches.size() - 1);
  const std::string svg = slurp(dir / "map.svg");
  const std::string frame = element_with_id(svg, "frame-1"), marker = element_with_id(svg, "peak");
  EXPECT_NEAR(attribute(marker, "cx"),
              attribute(frame, "x") + 1.1 / map.x_hi * attribute(frame, "width"), 0.01);
  EXPECT_NEAR(attribute(marker, "cy"),
              attribute(frame, "y") + (0.0015 - 0.0005) / 0.003 * attribute(frame, "height"), 0.01);
  EXPECT_NE(peak.label.find("min -200 MPa"), std::string::npos) << peak.label;
  EXPECT_NE(peak.label.find("(outer edge)"), std::string::npos) << peak.label;
  fs::remove_all(dir);
}

TEST(BladeMap, BadInputIsRefusedAndNothingIsWritten) {
  const fs::path dir = fs::temp_directory_path() / "auger_test_blade_map_bad";
  fs::create_directories(dir);
  const fs::path out = dir / "bad.svg";
  auto refused = [&](cp::BladeMap m, const std::string& expected) {
    try {
      cp::write_blade_map(out, m);
      ADD_FAILURE() << "accepted: " << expected;
    } catch (const auger::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.svg"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(out));
  };
  cp::BladeMap m = synthetic(1, 1, 4, 2);
  auto no_patches = m;
  no_patches.patches.clear();
  refused(no_patches, "no patches");
  auto no_panels = m;
  no_panels.panels.clear();
  refused(no_panels, "no panels");
  auto nan_value = m;
  nan_value.patches[3].value = std::nan("");
  refused(nan_value, "patch 3: value nan");
  auto two_corners = m;
  two_corners.patches[2].corners.resize(2);
  refused(two_corners, "patch 2: 2 corners");
  auto bad_panel = m;
  bad_panel.patches[1].panel = 1;
  refused(bad_panel, "patch 1: panel 1");
  auto inverted = m;
  inverted.x_hi = -1;
  refused(inverted, "x range");
  auto flat_panel = m;
  flat_panel.panels[0].y_hi = flat_panel.panels[0].y_lo;
  refused(flat_panel, "panel 0 y range");
  auto inf_corner = m;
  inf_corner.patches[0].corners[0].x() = INFINITY;
  refused(inf_corner, "patch 0: non-finite");
  EXPECT_THROW(cp::critical_patch(no_patches), auger::InputError);
  fs::remove_all(dir);
}
