// SVG plots: nice ticks against Heckbert's worked cases and their invariants; the files are
// well-formed XML with one path per series and one bar per value.
#include <gtest/gtest.h>

#include <boost/property_tree/ptree.hpp>
#include <boost/property_tree/xml_parser.hpp>
#include <cmath>
#include <random>
#include <sstream>

#include "core/error.hpp"
#include "core/files.hpp"
#include "io/plot.hpp"
#include "support_io.hpp"

namespace fs = std::filesystem;
namespace pt = boost::property_tree;
using auger::RunError;
using namespace auger::io;
using auger::io::testing::file_names;
using auger::io::testing::message_of;

namespace {
class Svg : public auger::io::testing::ScratchDir {};

/// Parse (throws on malformed XML) and collect every element named `name`, depth first.
void collect(const pt::ptree& tree, const std::string& name, std::vector<pt::ptree>& out) {
  for (const auto& [key, child] : tree) {
    if (key == name) out.push_back(child);
    if (key != "<xmlattr>") collect(child, name, out);
  }
}

pt::ptree parse(const fs::path& p) {
  pt::ptree tree;
  std::istringstream in(auger::read_file(p));
  pt::read_xml(in, tree);
  return tree;
}

std::vector<pt::ptree> elements(const pt::ptree& tree, const std::string& name) {
  std::vector<pt::ptree> out;
  collect(tree, name, out);
  return out;
}

std::vector<std::string> texts(const pt::ptree& tree) {
  std::vector<std::string> out;
  for (const auto& t : elements(tree, "text")) out.push_back(t.data());
  return out;
}

/// A numeric attribute (read as text: ptree's get<double> trips -Wmaybe-uninitialized under
/// sanitizers).
double number(const pt::ptree& element, const std::string& key) {
  return std::stod(element.get<std::string>(key));
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}
}  // namespace

TEST(NiceTicks, HeckbertCases) {
  EXPECT_EQ(nice_ticks(0, 10, 6), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(nice_ticks(-3.2, 47, 6), (std::vector<double>{-20, 0, 20, 40, 60}));
  const auto t = nice_ticks(0.13, 0.87, 6);
  ASSERT_EQ(t.size(), 6u);
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(t[i], 0.2 * static_cast<double>(i), 1e-12);
  EXPECT_EQ(nice_ticks(30, 102.6, 7), (std::vector<double>{20, 40, 60, 80, 100, 120}));
  // A single value is widened around it; reversed bounds are swapped.
  const auto one = nice_ticks(5, 5, 6);
  EXPECT_LE(one.front(), 4.5);
  EXPECT_GE(one.back(), 5.5);
  EXPECT_EQ(nice_ticks(10, 0, 6), nice_ticks(0, 10, 6));
  EXPECT_EQ(nice_ticks(0, 0, 6).front(), -1.0);
}

TEST(NiceTicks, InvariantsOverRandomRanges) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> centre(-1e3, 1e3), log_width(-4, 6);
  for (int trial = 0; trial < 2000; ++trial) {
    const double lo = centre(rng), hi = lo + std::pow(10.0, log_width(rng));
    const auto t = nice_ticks(lo, hi, 6);
    ASSERT_GE(t.size(), 2u);
    ASSERT_LE(t.size(), 12u) << lo << " " << hi;
    const double step = t[1] - t[0];
    const double slack =
        1e-9 * step + 1e-15 * (std::abs(lo) + std::abs(hi));  // rounding of lo/step
    EXPECT_LE(t.front(), lo + slack);
    EXPECT_GE(t.back(), hi - slack);
    // Step = 1, 2 or 5 × 10^k.
    const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-12));
    EXPECT_TRUE(std::abs(mantissa - 1) < 1e-6 || std::abs(mantissa - 2) < 1e-6 ||
                std::abs(mantissa - 5) < 1e-6 || std::abs(mantissa - 10) < 1e-6)
        << step;
    for (std::size_t i = 1; i < t.size(); ++i) ASSERT_NEAR(t[i] - t[i - 1], step, 1e-6 * step);
  }
}

TEST_F(Svg, LinePlotIsWellFormedWithOnePathPerSeries) {
  Plot plot;
  plot.title = "Torque <M> & speed";
  plot.x_label = "time t (s)";
  plot.y_label = "torque M (N·m)";
  PlotSeries line{"100 rpm", {}, {}, false}, gap{"200 rpm", {}, {}, false},
      pts{"measured", {}, {}, true};
  for (int i = 0; i <= 50; ++i) {
    const double t = 0.1 * i;
    line.x.push_back(t);
    line.y.push_back(30.0 * (1 - std::exp(-t)));
    gap.x.push_back(t);
    gap.y.push_back(i == 25 ? std::nan("") : 40.0 * (1 - std::exp(-2 * t)));
  }
  pts.x = {1, 2, 3, 4};
  pts.y = {20, 25, 27, 29};
  plot.series = {line, gap, pts};
  const fs::path p = dir / "plots" / "torque.svg";
  write_svg_plot(p, plot);
  const pt::ptree svg = parse(p);
  const auto paths = elements(svg, "path");
  ASSERT_EQ(paths.size(), 3u);
  for (const auto& path : paths) EXPECT_EQ(path.get<std::string>("<xmlattr>.class"), "series");
  const std::string d_gap = paths[1].get<std::string>("<xmlattr>.d");
  EXPECT_EQ(std::count(d_gap.begin(), d_gap.end(), 'M'), 2);  // the NaN breaks the line
  const std::string d_pts = paths[2].get<std::string>("<xmlattr>.d");
  EXPECT_EQ(std::count(d_pts.begin(), d_pts.end(), 'M'), 4);  // one circle per point
  const auto text = texts(svg);
  EXPECT_TRUE(contains(text, "Torque <M> & speed"));  // escaped on write, unescaped by the parser
  EXPECT_TRUE(contains(text, "time t (s)"));
  EXPECT_TRUE(contains(text, "torque M (N·m)"));
  for (const char* label : {"100 rpm", "200 rpm", "measured"})
    EXPECT_TRUE(contains(text, label)) << label;
  // y from 0 to 40 with nice ticks: 0, 5, ..., 40 or 0, 10, ..., 40.
  EXPECT_TRUE(contains(text, "0"));
  EXPECT_TRUE(contains(text, "40"));
  EXPECT_TRUE(contains(text, "5.0") || contains(text, "5"));  // x ticks
  EXPECT_EQ(elements(svg, "circle").size(), 1u);              // legend marker of the marker series
  EXPECT_EQ(file_names(p.parent_path()), std::vector<std::string>{"torque.svg"});
}

