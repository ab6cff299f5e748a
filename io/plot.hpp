#pragma once
// Line plots as SVG, for engineers' reports (torque against time, ANOVA Pareto charts, ...).
#include <filesystem>
#include <string>
#include <vector>

namespace auger::io {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
  bool markers = false;   // points instead of a line
};

struct Plot {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;
};

/// One plot per file, written atomically; axes with "nice" ticks, legend, grid.
void write_svg_plot(const std::filesystem::path& path, const Plot& plot);

/// Horizontal bar chart (Pareto chart of effects): labels, values, optional reference line.
void write_svg_bars(const std::filesystem::path& path, const std::string& title,
                    const std::vector<std::string>& labels, const std::vector<double>& values,
                    double reference_line = 0.0, const std::string& reference_label = "");

}  // namespace auger::io
