// `auger doe design KIND` and `auger doe analyze CSV`: experimental designs and their analysis
// (calibrate/ statistics; CLI.md fixes the summary keys).
#if defined(HAVE_AUGER_CALIBRATE) && defined(HAVE_AUGER_IO)  // io::read_csv reads the runs
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <memory>

#include "apps/command.hpp"
#include "calibrate/design.hpp"
#include "calibrate/desirability.hpp"
#include "calibrate/regression.hpp"
#include "calibrate/report.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "io/csv.hpp"

namespace {

using namespace auger;
using namespace auger::calibrate;

/// A comma-separated list (one command-line argument, so a positional may follow it).
std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  if (text.empty()) return out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    std::string item =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    out.push_back(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

std::vector<double> number_list(const std::string& option, const std::string& text) {
  std::vector<double> out;
  for (const auto& item : split_list(text)) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !std::isfinite(v))
      throw InputError(fmt::format(
          "{} = '{}': '{}' is not a number: expected comma-separated numbers", option, text, item));
    out.push_back(v);
  }
  return out;
}

/// Design-Expert's default centre points: 5 for a 3-factor Box–Behnken, 6 for 4 and 5 factors;
/// 6 for central composite designs up to 4 factors (Montgomery, §11.4.2) — a user value wins.
int default_centre_points(const std::string& kind, std::size_t factors) {
  if (kind == "bbd") return factors == 3 ? 5 : 6;
  return factors <= 4 ? 6 : 8;
}

struct DesignOptions {
  std::string kind;
  std::string factors, low, high, coef, start, step;  // comma-separated lists
  int centre = -1;
  std::string alpha = "rotatable";
  bool randomise = false, descent = false;
  int points = 4;
  double base_step = 0;
};

/// Factor names and ranges from --factors/--low/--high; `count` is the default number of factors.
std::vector<Factor> factors_from(const std::vector<std::string>& names,
                                 const std::vector<double>& low, const std::vector<double>& high,
                                 std::size_t count) {
  const std::size_t k = !names.empty() ? names.size() : !low.empty() ? low.size() : count;
  auto f = letter_factors(k);
  if (k > 26) throw InputError(fmt::format("--factors: {} factors: expected at most 26", k));
  for (std::size_t j = 0; j < names.size(); ++j) f[j].name = names[j];
  if (!low.empty() && low.size() != k)
    throw InputError(
        fmt::format("--low: {} values for {} factors: expected one per factor", low.size(), k));
  if (!high.empty() && high.size() != k)
    throw InputError(
        fmt::format("--high: {} values for {} factors: expected one per factor", high.size(), k));
  if (low.empty() != high.empty())
    throw InputError("--low/--high: only one given: expected both or neither");
  for (std::size_t j = 0; j < low.size(); ++j) {
    if (!(high[j] > low[j]))
      throw InputError(
          fmt::format("--low/--high: factor '{}' low = {}, high = {}: expected low < high",
                      f[j].name, low[j], high[j]));
    f[j].low = low[j];
    f[j].high = high[j];
  }
  return f;
}

