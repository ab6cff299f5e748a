#pragma once
// Line plots as SVG, for engineers' reports (torque against time, ANOVA Pareto charts, ...).
#include <filesystem>
#include <string>
#include <vector>

namespace auger::io {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
  bool markers = false;  // points instead of a line
};

struct Plot {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;
};

/// One plot per file, written atomically; axes with "nice" ticks, legend, grid. Each series is
/// one SVG <path> (a line broken at non-finite points, or a circle per point for markers).
void write_svg_plot(const std::filesystem::path& path, const Plot& plot);

/// Horizontal bar chart (Pareto chart of effects): labels, values, optional reference line.
/// Bars are drawn top to bottom in the order given (sort them for a Pareto chart); a value may be
/// negative. The reference line (e.g. the t limit) is drawn when it is non-zero or labelled.
void write_svg_bars(const std::filesystem::path& path, const std::string& title,
                    const std::vector<std::string>& labels, const std::vector<double>& values,
                    double reference_line = 0.0, const std::string& reference_label = "");

/// "Nice" tick values covering [lo, hi] with at most about `max_ticks` ticks: steps of 1, 2 or 5
/// times a power of ten, first tick <= lo, last >= hi (Heckbert, "Nice numbers for graph
/// labels", Graphics Gems, 1990). A degenerate range is widened around its value.
std::vector<double> nice_ticks(double lo, double hi, int max_ticks = 6);

/// Tick label with as many decimals as the step needs ("0.25", "100"), or %g when the numbers are
/// very large or very small; no "-0" at the origin. (Also used by coupling's blade maps.)
std::string tick_label(double value, double step);

}  // namespace auger::io