TEST_F(Svg, EmptyAndDegenerateDataStillGiveAValidPlot) {
  Plot plot;
  plot.title = "nothing yet";
  plot.series = {{"flat", {0, 1, 2}, {3, 3, 3}, false}, {"", {}, {}, false}};
  write_svg_plot(dir / "flat.svg", plot);
  const pt::ptree svg = parse(dir / "flat.svg");
  EXPECT_EQ(elements(svg, "path").size(), 2u);
  EXPECT_EQ(elements(svg, "g").size(),
            3u);  // x axis, y axis, legend (the unlabelled series has no entry)
  write_svg_plot(dir / "none.svg", Plot{});
  EXPECT_TRUE(elements(parse(dir / "none.svg"), "path").empty());
}

TEST_F(Svg, MismatchedSeriesIsRefusedAndLeavesNoFile) {
  Plot plot;
  plot.series = {{"bad", {1, 2, 3}, {1, 2}, false}};
  const std::string m = message_of<RunError>([&] { write_svg_plot(dir / "bad.svg", plot); });
  EXPECT_NE(m.find("series 'bad' has 3 x and 2 y values"), std::string::npos) << m;
  EXPECT_THROW(write_svg_bars(dir / "bars.svg", "t", {"a", "b"}, {1.0}), RunError);
  EXPECT_THROW(write_svg_bars(dir / "bars.svg", "t", {"a"}, {std::nan("")}), RunError);
  EXPECT_TRUE(file_names(dir).empty());
}

TEST_F(Svg, ParetoBarsWithReferenceLine) {
  // Table 12 style: standardised effects against a t limit.
  const std::vector<std::string> labels{"n", "v", "nv", "n^2"};
  const std::vector<double> values{32.5, 13.7, -5.3, 2.1};
  const fs::path p = dir / "pareto.svg";
  write_svg_bars(p, "Pareto chart of effects", labels, values, 2.571, "t limit");
  const pt::ptree svg = parse(p);
  std::vector<pt::ptree> bars;
  for (const auto& r : elements(svg, "rect")) {
    if (r.get<std::string>("<xmlattr>.class", "") == "bar") bars.push_back(r);
  }
  ASSERT_EQ(bars.size(), labels.size());
  // Bar lengths are proportional to |value| (one scale for all bars).
  const double w0 = number(bars[0], "<xmlattr>.width");
  for (std::size_t i = 0; i < bars.size(); ++i) {
    EXPECT_NEAR(number(bars[i], "<xmlattr>.width") / w0, std::abs(values[i]) / values[0], 2e-3)
        << labels[i];
  }
  // The negative bar lies left of the zero line, the others right of it.
  EXPECT_LT(number(bars[2], "<xmlattr>.x"), number(bars[0], "<xmlattr>.x"));
  const auto text = texts(svg);
  for (const auto& l : labels) EXPECT_TRUE(contains(text, l)) << l;
  EXPECT_TRUE(contains(text, "t limit = 2.571"));
  EXPECT_TRUE(contains(text, "32.5"));
  int reference = 0;
  for (const auto& l : elements(svg, "line"))
    reference += l.get<std::string>("<xmlattr>.class", "") == "reference";
  EXPECT_EQ(reference, 1);

  write_svg_bars(dir / "plain.svg", "no limit", {"a"}, {1.0});
  int none = 0;
  for (const auto& l : elements(parse(dir / "plain.svg"), "line"))
    none += l.get<std::string>("<xmlattr>.class", "") == "reference";
  EXPECT_EQ(none, 0);
}

TEST_F(Svg, TickLabelsHaveTheDecimalsTheStepNeedsAndNoNegativeZero) {
  Plot plot;
  PlotSeries s{"sine", {}, {}, false};
  for (int i = 0; i <= 100; ++i) {
    s.x.push_back(0.001 * i);
    s.y.push_back(std::sin(0.0628318 * i));
  }
  plot.series = {s};
  write_svg_plot(dir / "sine.svg", plot);
  const auto text = texts(parse(dir / "sine.svg"));
  // y: -1.0 ... 1.0 by 0.2 (the step has one decimal); x: 0 ... 0.1 by 0.01.
  for (const char* label : {"-1.0", "-0.8", "0.0", "0.4", "1.0", "0.00", "0.05", "0.10"}) {
    EXPECT_TRUE(contains(text, label)) << label;
  }
  EXPECT_FALSE(contains(text, "-0.0"));
  EXPECT_FALSE(contains(text, "-0.00"));
}
