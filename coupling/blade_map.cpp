// SVG maps of blade fields on the unrolled helicoid (see blade_map.hpp). Hand-written SVG 1.1 like
// io/plot.cpp: small, diffable, opens in any browser.
#include "coupling/blade_map.hpp"

#include <fmt/format.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "core/error.hpp"
#include "core/files.hpp"
#include "io/plot.hpp"
#include "io/xml.hpp"
#include "meshes/helicoid.hpp"

namespace auger::coupling {
namespace {

// Page layout in SVG user units (px).
constexpr double kWidthPx = 1000.0;
constexpr double kMarginLeftPx = 80.0;
constexpr double kMarginRightPx = 170.0;  // colour bar and its labels
constexpr double kHeaderPx = 92.0;        // title, subtitle, peak line
constexpr double kPanelTitlePx = 22.0;
constexpr double kPanelGapPx = 14.0;
constexpr double kSinglePanelPx = 340.0;
constexpr double kMultiPanelPx = 170.0;
constexpr double kFooterPx = 56.0;  // x tick labels and axis label
constexpr double kColourBarWidthPx = 18.0;
constexpr double kColourBarGapPx = 24.0;
constexpr double kFontPx = 13.0;
constexpr double kTitleFontPx = 17.0;
constexpr double kMarkerRadiusPx = 7.0;
constexpr double kCharWidthPx = 7.2;
constexpr int kMaxTicks = 9;

// ColorBrewer YlOrRd (9 classes): light = harmless, dark red = critical.
constexpr const char* kRamp[] = {"#ffffcc", "#ffeda0", "#fed976", "#feb24c", "#fd8d3c",
                                 "#fc4e2a", "#e31a1c", "#bd0026", "#800026"};
constexpr int kRampSize = sizeof(kRamp) / sizeof(kRamp[0]);

struct Rgb {
  double r, g, b;
};
Rgb parse_hex(const char* hex) {
  const unsigned v = unsigned(std::stoul(std::string(hex + 1), nullptr, 16));
  return {double((v >> 16) & 0xff), double((v >> 8) & 0xff), double(v & 0xff)};
}

/// Colour of t ∈ [0, 1] along the ramp (0 = lightest), linear between the classes.
std::string ramp_colour(double t) {
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0);
  const double u = t * (kRampSize - 1);
  const int i = std::min(int(u), kRampSize - 2);
  const double f = u - i;
  const Rgb a = parse_hex(kRamp[i]), b = parse_hex(kRamp[i + 1]);
  return fmt::format("#{:02x}{:02x}{:02x}", int(std::lround(a.r + f * (b.r - a.r))),
                     int(std::lround(a.g + f * (b.g - a.g))),
                     int(std::lround(a.b + f * (b.b - a.b))));
}

std::string text(double x, double y, const std::string& s, const char* anchor,
                 double size = kFontPx, const std::string& extra = "") {
  return fmt::format(
      "<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"{}\" font-size=\"{:.0f}\"{}>{}</text>\n", x, y,
      anchor, size, extra, io::xml_escaped(s));
}

/// Value with four significant digits (no exponent for ordinary magnitudes).
std::string value_text(double v) { return fmt::format("{:.4g}", v); }

std::vector<double> ticks_within(double lo, double hi) {
  std::vector<double> out;
  for (double t : io::nice_ticks(lo, hi, kMaxTicks))
    if (t >= lo - 1e-9 * (hi - lo) && t <= hi + 1e-9 * (hi - lo)) out.push_back(t);
  return out;
}

void check_map(const std::filesystem::path& path, const BladeMap& map) {
  const std::string file = path.string();
  auto bad = [&](const std::string& what) {
    throw InputError(fmt::format("blade map {}: {}", file, what));
  };
  if (map.panels.empty()) bad("no panels: expected at least one");
  if (map.patches.empty()) bad("no patches: expected at least one field value to draw");
  if (!(std::isfinite(map.x_lo) && std::isfinite(map.x_hi) && map.x_hi > map.x_lo))
    bad(fmt::format("x range [{}, {}]: expected finite with x_hi > x_lo", map.x_lo, map.x_hi));
  if (!(map.x_display_scale > 0 && std::isfinite(map.x_display_scale)))
    bad(fmt::format("x_display_scale = {}: expected a positive number", map.x_display_scale));
  if (!(map.value_display_scale > 0 && std::isfinite(map.value_display_scale)))
    bad(fmt::format("value_display_scale = {}: expected a positive number",
                    map.value_display_scale));
  for (std::size_t k = 0; k < map.panels.size(); ++k) {
    const MapPanel& p = map.panels[k];
    if (!(std::isfinite(p.y_lo) && std::isfinite(p.y_hi) && p.y_hi > p.y_lo))
      bad(fmt::format("panel {} y range [{}, {}]: expected finite with y_hi > y_lo", k, p.y_lo,
                      p.y_hi));
    if (!(p.y_display_scale > 0 && std::isfinite(p.y_display_scale)))
      bad(fmt::format("panel {} y_display_scale = {}: expected a positive number", k,
                      p.y_display_scale));
  }
  for (std::size_t i = 0; i < map.patches.size(); ++i) {
    const MapPatch& q = map.patches[i];
    if (q.panel < 0 || std::size_t(q.panel) >= map.panels.size())
      bad(fmt::format("patch {}: panel {}: expected 0..{}", i, q.panel, map.panels.size() - 1));
    if (q.corners.size() < 3)
      bad(fmt::format("patch {}: {} corners: expected at least 3", i, q.corners.size()));
    if (!std::isfinite(q.value))
      bad(fmt::format("patch {}: value {}: expected a finite number", i, q.value));
    bool finite = q.mark.allFinite() && q.at_m.allFinite();
    for (const auto& c : q.corners) finite = finite && c.allFinite();
    if (!finite)
      bad(fmt::format("patch {}: non-finite corner, mark or position: expected finite coordinates",
                      i));
  }
  if (std::isfinite(map.colour_lo) && std::isfinite(map.colour_hi) &&
      !(map.colour_hi > map.colour_lo))
    bad(fmt::format("colour range [{}, {}]: expected colour_hi > colour_lo", map.colour_lo,
                    map.colour_hi));
}

}  // namespace

