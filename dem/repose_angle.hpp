#pragma once
// Angle of repose measured from the particles themselves (issue: virtual repose-angle test).
//
// Method: the heap is cut into columns of width `column_width_m`
// along the flow axis; in each column the free-surface height is the highest sphere top
// (z + r) among the particles whose centre lies in it (and inside the lateral band that keeps
// away from the side walls). A straight line z = a + b s is fitted by least squares to the
// surface points whose height lies between `lower_fraction` and `upper_fraction` of the range
// between the toe and the crest, which drops the flat crest and the toe's run-out.
// The angle is atan(|b|). The fit's R² and the number of columns are reported so that a badly
// formed heap (an irregular wedge) is visible instead of hidden. A profile with a near-vertical
// step (kStandingStepDiameters) is a standing face and gets the steepest step's angle: a line
// fitted across a cliff and the plateaus beside it reads shallow (a 900-body heap at γ = 0.8 J/m²
// that slid out as a block and stood 47 mm high read 24.6° with R² 0.67 before this rule).
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace auger::dem {

struct ReposeOptions {
  int flow_axis = 0;                    // 0: x, 1: y (the horizontal direction the soil flowed)
  double s_min_m = 0.0, s_max_m = 0.1;  // extent along the flow axis that is examined
  double lateral_min_m = 0.01, lateral_max_m = 0.09;  // band across it (away from side walls)
  double column_width_m = 0.004;                      // about one particle diameter
  double lower_fraction = 0.2;                        // fit between 20 % ...
  double upper_fraction = 0.8;                        // ... and 80 % of the toe-to-crest height
  double floor_z_m = 0.0;                             // height of the floor the heap stands on
};

/// A height step between neighbouring columns of more than this many particle diameters is a
/// standing face (a vertical face three particles high). A flowing heap of 60° falls by
/// tan 60° ≈ 1.7 diameters per one-diameter column; 3 leaves room for the grain-scale roughness.
constexpr double kStandingStepDiameters = 3.0;

struct ReposeMeasurement {
  double angle_deg = 0;    // atan(|slope|) of the fitted surface line
  double slope = 0;        // dz/ds (sign tells which way the heap faces)
  double intercept_m = 0;  // a of the fitted line z = a + slope s (for plotting the fit)
  double band_lo_z_m = 0, band_hi_z_m = 0;  // surface heights between which the line was fitted
  double r2 = 0;                            // coefficient of determination of the fit
  int columns_used = 0;                     // surface points inside the fitting band
  double crest_z_m = 0, toe_z_m = 0;
  bool standing_face = false;    // the soil kept a face: fewer than 3 columns on the slope, or a
                                 // step between neighbouring columns higher than
                                 // kStandingStepDiameters particle diameters; the angle is then
                                 // that of the steepest step between two columns
  double steepest_step_deg = 0;  // atan(largest height step between neighbouring columns / width)
  std::vector<std::pair<double, double>> profile;  // (s, surface z) of every non-empty column
};

/// Measure the repose angle of a heap of spheres (centres `x`, radii `r`).
/// Empty columns count as surface at the floor. Throws RunError when the toe-to-crest height is
/// under two particle diameters (a flat bed: no heap to measure).
ReposeMeasurement measure_repose_angle(const std::vector<Eigen::Vector3d>& x,
                                       const std::vector<double>& r, const ReposeOptions& opt);

/// SVG picture of a measurement: the surface profile (column tops), the fitting band and the
/// fitted line over the columns it used, titled with the angle and R² (written atomically).
void write_repose_profile_svg(const std::filesystem::path& path, const ReposeMeasurement& m,
                              const std::string& title);

/// Mean and sample standard deviation of several measured angles (several seeds).
std::pair<double, double> mean_and_spread(const std::vector<double>& values);

}  // namespace auger::dem
