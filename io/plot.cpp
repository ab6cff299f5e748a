// SVG plots for reports: hand-written SVG 1.1 (no plotting library), so the files are small,
// diffable and open in any browser.
#include "io/plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "core/files.hpp"
#include "io/xml.hpp"

namespace auger::io {
namespace fs = std::filesystem;

namespace {

// Page layout in SVG user units (px).
constexpr double kWidthPx = 800.0;
constexpr double kHeightPx = 500.0;
constexpr double kMarginLeftPx = 80.0;
constexpr double kMarginRightPx = 24.0;
constexpr double kMarginTopPx = 48.0;
constexpr double kMarginBottomPx = 64.0;
constexpr double kFontPx = 13.0;
constexpr double kTitleFontPx = 16.0;
constexpr double kCharWidthPx = 7.2;  // average sans-serif glyph at kFontPx, for layout estimates
constexpr double kMarkerRadiusPx = 3.5;
constexpr double kLineWidthPx = 1.8;
constexpr double kBarHeightPx = 22.0;
constexpr double kBarGapPx = 8.0;
// Upper bound handed to nice_ticks; its loose labelling gives about 4 to 9 ticks.
constexpr int kMaxTicks = 9;

// Tableau 10: distinguishable, and still readable when printed in grey.
constexpr const char* kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                    "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
constexpr std::size_t kPaletteSize = sizeof(kPalette) / sizeof(kPalette[0]);

/// Heckbert's nice number: 1, 2, 5 or 10 times a power of ten near `x`.
double nice_number(double x, bool round) {
  const double exponent = std::floor(std::log10(x));
  const double fraction = x / std::pow(10.0, exponent);
  double nice = 10.0;
  if (round) {
    nice = fraction < 1.5 ? 1.0 : fraction < 3.0 ? 2.0 : fraction < 7.0 ? 5.0 : 10.0;
  } else {
    nice = fraction <= 1.0 ? 1.0 : fraction <= 2.0 ? 2.0 : fraction <= 5.0 ? 5.0 : 10.0;
  }
  return nice * std::pow(10.0, exponent);
}

struct Axis {
  std::vector<double> ticks;
  double lo() const { return ticks.front(); }
  double hi() const { return ticks.back(); }
  double step() const { return ticks.size() > 1 ? ticks[1] - ticks[0] : 1.0; }
};

/// Linear map from data to pixels.
struct Scale {
  double data_lo, data_hi, px_lo, px_hi;
  double operator()(double v) const {
    return px_lo + (v - data_lo) / (data_hi - data_lo) * (px_hi - px_lo);
  }
};

std::string svg_header(double width, double height) {
  return fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"{0:.0f}\" "
      "height=\"{1:.0f}\" "
      "viewBox=\"0 0 {0:.0f} {1:.0f}\" font-family=\"DejaVu Sans, Arial, sans-serif\" "
      "font-size=\"{2:.0f}\">\n"
      "<rect x=\"0\" y=\"0\" width=\"{0:.0f}\" height=\"{1:.0f}\" fill=\"white\"/>\n",
      width, height, kFontPx);
}

std::string svg_text(double x, double y, const std::string& text, const char* anchor,
                     double size = kFontPx, const std::string& extra = "") {
  return fmt::format(
      "<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"{}\" font-size=\"{:.0f}\"{}>{}</text>\n", x, y,
      anchor, size, extra, xml_escaped(text));
}

/// Vertical grid lines and labels of an x axis along the bottom of the plot area.
std::string x_axis(const Axis& axis, const Scale& sx, double top, double bottom) {
  std::string s = "<g class=\"x-axis\">\n";
  for (double t : axis.ticks) {
    const double x = sx(t);
    s += fmt::format(
        "<line x1=\"{0:.2f}\" y1=\"{1:.2f}\" x2=\"{0:.2f}\" y2=\"{2:.2f}\" stroke=\"#dddddd\"/>\n",
        x, top, bottom);
    s += fmt::format(
        "<line x1=\"{0:.2f}\" y1=\"{1:.2f}\" x2=\"{0:.2f}\" y2=\"{2:.2f}\" stroke=\"black\"/>\n", x,
        bottom, bottom + 5.0);
    s += svg_text(x, bottom + 5.0 + kFontPx + 2.0, tick_label(t, axis.step()), "middle");
  }
  return s + "</g>\n";
}

std::string y_axis(const Axis& axis, const Scale& sy, double left, double right) {
  std::string s = "<g class=\"y-axis\">\n";
  for (double t : axis.ticks) {
    const double y = sy(t);
    s += fmt::format(
        "<line x1=\"{1:.2f}\" y1=\"{0:.2f}\" x2=\"{2:.2f}\" y2=\"{0:.2f}\" stroke=\"#dddddd\"/>\n",
        y, left, right);
    s += fmt::format(
        "<line x1=\"{1:.2f}\" y1=\"{0:.2f}\" x2=\"{2:.2f}\" y2=\"{0:.2f}\" stroke=\"black\"/>\n", y,
        left - 5.0, left);
    s += svg_text(left - 8.0, y + kFontPx * 0.35, tick_label(t, axis.step()), "end");
  }
  return s + "</g>\n";
}

std::string frame(double left, double top, double right, double bottom) {
  return fmt::format(
      "<rect class=\"frame\" x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" "
      "fill=\"none\" stroke=\"black\"/>\n",
      left, top, right - left, bottom - top);
}

double text_width_px(const std::string& text) {
  return kCharWidthPx * static_cast<double>(text.size());
}

}  // namespace

