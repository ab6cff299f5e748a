#pragma once
// Rendered maps of a field on the helical blade (von Mises stress, safety factor, wear depth,
// contact pressure), as SVG: the blade unrolled into helix angle θ × radius (or × the thickness
// offset for the outer edge), one panel per surface, patches coloured by value, a colour bar, and
// the critical value (largest, or smallest for a safety factor) marked and labelled with its value
// and 3-D position (r, θ, z). VTK in Debian renders on X only (no OSMesa/EGL), so no PNG here.
#include <Eigen/Core>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace auger::coupling {

/// Helix coordinates of a point near the helicoid X(r, θ) = (r cos θ, r sin θ, c θ), c = pitch/2π
/// (axis +z, θ = 0 at z = 0, right-handed): the chart coordinates of x = X(r, θ) + s n(r, θ), n the
/// unit normal (+z side), found by Newton from the turn nearest z/c (so the point must lie within
/// half a pitch of the mid-surface); θ is unwrapped (0 … 2π·turns). pitch_m = 0: a flat annulus,
/// θ in [0, 2π), r = distance from the axis, s = z. (meshes::HelixChart::pull_back.)
struct HelixPoint {
  double r_m = 0;
  double theta_rad = 0;
  double s_m = 0;
};
HelixPoint helix_coordinates(const Eigen::Vector3d& x, double pitch_m);

/// One panel of a map: its own y axis (radius for a face, thickness offset for the rim), all
/// panels sharing the x axis (helix angle).
struct MapPanel {
  std::string title;             // e.g. "upper face (soil side)"
  std::string y_label;           // e.g. "r (mm)"
  double y_lo = 0, y_hi = 1;     // data range, in map units (m)
  double y_display_scale = 1e3;  // map units → label units (m → mm)
};

/// One coloured patch: a polygon in map coordinates (x = θ in rad, y in the panel's units), its
/// value, and where in it the value is reached (`mark`, map coordinates; `at_m`, 3-D, FE frame).
struct MapPatch {
  int panel = 0;
  std::vector<Eigen::Vector2d> corners;
  double value = 0;
  Eigen::Vector2d mark = Eigen::Vector2d::Zero();
  Eigen::Vector3d at_m = Eigen::Vector3d::Zero();
};

struct BladeMap {
  std::string title;
  std::string subtitle;  // load case, mesh, ...
  std::string x_label = "helix angle θ from the flight start (°)";
  double x_lo = 0, x_hi = 1;                   // θ range, rad
  double x_display_scale = 57.29577951308232;  // rad → degrees
  std::vector<MapPanel> panels;
  std::string value_label;         // colour-bar title, e.g. "von Mises stress (MPa)"
  std::string value_unit;          // unit in the peak label, e.g. "MPa"
  double value_display_scale = 1;  // value → label units (Pa → MPa: 1e-6)
  /// Mark the smallest value (a safety factor) instead of the largest; the colours run the other
  /// way so the critical end is always the dark red one.
  bool mark_minimum = false;
  /// Colour scale ends (value units); NaN = the data's own range. Values beyond take the end
  /// colour.
  double colour_lo = std::numeric_limits<double>::quiet_NaN();
  double colour_hi = std::numeric_limits<double>::quiet_NaN();
  std::vector<MapPatch> patches;
};

/// Where the critical patch was drawn: for reports and tests.
struct MapPeak {
  std::size_t patch = 0;
  double value = 0;
  double x_px = 0, y_px = 0;  // marker centre in SVG user units
  std::string label;          // the text written beside the title
};

/// Index of the patch with the largest value (smallest with mark_minimum); the first on ties.
/// InputError on an empty map or a non-finite value.
std::size_t critical_patch(const BladeMap& map);

/// Write the map as one SVG file, atomically. Patches are drawn in order of value so the critical
/// one lies on top; the critical patch is outlined and its `mark` gets a marker and a label
/// "max <value> <unit> at r = .. mm, θ = ..°, z = .. mm" (r, z from at_m, θ from mark.x). Each
/// panel's frame is exactly its data range (SVG rect id "frame-<panel>"; marker circle id "peak").
/// InputError naming the file and the patch for: no panels, no patches, a patch with fewer than 3
/// corners or a panel index out of range, non-finite numbers, an empty x or y range.
MapPeak write_blade_map(const std::filesystem::path& path, const BladeMap& map);

}  // namespace auger::coupling