nlohmann::json run_design(const DesignOptions& o, app::RunContext& ctx) {
  const auto names = split_list(o.factors);
  const auto low = number_list("--low", o.low), high = number_list("--high", o.high);
  const auto coef = number_list("--coef", o.coef);
  const auto start_given = number_list("--start", o.start);
  const auto step = number_list("--step", o.step);
  Design d;
  if (o.kind == "pb12") {
    d = plackett_burman_12(factors_from(names, low, high, 7));
  } else if (o.kind.rfind("bbd", 0) == 0) {
    const std::size_t k = o.kind == "bbd" ? 3 : static_cast<std::size_t>(o.kind.back() - '0');
    auto f = factors_from(names, low, high, k);
    if (o.kind != "bbd" && f.size() != k)
      throw InputError(
          fmt::format("doe design {}: {} factors given: expected {}", o.kind, f.size(), k));
    d = box_behnken(f, o.centre >= 0 ? o.centre : default_centre_points("bbd", f.size()));
  } else if (o.kind == "ccd") {
    auto f = factors_from(names, low, high, 3);
    d = central_composite(f, o.alpha == "face" ? CcdKind::face_centred : CcdKind::rotatable,
                          o.centre >= 0 ? o.centre : default_centre_points("ccd", f.size()));
  } else {  // steepest
    if (coef.empty())
      throw InputError(
          "doe design steepest: --coef not given: expected the coded first-order coefficients");
    auto f = factors_from(names, low, high, coef.size());
    if (o.base_step > 0) {
      std::vector<double> start = start_given;
      for (std::size_t j = 0; j < start.size() && j < f.size(); ++j)
        start[j] = f[j].to_coded(start[j]);
      if (start.empty()) start.assign(f.size(), 0.0);
      d = steepest_path_gradient(f, coef, start, o.base_step, o.points, !o.descent);
    } else {
      if (step.empty())
        throw InputError(
            "doe design steepest: neither --step (actual units per factor) nor --base-step given: "
            "expected one");
      if (coef.size() != f.size())
        throw InputError(fmt::format(
            "doe design steepest: {} coefficients for {} factors: expected one per factor",
            coef.size(), f.size()));
      std::vector<double> start = start_given;
      if (start.empty())
        for (std::size_t j = 0; j < f.size(); ++j)
          start.push_back(o.descent == (coef[j] > 0) ? f[j].high : f[j].low);
      d = steepest_path_fixed_steps(f, coef, start, step, o.points, !o.descent);
    }
  }
  if (o.randomise) randomise_run_order(d, ctx.seed);
  const std::string csv = design_csv(d);
  write_file_atomic(ctx.out_dir / "design.csv", csv);
  if (!ctx.json) fmt::print("{}", csv);
  nlohmann::json factors = nlohmann::json::array();
  for (const auto& f : d.factors)
    factors.push_back({{"name", f.name}, {"low", f.low}, {"high", f.high}});
  nlohmann::json j{{"runs", d.runs()},
                   {"kind", d.kind},
                   {"factors", factors},
                   {"randomised", o.randomise},
                   {"design_csv", (ctx.out_dir / "design.csv").string()}};
  if (d.kind.rfind("ccd", 0) == 0)
    j["alpha"] = ccd_alpha(static_cast<int>(d.factors.size()),
                           o.alpha == "face" ? CcdKind::face_centred : CcdKind::rotatable);
  return j;
}

struct AnalyzeOptions {
  std::string csv, response, model = "quadratic", ss_type = "3";
  std::string factors, low, high;  // comma-separated lists
  std::optional<double> target;
  int starts = 200;
};

nlohmann::json run_analyze(const AnalyzeOptions& o, app::RunContext& ctx) {
  const io::CsvTable table = io::read_csv(o.csv);
  const std::size_t response_col = table.column(o.response);
  std::vector<std::string> names = split_list(o.factors);
  const auto low = number_list("--low", o.low), high = number_list("--high", o.high);
  if (names.empty()) {
    // Default: every column but the response and the run bookkeeping of `doe design`.
    for (std::size_t c = 0; c < table.columns.size(); ++c) {
      const std::string& n = table.columns[c];
      const bool coded_copy = n.size() > 6 && n.compare(n.size() - 6, 6, "_coded") == 0;
      if (c != response_col && n != "run" && n != "std_order" && !coded_copy) names.push_back(n);
    }
  }
  Dataset data;
  data.factor_names = names;
  data.response = o.response;
  const auto y = table.numbers(o.response);
  data.y = Eigen::Map<const Eigen::VectorXd>(y.data(), static_cast<Eigen::Index>(y.size()));
  data.x.resize(data.y.size(), static_cast<Eigen::Index>(names.size()));
  for (std::size_t j = 0; j < names.size(); ++j) {
    const auto col = table.numbers(names[j]);
    for (std::size_t i = 0; i < col.size(); ++i)
      data.x(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = col[i];
  }
  const ModelKind kind = parse_model_kind(o.model);
  std::vector<Factor> ranges;
  Analysis a;
  try {
    ranges = ranges_from_data(data);
    if (!low.empty() || !high.empty()) {
      const auto given = factors_from(names, low, high, names.size());
      ranges = given;
    }
    a = analyze(data, kind, ranges, parse_ss_type(o.ss_type));
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", o.csv, e.what()));
  }
  std::string text = analysis_text(a);
  nlohmann::json j = analysis_json(a);
  j["csv"] = o.csv;
  if (o.target) {
    TargetSearchOptions opt;
    opt.seed = ctx.seed;
    opt.random_starts = o.starts;
    std::vector<TargetSolution> sol;
    try {
      sol = optimise_target(a, target_goal(a, *o.target), opt);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: --target: {}", o.csv, e.what()));
    }
    j["target"] = *o.target;
    j["solutions"] = solutions_json(a, sol);
    text += solutions_text(a, sol);
  }
  write_file_atomic(ctx.out_dir / "anova.txt", text);
  if (!ctx.json) fmt::print("{}", text);
  spdlog::info("{} model of {} over {} runs: R² = {:.4f}", to_string(kind), o.response, a.runs,
               a.r2);
  return j;
}

}  // namespace