std::string tick_label(double value, double step) {
  if (std::abs(value) < step * 1e-9) value = 0.0;  // no "-0" or "1e-17" at the origin
  const double magnitude = std::max(std::abs(value), step);
  if (magnitude >= 1e6 || step < 1e-4) return fmt::format("{:g}", value);
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  return fmt::format("{:.{}f}", value, decimals);
}

std::vector<double> nice_ticks(double lo, double hi, int max_ticks) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    lo = 0.0;
    hi = 1.0;
  }
  if (lo > hi) std::swap(lo, hi);
  if (hi - lo <= 1e-12 * std::max(std::abs(lo), std::abs(hi))) {
    // One value: a range of ±10 % around it (±1 around zero).
    const double pad = lo == 0.0 ? 1.0 : 0.1 * std::abs(lo);
    lo -= pad;
    hi += pad;
  }
  max_ticks = std::max(max_ticks, 2);
  const double range = nice_number(hi - lo, false);
  const double step = nice_number(range / (max_ticks - 1), true);
  const double first = std::floor(lo / step + 1e-9) * step;
  const double last = std::ceil(hi / step - 1e-9) * step;
  std::vector<double> ticks;
  const int count = static_cast<int>(std::lround((last - first) / step));
  for (int i = 0; i <= count; ++i) {
    double t = first + i * step;
    if (std::abs(t) < step * 1e-9) t = 0.0;
    ticks.push_back(t);
  }
  return ticks;
}