HelixPoint helix_coordinates(const Eigen::Vector3d& x, double pitch_m) {
  const Eigen::Vector3d q = meshes::HelixChart::of_pitch(pitch_m > 0 ? pitch_m : 0.0).pull_back(x);
  return {q[0], q[1], q[2]};
}

std::size_t critical_patch(const BladeMap& map) {
  if (map.patches.empty())
    throw InputError("blade map: no patches: expected at least one field value");
  std::size_t best = 0;
  for (std::size_t i = 0; i < map.patches.size(); ++i) {
    const double v = map.patches[i].value;
    if (!std::isfinite(v))
      throw InputError(
          fmt::format("blade map: patch {}: value {}: expected a finite number", i, v));
    if (map.mark_minimum ? v < map.patches[best].value : v > map.patches[best].value) best = i;
  }
  return best;
}

MapPeak write_blade_map(const std::filesystem::path& path, const BladeMap& map) {
  check_map(path, map);
  const std::size_t n_panels = map.panels.size();
  const double panel_h = n_panels == 1 ? kSinglePanelPx : kMultiPanelPx;
  const double left = kMarginLeftPx, right = kWidthPx - kMarginRightPx;
  std::vector<double> top(n_panels);
  double y = kHeaderPx;
  for (std::size_t k = 0; k < n_panels; ++k) {
    y += kPanelTitlePx;
    top[k] = y;
    y += panel_h + (k + 1 < n_panels ? kPanelGapPx : 0.0);
  }
  const double plot_bottom = y;
  const double height = plot_bottom + kFooterPx;
  auto px = [&](double xv) {
    return left + (xv - map.x_lo) / (map.x_hi - map.x_lo) * (right - left);
  };
  auto py = [&](int panel, double yv) {
    const MapPanel& p = map.panels[std::size_t(panel)];
    return top[std::size_t(panel)] + (p.y_hi - yv) / (p.y_hi - p.y_lo) * panel_h;
  };

  // Colour scale.
  double vmin = map.patches[0].value, vmax = vmin;
  for (const auto& q : map.patches) vmin = std::min(vmin, q.value), vmax = std::max(vmax, q.value);
  double c_lo = std::isfinite(map.colour_lo) ? map.colour_lo : vmin;
  double c_hi = std::isfinite(map.colour_hi) ? map.colour_hi : vmax;
  if (!(c_hi > c_lo)) {  // a constant field: centre it on the ramp
    const double pad = c_lo == 0 ? 1.0 : 0.1 * std::abs(c_lo);
    c_lo -= pad, c_hi += pad;
  }
  auto colour = [&](double v) {
    const double t = (v - c_lo) / (c_hi - c_lo);
    return ramp_colour(map.mark_minimum ? 1.0 - t : t);
  };

  const std::size_t crit = critical_patch(map);
  const MapPatch& cp = map.patches[crit];
  MapPeak peak;
  peak.patch = crit;
  peak.value = cp.value;
  peak.x_px = px(cp.mark.x());
  peak.y_px = py(cp.panel, cp.mark.y());
  const double r_mm = std::hypot(cp.at_m.x(), cp.at_m.y()) * 1e3;
  const std::string value_with_unit = value_text(cp.value * map.value_display_scale) +
                                      (map.value_unit.empty() ? "" : " " + map.value_unit);
  // No "-0" for a value that rounds to zero.
  const auto rounded = [](double v, int decimals) {
    const double unit = std::pow(10.0, -decimals);
    return std::abs(v) < 0.5 * unit ? 0.0 : v;
  };
  peak.label = fmt::format(
      "{} {} at r = {:.1f} mm, θ = {:.0f}°, z = {:.1f} mm{}", map.mark_minimum ? "min" : "max",
      value_with_unit, r_mm, rounded(cp.mark.x() * map.x_display_scale, 0),
      rounded(cp.at_m.z() * 1e3, 1),
      map.panels.size() > 1 ? " (" + map.panels[std::size_t(cp.panel)].title + ")" : "");

  std::string s = fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"{0:.0f}\" "
      "height=\"{1:.0f}\" "
      "viewBox=\"0 0 {0:.0f} {1:.0f}\" font-family=\"DejaVu Sans, Arial, sans-serif\" "
      "font-size=\"{2:.0f}\">\n"
      "<rect x=\"0\" y=\"0\" width=\"{0:.0f}\" height=\"{1:.0f}\" fill=\"white\"/>\n",
      kWidthPx, height, kFontPx);
  s += text(kWidthPx / 2, 26, map.title, "middle", kTitleFontPx, " font-weight=\"bold\"");
  if (!map.subtitle.empty()) s += text(kWidthPx / 2, 48, map.subtitle, "middle");
  s += text(kWidthPx / 2, 72, "● " + peak.label, "middle", kFontPx, " font-weight=\"bold\"");

  // Clip paths: nothing leaves its panel.
  s += "<defs>\n";
  for (std::size_t k = 0; k < n_panels; ++k)
    s += fmt::format(
        "<clipPath id=\"clip-{}\"><rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" "
        "height=\"{:.2f}\"/>"
        "</clipPath>\n",
        k, left, top[k], right - left, panel_h);
  // Colour-bar gradient, critical end at the top.
  s += "<linearGradient id=\"ramp\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">\n";
  for (int i = 0; i < kRampSize; ++i) {
    const int j = map.mark_minimum ? kRampSize - 1 - i : i;
    s += fmt::format("<stop offset=\"{:.4f}\" stop-color=\"{}\"/>\n", double(i) / (kRampSize - 1),
                     kRamp[j]);
  }
  s += "</linearGradient>\n</defs>\n";

  // Patches, least critical first so the critical one lies on top.
  std::vector<std::size_t> order(map.patches.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return map.mark_minimum ? map.patches[a].value > map.patches[b].value
                            : map.patches[a].value < map.patches[b].value;
  });
  std::vector<std::string> layer(n_panels);
  for (const std::size_t i : order) {
    const MapPatch& q = map.patches[i];
    std::string d;
    for (std::size_t c = 0; c < q.corners.size(); ++c)
      d += fmt::format("{}{:.2f} {:.2f}", c == 0 ? "M" : " L", px(q.corners[c].x()),
                       py(q.panel, q.corners[c].y()));
    const std::string fill = colour(q.value);
    layer[std::size_t(q.panel)] += fmt::format(
        "<path d=\"{}Z\" fill=\"{}\" stroke=\"{}\" stroke-width=\"0.4\"/>\n", d, fill, fill);
  }

  const std::vector<double> xt =
      ticks_within(map.x_lo * map.x_display_scale, map.x_hi * map.x_display_scale);
  const double x_step = xt.size() > 1 ? xt[1] - xt[0] : 1.0;
  for (std::size_t k = 0; k < n_panels; ++k) {
    const MapPanel& p = map.panels[k];
    const double bottom = top[k] + panel_h;
    s += text(left, top[k] - 6, p.title, "start", kFontPx, " font-style=\"italic\"");
    s += fmt::format(
        "<rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" fill=\"#f4f4f4\"/>\n",
        left, top[k], right - left, panel_h);
    s += fmt::format("<g clip-path=\"url(#clip-{})\">\n{}</g>\n", k, layer[k]);
    // Axes: θ grid lines on every panel, labels under the last one; y ticks per panel.
    for (double t : xt) {
      const double x = px(t / map.x_display_scale);
      s += fmt::format(
          "<line x1=\"{0:.2f}\" y1=\"{1:.2f}\" x2=\"{0:.2f}\" y2=\"{2:.2f}\" stroke=\"black\" "
          "stroke-opacity=\"0.25\"/>\n",
          x, top[k], bottom + 4);
      if (k + 1 == n_panels)
        s += text(x, bottom + 4 + kFontPx + 2, io::tick_label(t, x_step), "middle");
    }
    const std::vector<double> yt =
        ticks_within(p.y_lo * p.y_display_scale, p.y_hi * p.y_display_scale);
    const double y_step = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
    for (double t : yt) {
      const double yy = py(int(k), t / p.y_display_scale);
      s += fmt::format(
          "<line x1=\"{1:.2f}\" y1=\"{0:.2f}\" x2=\"{2:.2f}\" y2=\"{0:.2f}\" stroke=\"black\"/>\n",
          yy, left - 5, left);
      s += text(left - 8, yy + kFontPx * 0.35, io::tick_label(t, y_step), "end");
    }
    s += text(22, top[k] + panel_h / 2, p.y_label, "middle", kFontPx,
              fmt::format(" transform=\"rotate(-90 22 {:.1f})\"", top[k] + panel_h / 2));
    s += fmt::format(
        "<rect id=\"frame-{}\" x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" "
        "fill=\"none\" stroke=\"black\"/>\n",
        k, left, top[k], right - left, panel_h);
  }
  s += text((left + right) / 2, plot_bottom + 44, map.x_label, "middle");

  // The critical patch outlined, its point marked and labelled.
  {
    std::string d;
    for (std::size_t c = 0; c < cp.corners.size(); ++c)
      d += fmt::format("{}{:.2f} {:.2f}", c == 0 ? "M" : " L", px(cp.corners[c].x()),
                       py(cp.panel, cp.corners[c].y()));
    s += fmt::format(
        "<path id=\"peak-patch\" d=\"{}Z\" fill=\"none\" stroke=\"black\" stroke-width=\"1.5\" "
        "clip-path=\"url(#clip-{})\"/>\n",
        d, cp.panel);
    s += fmt::format(
        "<circle id=\"peak\" cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"{:.1f}\" fill=\"none\" "
        "stroke=\"white\" "
        "stroke-width=\"4\"/>\n",
        peak.x_px, peak.y_px, kMarkerRadiusPx);
    s += fmt::format(
        "<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"{:.1f}\" fill=\"none\" stroke=\"#1f3fbf\" "
        "stroke-width=\"2\"/>\n",
        peak.x_px, peak.y_px, kMarkerRadiusPx);
    const std::string short_label =
        fmt::format("{} {}", map.mark_minimum ? "min" : "max", value_with_unit);
    const double w = kCharWidthPx * double(short_label.size());
    const bool to_left = peak.x_px + kMarkerRadiusPx + 6 + w > right;
    const double tx = to_left ? peak.x_px - kMarkerRadiusPx - 6 : peak.x_px + kMarkerRadiusPx + 6;
    const double ty = std::max(top[std::size_t(cp.panel)] + kFontPx, peak.y_px - kMarkerRadiusPx);
    s += text(tx, ty, short_label, to_left ? "end" : "start", kFontPx,
              " font-weight=\"bold\" fill=\"#1f3fbf\" stroke=\"white\" stroke-width=\"3\" "
              "paint-order=\"stroke\"");
  }

  // Colour bar over the full plot height.
  {
    const double bx = right + kColourBarGapPx, b_top = top.front(), b_bot = plot_bottom;
    s += fmt::format(
        "<rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" fill=\"url(#ramp)\" "
        "stroke=\"black\"/>\n",
        bx, b_top, kColourBarWidthPx, b_bot - b_top);
    const double lo = c_lo * map.value_display_scale, hi = c_hi * map.value_display_scale;
    const std::vector<double> vt = ticks_within(lo, hi);
    const double v_step = vt.size() > 1 ? vt[1] - vt[0] : 1.0;
    for (double t : vt) {
      const double yy = b_bot - (t - lo) / (hi - lo) * (b_bot - b_top);
      s += fmt::format(
          "<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"black\"/>\n",
          bx + kColourBarWidthPx, yy, bx + kColourBarWidthPx + 5, yy);
      s +=
          text(bx + kColourBarWidthPx + 8, yy + kFontPx * 0.35, io::tick_label(t, v_step), "start");
    }
    const double cx = bx + kColourBarWidthPx + 62, cy = (b_top + b_bot) / 2;
    s += text(cx, cy, map.value_label, "middle", kFontPx,
              fmt::format(" transform=\"rotate(-90 {:.1f} {:.1f})\"", cx, cy));
    if (vmax * map.value_display_scale > hi + 1e-12 * std::abs(hi) ||
        vmin * map.value_display_scale < lo - 1e-12 * std::abs(lo))
      s += text(bx, b_bot + 20, "values beyond the bar: end colour", "start", 11);
  }
  s += "</svg>\n";
  write_file_atomic(path, s);
  return peak;
}

}  // namespace auger::coupling