AUGER_COMMAND(
    "doe", "design of experiments: write designs, fit and analyse responses (ANOVA)", 40,
    [](CLI::App& sub, auger::app::Leaves& leaves) {
      sub.require_subcommand(1);
      {
        auto o = std::make_shared<DesignOptions>();
        CLI::App* d = sub.add_subcommand(
            "design", "write a design (pb12, bbd3/bbd4/bbd5, ccd, steepest) as design.csv");
        d->add_option("kind", o->kind, "pb12, bbd3, bbd4, bbd5, ccd or steepest")
            ->required()
            ->check(CLI::IsMember({"pb12", "bbd", "bbd3", "bbd4", "bbd5", "ccd", "steepest"}));
        d->add_option("--factors", o->factors, "factor names (default A, B, C, ...)");
        d->add_option("--low", o->low, "low level of each factor, actual units (default -1)");
        d->add_option("--high", o->high, "high level of each factor, actual units (default 1)");
        d->add_option("--centre,--center", o->centre,
                      "centre points (bbd: 5 for 3 factors, else 6; ccd: 6)")
            ->check(CLI::Range(0, 100));
        d->add_option("--alpha", o->alpha, "ccd axial distance: rotatable or face")
            ->check(CLI::IsMember({"rotatable", "face"}));
        d->add_flag("--randomise,--randomize", o->randomise, "randomise the run order with --seed");
        d->add_option("--coef", o->coef, "steepest: first-order coefficients in coded units");
        d->add_option("--start", o->start,
                      "steepest: start point, actual units (default: the low end "
                      "up the slope)");
        d->add_option("--step", o->step, "steepest: step of each factor, actual units");
        d->add_option("--base-step", o->base_step,
                      "steepest: coded step of the largest effect instead "
                      "of --step (gradient path)")
            ->check(CLI::PositiveNumber);
        d->add_option("--points", o->points,
                      "steepest: points on the path including the start (default 4)")
            ->check(CLI::Range(2, 1000));
        d->add_flag("--descent", o->descent, "steepest: go down the slope");
        leaves.add(
            d, "doe design", [o](auger::app::RunContext& ctx) { return run_design(*o, ctx); },
            false);
      }
      {
        auto o = std::make_shared<AnalyzeOptions>();
        CLI::App* an =
            sub.add_subcommand("analyze", "fit a model to a CSV of runs and print its ANOVA");
        an->alias("analyse");
        an->add_option("csv", o->csv, "CSV with one row per run")->required();
        an->add_option("--response", o->response, "response column")->required();
        an->add_option("--factors", o->factors,
                       "factor columns (default: all but the response, run, std_order)");
        an->add_option("--model", o->model, "linear, interaction, quadratic (default) or twoway")
            ->check(CLI::IsMember({"linear", "interaction", "quadratic", "twoway"}));
        an->add_option("--low", o->low,
                       "coding: actual value of -1 per factor (default: column minimum)");
        an->add_option("--high", o->high,
                       "coding: actual value of +1 per factor (default: column maximum)");
        an->add_option("--ss-type", o->ss_type,
                       "term sums of squares: 3 partial (default), 2 hierarchical, 1 sequential")
            ->check(CLI::IsMember({"1", "2", "3"}));
        an->add_option("--target", o->target,
                       "find every setting in the coded box whose prediction hits this value");
        an->add_option("--starts", o->starts, "random starts of the target search (default 200)")
            ->check(CLI::Range(0, 100000));
        leaves.add(
            an, "doe analyze", [o](auger::app::RunContext& ctx) { return run_analyze(*o, ctx); },
            false);
      }
    });
#endif