void write_svg_plot(const fs::path& path, const Plot& plot) {
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo;
  double y_lo = x_lo, y_hi = -x_lo;
  for (const PlotSeries& s : plot.series) {
    if (s.x.size() != s.y.size()) {
      throw RunError(
          fmt::format("{}: series '{}' has {} x and {} y values, expected as many of each",
                      path.string(), s.label, s.x.size(), s.y.size()));
    }
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x_lo = std::min(x_lo, s.x[i]);
      x_hi = std::max(x_hi, s.x[i]);
      y_lo = std::min(y_lo, s.y[i]);
      y_hi = std::max(y_hi, s.y[i]);
    }
  }
  const Axis ax{nice_ticks(x_lo, x_hi, kMaxTicks)};
  const Axis ay{nice_ticks(y_lo, y_hi, kMaxTicks)};
  const double left = kMarginLeftPx, right = kWidthPx - kMarginRightPx;
  const double top = kMarginTopPx, bottom = kHeightPx - kMarginBottomPx;
  const Scale sx{ax.lo(), ax.hi(), left, right};
  const Scale sy{ay.lo(), ay.hi(), bottom, top};

  std::string svg = svg_header(kWidthPx, kHeightPx);
  svg += svg_text(kWidthPx / 2, kMarginTopPx / 2 + kTitleFontPx * 0.35, plot.title, "middle",
                  kTitleFontPx, " font-weight=\"bold\"");
  svg += x_axis(ax, sx, top, bottom);
  svg += y_axis(ay, sy, left, right);
  svg += frame(left, top, right, bottom);
  svg += svg_text((left + right) / 2, kHeightPx - 14.0, plot.x_label, "middle");
  svg += svg_text(
      0, 0, plot.y_label, "middle", kFontPx,
      fmt::format(" transform=\"translate({:.1f},{:.1f}) rotate(-90)\"", 20.0, (top + bottom) / 2));

  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const PlotSeries& s = plot.series[k];
    const char* color = kPalette[k % kPaletteSize];
    std::string d;
    bool pen_down = false;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        pen_down = false;  // a gap in the line where the data has one
        continue;
      }
      const double x = sx(s.x[i]), y = sy(s.y[i]);
      if (s.markers) {
        // A circle as two arcs, so all markers of a series are one path.
        d += fmt::format(
            "M{:.2f},{:.2f}a{r:.2f},{r:.2f} 0 1,0 {d:.2f},0a{r:.2f},{r:.2f} 0 1,0 {md:.2f},0",
            x - kMarkerRadiusPx, y, fmt::arg("r", kMarkerRadiusPx),
            fmt::arg("d", 2 * kMarkerRadiusPx), fmt::arg("md", -2 * kMarkerRadiusPx));
      } else {
        d += fmt::format("{}{:.2f},{:.2f}", pen_down ? "L" : "M", x, y);
        pen_down = true;
      }
    }
    if (s.markers) {
      svg += fmt::format(
          "<path class=\"series\" d=\"{}\" fill=\"{}\" stroke=\"none\"><title>{}</title></path>\n",
          d, color, xml_escaped(s.label));
    } else {
      svg += fmt::format(
          "<path class=\"series\" d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{:.1f}\" "
          "stroke-linejoin=\"round\"><title>{}</title></path>\n",
          d, color, kLineWidthPx, xml_escaped(s.label));
    }
  }

  // Legend in the top-right corner of the plot area, for the labelled series.
  std::vector<std::size_t> labelled;
  double widest = 0.0;
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    if (plot.series[k].label.empty()) continue;
    labelled.push_back(k);
    widest = std::max(widest, text_width_px(plot.series[k].label));
  }
  if (!labelled.empty()) {
    const double row = kFontPx + 6.0;
    const double w = widest + 44.0, h = row * static_cast<double>(labelled.size()) + 8.0;
    const double x0 = right - w - 8.0, y0 = top + 8.0;
    svg += "<g class=\"legend\">\n";
    svg += fmt::format(
        "<rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" fill=\"white\" "
        "fill-opacity=\"0.85\" stroke=\"#999999\"/>\n",
        x0, y0, w, h);
    for (std::size_t j = 0; j < labelled.size(); ++j) {
      const PlotSeries& s = plot.series[labelled[j]];
      const char* color = kPalette[labelled[j] % kPaletteSize];
      const double y = y0 + 4.0 + row * (static_cast<double>(j) + 0.5);
      if (s.markers) {
        svg += fmt::format("<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"{:.1f}\" fill=\"{}\"/>\n",
                           x0 + 18.0, y, kMarkerRadiusPx, color);
      } else {
        svg += fmt::format(
            "<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"{}\" "
            "stroke-width=\"{:.1f}\"/>\n",
            x0 + 8.0, y, x0 + 28.0, y, color, kLineWidthPx);
      }
      svg += svg_text(x0 + 36.0, y + kFontPx * 0.35, s.label, "start");
    }
    svg += "</g>\n";
  }
  svg += "</svg>\n";
  write_file_atomic(path, svg);
}

void write_svg_bars(const fs::path& path, const std::string& title,
                    const std::vector<std::string>& labels, const std::vector<double>& values,
                    double reference_line, const std::string& reference_label) {
  if (labels.size() != values.size()) {
    throw RunError(fmt::format("{}: {} labels and {} values, expected as many of each",
                               path.string(), labels.size(), values.size()));
  }
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      throw RunError(fmt::format("{}: bar '{}' = {}: expected a finite value", path.string(),
                                 labels[i], values[i]));
    }
  }
  const bool draw_reference =
      std::isfinite(reference_line) && (reference_line != 0.0 || !reference_label.empty());
  // The value axis always holds zero (bars start there) and the reference line.
  double lo = 0.0, hi = 0.0;
  for (double v : values) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (draw_reference) {
    lo = std::min(lo, reference_line);
    hi = std::max(hi, reference_line);
  }
  const Axis ax{nice_ticks(lo, hi, kMaxTicks)};

  double widest = 0.0;
  for (const auto& l : labels) widest = std::max(widest, text_width_px(l));
  const double left = std::clamp(widest + 20.0, kMarginLeftPx, kWidthPx / 2);
  const double right = kWidthPx - kMarginRightPx;
  const double top = kMarginTopPx + (draw_reference ? kFontPx + 6.0 : 0.0);
  const double bars_px =
      static_cast<double>(std::max<std::size_t>(values.size(), 1)) * (kBarHeightPx + kBarGapPx) +
      kBarGapPx;
  const double bottom = top + bars_px;
  const double height = bottom + kMarginBottomPx - 20.0;
  const Scale sx{ax.lo(), ax.hi(), left, right};

  std::string svg = svg_header(kWidthPx, height);
  svg += svg_text(kWidthPx / 2, kMarginTopPx / 2 + kTitleFontPx * 0.35, title, "middle",
                  kTitleFontPx, " font-weight=\"bold\"");
  svg += x_axis(ax, sx, top, bottom);
  const double zero = sx(0.0);
  // Drawing order: bars, zero line, reference line over the bars, then the numbers on top.
  std::string numbers;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double y = top + kBarGapPx + static_cast<double>(i) * (kBarHeightPx + kBarGapPx);
    const double end = sx(values[i]);
    const double x = std::min(zero, end), w = std::abs(end - zero);
    svg += fmt::format(
        "<rect class=\"bar\" x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" "
        "fill=\"{}\">"
        "<title>{}: {:g}</title></rect>\n",
        x, y, w, kBarHeightPx, kPalette[0], xml_escaped(labels[i]), values[i]);
    svg += svg_text(left - 8.0, y + kBarHeightPx / 2 + kFontPx * 0.35, labels[i], "end");
    // The value beside the bar's end, inside the plot when the bar reaches the edge.
    const bool negative = values[i] < 0.0;
    const std::string value_text = fmt::format("{:.4g}", values[i]);
    double tx = negative ? end - 4.0 : end + 4.0;
    const char* anchor = negative ? "end" : "start";
    if (!negative && tx + text_width_px(value_text) > right) {
      tx = end - 4.0;
      anchor = "end";
    }
    // A white halo keeps the number readable where it crosses the reference line or the grid.
    numbers +=
        svg_text(tx, y + kBarHeightPx / 2 + kFontPx * 0.35, value_text, anchor, kFontPx - 1.0,
                 " fill=\"#333333\" stroke=\"white\" stroke-width=\"3\" paint-order=\"stroke\"");
  }
  svg += fmt::format(
      "<line x1=\"{0:.2f}\" y1=\"{1:.2f}\" x2=\"{0:.2f}\" y2=\"{2:.2f}\" stroke=\"black\"/>\n",
      zero, top, bottom);
  if (draw_reference) {
    const double x = sx(reference_line);
    svg += fmt::format(
        "<line class=\"reference\" x1=\"{0:.2f}\" y1=\"{1:.2f}\" x2=\"{0:.2f}\" y2=\"{2:.2f}\" "
        "stroke=\"#d62728\" stroke-width=\"1.5\" stroke-dasharray=\"6,4\"/>\n",
        x, top, bottom);
    const std::string text = reference_label.empty()
                                 ? fmt::format("{:.4g}", reference_line)
                                 : fmt::format("{} = {:.4g}", reference_label, reference_line);
    svg += svg_text(x, top - 5.0, text, "middle", kFontPx - 1.0, " fill=\"#d62728\"");
  }
  svg += numbers;
  svg += frame(left, top, right, bottom);
  svg += "</svg>\n";
  write_file_atomic(path, svg);
}

}  // namespace auger::io
