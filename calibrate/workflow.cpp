#include "calibrate/workflow.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <fstream>
#include <mutex>
#include <numeric>
#include <set>
#include <sstream>

#include "calibrate/joint.hpp"
#include "calibrate/report.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "core/parallel.hpp"
#include "io/plot.hpp"

namespace auger::calibrate {
namespace {

using Clock = std::chrono::steady_clock;
using Params = std::map<std::string, double>;  // config key → value

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// The parameter set of one design row: every factor's key, chosen factors from the row (design
/// coordinates, back to physical values), the others at their hold value.
Params row_params(const WorkflowSettings& s, const std::vector<int>& columns,
                  const Eigen::RowVectorXd& design) {
  Params p;
  for (const auto& f : s.factors) p[f.key] = f.hold;
  for (std::size_t j = 0; j < columns.size(); ++j) {
    const auto& f = s.factors[columns[j]];
    p[f.key] = f.from_design(design[static_cast<int>(j)]);
  }
  return p;
}

/// One stored or finished run.
struct RunRecord {
  double value = NAN, wall_s = 0, time_step_s = 0;
};
using Grid = std::vector<std::vector<std::vector<RunRecord>>>;  // response × point × seed

/// Runs every (response, row, seed) of a stage: stored ones are read back, the rest run in
/// parallel batches of `parallel_runs` workers, each result stored as soon as it is known.
class Runner {
 public:
  Runner(const Config& base, const WorkflowSettings& s, const VirtualTest& test,
         const RunStore& store, WorkflowResult& totals)
      : base_(base), s_(s), test_(test), store_(store), totals_(totals) {}

  /// Every response of each parameter set over `seeds` (seed, seed+1, ...).
  Grid evaluate(const std::vector<Params>& points, std::uint64_t seed0, int seeds,
                const std::string& stage) {
    struct Job {
      std::size_t response, point;
      int k;
      std::uint64_t seed;
    };
    const std::size_t nr = s_.responses.size();
    Grid out(nr, std::vector<std::vector<RunRecord>>(points.size(), std::vector<RunRecord>(seeds)));
    std::vector<Job> todo;
    for (std::size_t i = 0; i < points.size(); ++i) {
      // Replicates (e.g. Box–Behnken centre runs) are independent tests: the n-th repeat of a
      // parameter set in this stage takes the seeds after those of the earlier repeats.
      const auto repeat = static_cast<std::uint64_t>(
          std::count(points.begin(), points.begin() + static_cast<std::ptrdiff_t>(i), points[i]));
      for (int k = 0; k < seeds; ++k) {
        const std::uint64_t seed =
            seed0 + repeat * static_cast<std::uint64_t>(seeds) + static_cast<std::uint64_t>(k);
        for (std::size_t q = 0; q < nr; ++q) {
          const std::string key = s_.responses[q].store_key();
          if (auto v = store_.find(points[i], seed, key)) {
            out[q][i][k] = {*v, store_.find_wall_s(points[i], seed, key).value_or(0.0),
                            store_.find_time_step_s(points[i], seed, key).value_or(0.0)};
            ++totals_.runs_reused;
            totals_.runs_wall_s += out[q][i][k].wall_s;
          } else {
            todo.push_back({q, i, k, seed});
          }
        }
      }
    }
    if (todo.empty()) return out;
    spdlog::info("calibrate {}: {} runs to do ({} stored)", stage, todo.size(),
                 nr * points.size() * seeds - todo.size());
    std::mutex mutex;
    for_each_index_parallel(todo.size(), s_.parallel_runs, [&](std::size_t j) {
      const Job& job = todo[j];
      const ResponseSpec& spec = s_.responses[job.response];
      Config cfg = base_;
      for (const auto& o : spec.overrides) cfg.set(o, "calibrate.cone.set");
      for (const auto& [key, value] : points[job.point]) cfg.set_number(key, value, "calibrate");
      const auto t0 = Clock::now();
      const RunOutput y = test_(RunRequest{&cfg, job.seed, s_.threads_per_run, spec.name});
      if (!std::isfinite(y.value) || (spec.log && !(y.value > 0)))
        throw RunError(fmt::format("calibrate {}: the virtual test of {} returned {}{}", stage,
                                   spec.name, y.value,
                                   spec.log ? " (a log-transformed response must be > 0)" : ""));
      const double wall = seconds_since(t0);
      store_.put(points[job.point], job.seed, y.value, wall, spec.store_key(), y.time_step_s);
      const std::lock_guard<std::mutex> lock(mutex);
      out[job.response][job.point][job.k] = {y.value, wall, y.time_step_s};
      ++totals_.runs_executed;
      totals_.runs_wall_s += wall;
      spdlog::info("calibrate {}: run {} {} seed {} → {:.3f} ({:.1f} s)", stage, job.point + 1,
                   spec.name, job.seed, y.value, wall);
    });
    return out;
  }

 private:
  const Config& base_;
  const WorkflowSettings& s_;
  const VirtualTest& test_;
  const RunStore& store_;
  WorkflowResult& totals_;
};

/// Evaluate a design whose columns are factors `columns` of the settings.
StageResult run_stage(Runner& runner, const WorkflowSettings& s, const std::string& name,
                      Design design, const std::vector<int>& columns, int seeds,
                      std::uint64_t seed0) {
  StageResult st;
  st.name = name;
  st.design = std::move(design);
  for (int c : columns) st.log_factor.push_back(s.factors[c].log_scale);
  const Eigen::MatrixXd actual = st.design.actual();
  std::vector<Params> points;
  for (int i = 0; i < actual.rows(); ++i) points.push_back(row_params(s, columns, actual.row(i)));
  const Grid g = runner.evaluate(points, seed0, seeds, name);
  for (std::size_t q = 0; q < s.responses.size(); ++q) {
    StageResponse sr;
    sr.name = s.responses[q].name;
    sr.response.resize(static_cast<int>(points.size()));
    for (std::size_t i = 0; i < points.size(); ++i) {
      std::vector<double> v;
      double m = 0;
      for (const auto& rec : g[q][i])
        v.push_back(rec.value), m += s.responses[q].to_model(rec.value);
      sr.per_seed.push_back(v);
      sr.response[static_cast<int>(i)] = m / static_cast<double>(seeds);
    }
    st.responses.push_back(std::move(sr));
  }
  return st;
}

std::string dataset_name(const ResponseSpec& r) {
  if (r.name == "repose_angle") return "repose_angle_deg";
  return r.log ? "ln_" + r.name + "_kpa" : r.name + "_kpa";
}

Dataset dataset_of(const StageResult& st, std::size_t q, const ResponseSpec& spec) {
  Dataset d;
  for (const auto& f : st.design.factors) d.factor_names.push_back(f.name);
  d.x = st.design.actual();
  d.y = st.responses[q].response;
  d.response = dataset_name(spec);
  return d;
}

/// Fit, or leave the analysis empty with a logged reason (a response that does not vary, e.g.
/// every run a standing face, cannot be analysed; the report says so).
void try_analyze(StageResult& st, const WorkflowSettings& s, ModelKind kind) {
  for (std::size_t q = 0; q < st.responses.size(); ++q) {
    try {
      st.responses[q].analysis =
          analyze(dataset_of(st, q, s.responses[q]), kind, st.design.factors);
    } catch (const InputError& e) {
      spdlog::warn("calibrate {} ({}): no model: {}", st.name, s.responses[q].name, e.what());
      st.responses[q].analysis.reset();
    }
  }
}

/// The mean column heading: the seed paper's "angle (mean)" for the repose angle.
std::string mean_heading(const ResponseSpec& r) {
  return r.log ? fmt::format("{} (geometric mean, {})", r.label, r.unit)
               : fmt::format("{} (mean)", r.label);
}

std::string markdown_design_table(const StageResult& st, const WorkflowSettings& s) {
  std::string t = "| run |";
  for (const auto& f : st.design.factors) t += fmt::format(" {} |", f.name);
  const std::size_t seeds =
      st.responses.front().per_seed.empty() ? 0 : st.responses.front().per_seed[0].size();
  for (const auto& r : s.responses) {
    t += " " + mean_heading(r) + " |";
    if (seeds > 1)
      t += s.multi() ? fmt::format(" {} per seed |", r.label) : std::string(" per seed |");
  }
  t += "\n|---|";
  for (std::size_t j = 0; j < st.design.factors.size(); ++j) t += "---|";
  for (std::size_t q = 0; q < s.responses.size(); ++q) t += seeds > 1 ? "---|---|" : "---|";
  t += "\n";
  const Eigen::MatrixXd a = st.physical();
  for (int i = 0; i < a.rows(); ++i) {
    t += fmt::format("| {} |", i + 1);
    for (int j = 0; j < a.cols(); ++j) t += fmt::format(" {:.4g} |", a(i, j));
    for (std::size_t q = 0; q < s.responses.size(); ++q) {
      const auto& sr = st.responses[q];
      const double m = s.responses[q].from_model(sr.response[i]);
      t += s.responses[q].log ? fmt::format(" {:.4g} |", m) : fmt::format(" {:.2f} |", m);
      if (seeds > 1) {
        std::string ps;
        for (double v : sr.per_seed[i]) ps += fmt::format("{}{:.2f}", ps.empty() ? "" : ", ", v);
        t += " " + ps + " |";
      }
    }
    t += "\n";
  }
  return t;
}

/// Pareto chart of the standardised screening effects |t| = |b| / se with the two-sided 95 %
/// t limit (Design-Expert's Pareto chart).
void write_pareto(const std::filesystem::path& path, const std::string& title,
                  const std::optional<Analysis>& a) {
  if (!a) return;
  std::vector<std::pair<double, std::string>> e;
  for (const auto& term : a->terms) {
    const double se = term.std_error.size() ? term.std_error[0] : 0;
    const double t = se > 0 ? std::abs(term.coef_coded[0]) / se : 0;
    e.emplace_back(t, term.name);
  }
  std::sort(e.begin(), e.end(), [](auto& x, auto& y) { return x.first > y.first; });
  std::vector<std::string> labels;
  std::vector<double> values;
  for (auto& [v, n] : e) labels.push_back(n), values.push_back(v);
  io::write_svg_bars(path, title, labels, values, a->t_crit_95, "t limit (95 %)");
}

/// The y-axis label of a response's surface plots.
std::string surface_label(const ResponseSpec& r) {
  if (r.name == "repose_angle") return "predicted repose angle, deg";
  return r.log ? fmt::format("predicted ln({} / {})", r.name, r.unit)
               : fmt::format("predicted {}, {}", r.name, r.unit);
}

/// File-name suffix of a response's pictures: none for the primary one of a single-response run.
std::string file_suffix(const WorkflowSettings& s, std::size_t q) {
  return s.multi() ? "_" + s.responses[q].name : std::string();
}

/// Line plots through the chosen optimum: each factor swept over its coded range −1..1, the
/// others at the optimum (slices of the response surface).
void write_surface_slices(const std::filesystem::path& path, const Analysis& a,
                          const Eigen::VectorXd& opt_coded, double target,
                          const std::string& y_label) {
  io::Plot plot;
  plot.title = "Response surface through the chosen setting";
  plot.x_label = "factor, coded (−1 … +1 of the Box–Behnken range)";
  plot.y_label = y_label;
  constexpr int kSlicePoints = 41;
  for (int j = 0; j < opt_coded.size(); ++j) {
    io::PlotSeries sr;
    sr.label = a.factors[j].name;
    for (int k = 0; k < kSlicePoints; ++k) {
      Eigen::VectorXd x = opt_coded;
      x[j] = -1.0 + 2.0 * k / (kSlicePoints - 1);
      sr.x.push_back(x[j]);
      sr.y.push_back(a.predict_coded(x));
    }
    plot.series.push_back(sr);
  }
  io::PlotSeries t;
  t.label = fmt::format("target {:.2f}", target);
  t.x = {-1.0, 1.0};
  t.y = {target, target};
  plot.series.push_back(t);
  io::write_svg_plot(path, plot);
}

/// Response-surface pictures of a pair of factors (i, j): the predicted response against factor i
/// (design units, over the Box–Behnken range) at factor j's low, centre and high level, the other
/// factors at the chosen setting; with the target as a line (Design-Expert's interaction plot,
/// the 2-D reading of its 3-D surface). Returns the file names written.
std::vector<std::string> write_surface_pairs(const std::filesystem::path& dir, const Analysis& a,
                                             const Eigen::VectorXd& opt_coded, double target,
                                             const std::string& y_label, const std::string& suffix,
                                             const std::vector<bool>& log_factor) {
  std::vector<std::string> files;
  constexpr int kPoints = 41;
  const int n = static_cast<int>(opt_coded.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {  // one picture per pair: i along the axis, j the curves
      const Factor& fi = a.factors[i];
      const Factor& fj = a.factors[j];
      io::Plot plot;
      plot.title =
          fmt::format("Response surface: {} × {} (others at the chosen setting)", fi.name, fj.name);
      plot.x_label = log_factor[static_cast<std::size_t>(i)]
                         ? fmt::format("log10 {}", fi.name)
                         : fmt::format("{} (actual units)", fi.name);
      plot.y_label = y_label;
      for (double cj : {-1.0, 0.0, 1.0}) {
        io::PlotSeries sr;
        const double vj = fj.to_actual(cj);
        sr.label = fmt::format("{} = {:.4g}", fj.name,
                               log_factor[static_cast<std::size_t>(j)] ? std::pow(10.0, vj) : vj);
        for (int k = 0; k < kPoints; ++k) {
          Eigen::VectorXd x = opt_coded;
          x[i] = -1.0 + 2.0 * k / (kPoints - 1);
          x[j] = cj;
          sr.x.push_back(fi.to_actual(x[i]));
          sr.y.push_back(a.predict_coded(x));
        }
        plot.series.push_back(sr);
      }
      plot.series.push_back(
          {fmt::format("target {:.2f}", target), {fi.low, fi.high}, {target, target}, false});
      const std::string name = fmt::format("surface_{}_{}{}.svg", fi.name, fj.name, suffix);
      io::write_svg_plot(dir / name, plot);
      files.push_back(name);
    }
  return files;
}

/// The trade-off picture: the Pareto front of the first two responses (modelled scale of each)
/// with the two targets and their one-sd bands; the calibrated compromise and the validation mean
/// as markers.
void write_tradeoff_svg(const std::filesystem::path& path, const WorkflowSettings& s,
                        const WorkflowResult& r) {
  const ResponseSpec& a = s.responses[0];
  const ResponseSpec& b = s.responses[1];
  auto axis = [](const ResponseSpec& x) {
    return x.log ? fmt::format("ln({} / {}) (log scale)", x.name, x.unit)
                 : fmt::format("{}, {}", x.name, x.unit);
  };
  io::Plot plot;
  plot.title = "Trade-off on the fitted surfaces (Pareto front, weight sweep)";
  plot.x_label = axis(a);
  plot.y_label = axis(b);
  io::PlotSeries front{"Pareto front (fitted)", {}, {}, false};
  for (const auto& p : r.tradeoff->front)
    front.x.push_back(a.to_model(p.predicted[0])), front.y.push_back(b.to_model(p.predicted[1]));
  plot.series.push_back(front);
  double xlo = *std::min_element(front.x.begin(), front.x.end()),
         xhi = *std::max_element(front.x.begin(), front.x.end());
  double ylo = *std::min_element(front.y.begin(), front.y.end()),
         yhi = *std::max_element(front.y.begin(), front.y.end());
  const double ta = a.target_model(), sa = a.sd_model(), tb = b.target_model(), sb = b.sd_model();
  xlo = std::min(xlo, ta - sa), xhi = std::max(xhi, ta + sa);
  ylo = std::min(ylo, tb - sb), yhi = std::max(yhi, tb + sb);
  plot.series.push_back(
      {fmt::format("{} target {:.4g} {}", a.name, a.target, a.unit), {ta, ta}, {ylo, yhi}, false});
  plot.series.push_back(
      {"± 1 sd", {ta - sa, ta - sa, NAN, ta + sa, ta + sa}, {ylo, yhi, NAN, ylo, yhi}, false});
  plot.series.push_back(
      {fmt::format("{} target {:.4g} {}", b.name, b.target, b.unit), {xlo, xhi}, {tb, tb}, false});
  plot.series.push_back(
      {"± 1 sd", {xlo, xhi, NAN, xlo, xhi}, {tb - sb, tb - sb, NAN, tb + sb, tb + sb}, false});
  const double pa = a.to_model(r.responses[0].predicted), pb = b.to_model(r.responses[1].predicted);
  plot.series.push_back({"calibrated (predicted)", {pa}, {pb}, true});
  plot.series.push_back({"validation mean",
                         {a.to_model(r.responses[0].validation_mean)},
                         {b.to_model(r.responses[1].validation_mean)},
                         true});
  io::write_svg_plot(path, plot);
}

std::string anova_p_text(const std::optional<double>& p) {
  return p ? fmt::format("{:.4f}", *p) : std::string("n/a");
}

std::string value_text(const ResponseSpec& r, double v) {
  return r.name == "repose_angle" ? fmt::format("{:.2f}°", v) : fmt::format("{:.4g} {}", v, r.unit);
}

std::string surface_warning(const Analysis& a, double significance) {
  return fmt::format(
      "\n**Warning: the quadratic model does not describe the response** (model p {}, lack of fit "
      "p "
      "{}; significant means p < {}). The target search below reads a surface the runs do not "
      "support: the chosen setting is then about the design centre, and only the validation "
      "runs say what it gives. More virtual tests per point (calibrate.seeds_per_point) or a "
      "narrower region help.\n",
      anova_p_text(a.model.p), anova_p_text(a.lack_of_fit ? a.lack_of_fit->p : std::nullopt),
      significance);
}

std::string factors_table(const WorkflowSettings& s) {
  std::string md = "## Factors\n\n| factor | key | working range | paper range | held at |";
  const bool any_log =
      std::any_of(s.factors.begin(), s.factors.end(), [](const auto& f) { return f.log_scale; });
  md += any_log ? " scale |\n|---|---|---|---|---|---|\n" : "\n|---|---|---|---|---|\n";
  for (const auto& f : s.factors) {
    md += fmt::format("| {} | `{}` | {:.4g} … {:.4g} | {:.4g} … {:.4g} | {:.4g} |", f.name, f.key,
                      f.low, f.high, f.paper_low, f.paper_high, f.hold);
    md += any_log ? fmt::format(" {} |\n", f.log_scale ? "log" : "linear") : std::string("\n");
  }
  if (any_log)
    md +=
        "\nA log-scale factor is designed and modelled in log10 of its value: its design points "
        "are spaced "
        "evenly in log10, and its model coefficients, equations and target-search values are per "
        "unit of "
        "log10 (the design tables give physical values).\n";
  return md;
}

std::string report_single(const WorkflowSettings& s, const WorkflowResult& r) {
  const ResponseSpec& spec = s.responses.front();
  const auto analysis = [&](const StageResult& st) -> const std::optional<Analysis>& {
    return st.responses.front().analysis;
  };
  std::string md = "# Calibration report\n\n";
  md += fmt::format(
      "Target response {}; {} virtual test(s) per point; {} runs executed, {} read back from "
      "runs/; this start took {:.0f} s wall; the runs themselves took {:.0f} s of wall time in all "
      "({} at once, {} thread(s) each).\n\n",
      spec.name == "repose_angle" ? fmt::format("{:.2f}°", spec.target)
                                  : value_text(spec, spec.target),
      s.seeds_per_point, r.runs_executed, r.runs_reused, r.wall_s, r.runs_wall_s, s.parallel_runs,
      s.threads_per_run);
  md += factors_table(s);
  for (const auto& st : r.screening) {
    md += fmt::format("\n## Screening: {}\n\n", st.name);
    md += markdown_design_table(st, s);
    if (analysis(st)) {
      md += "\n```\n" + analysis_text(*analysis(st)) + "```\n";
      md += fmt::format("\n![Pareto chart](pareto_{}.svg)\n", st.name);
    } else {
      md += "\nNo model could be fitted (the response does not vary: see the runs above).\n";
    }
  }
  md += "\nSignificant factors (working ranges, p < " + fmt::format("{}", s.significance) + "): ";
  md += r.significant.empty() ? std::string("none")
                              : fmt::format("{}", fmt::join(r.significant, ", "));
  md += fmt::format("; carried on (largest |t|): {}.\n", fmt::join(r.chosen, ", "));
  md += "\n## Path of steepest ascent/descent\n\n" + markdown_design_table(r.steepest, s);
  md += fmt::format("\nClosest to the target: run {}.\n", r.steepest_best + 1);
  md += "\n## Box–Behnken design\n\n" + markdown_design_table(r.box_behnken, s);
  if (analysis(r.box_behnken)) {
    md += "\n```\n" + analysis_text(*analysis(r.box_behnken)) + "```\n";
    if (!r.surface_significant) md += surface_warning(*analysis(r.box_behnken), s.significance);
    md += "\n## Target search\n\n```\n" + solutions_text(*analysis(r.box_behnken), r.solutions) +
          "```\n";
    md += "\n![Response-surface slices](surface_slices.svg)\n";
    for (const auto& f : r.surface_plots) md += fmt::format("\n![Response surface]({})\n", f);
  } else {
    md +=
        "\nNo quadratic model (the response does not vary); the chosen point is the design run "
        "closest to "
        "the target.\n";
  }
  md += "\n## Chosen setting and validation\n\n| factor | value |\n|---|---|\n";
  for (const auto& [name, v] : r.calibrated) md += fmt::format("| {} | {:.4g} |\n", name, v);
  if (spec.name == "repose_angle")
    md += fmt::format(
        "\nPredicted {:.2f}°; validation runs: {:.2f}°; mean {:.2f}° ± {:.2f}° (sample sd); "
        "relative "
        "error of the mean to the target {:.2f} %.\n",
        r.predicted, fmt::join(r.validation, "°, "), r.validation_mean, r.validation_sd,
        r.relative_error_pct);
  else
    md += fmt::format(
        "\nPredicted {:.4g} {u}; validation runs: {:.4g} {u}; mean {:.4g} ± {:.4g} {u} (sample "
        "sd); "
        "relative error of the mean to the target {:.2f} %.\n",
        r.predicted, fmt::join(r.validation, ", "), r.validation_mean, r.validation_sd,
        r.relative_error_pct, fmt::arg("u", spec.unit));
  const ResponseResult& rr = r.responses.front();
  if (rr.time_step_s > 0)
    md += fmt::format(
        "\nCost of the calibrated set: time step {:.3g} s; its {} validation run(s) took {:.0f} s "
        "of "
        "wall time.\n",
        rr.time_step_s, rr.validation.size(), rr.validation_wall_s);
  return md;
}

std::string report_multi(const WorkflowSettings& s, const WorkflowResult& r) {
  std::string md = "# Calibration report: several responses\n\n";
  md += fmt::format(
      "{} virtual test(s) per point and response; {} runs executed, {} read back from runs/; this "
      "start took {:.0f} s wall; the runs themselves took {:.0f} s of wall time in all ({} at "
      "once, "
      "{} thread(s) each).\n\n",
      s.seeds_per_point, r.runs_executed, r.runs_reused, r.wall_s, r.runs_wall_s, s.parallel_runs,
      s.threads_per_run);
  md +=
      "## Responses and targets\n\nJoint target: weighted least squares of the standardized "
      "misfits, "
      "J = Σ w_i ((y_i − t_i)/s_i)², on the modelled scale (ln y for a log response: target ln t, "
      "uncertainty s/t).\n\n| response | target | uncertainty (1 sd) | weight | modelled as | "
      "source |\n"
      "|---|---|---|---|---|---|\n";
  for (const auto& q : s.responses)
    md += fmt::format("| {} | {} | {} | {:.3g} | {} | {} |\n", q.name, value_text(q, q.target),
                      value_text(q, q.uncertainty), q.weight, q.log ? "ln y" : "y", q.source);
  for (const auto& q : s.responses)
    if (!q.overrides.empty())
      md += fmt::format("\nRuns of {} use the overrides `{}`.\n", q.name,
                        fmt::join(q.overrides, "`, `"));
  md += "\n" + factors_table(s);
  for (const auto& st : r.screening) {
    md += fmt::format("\n## Screening: {}\n\n", st.name);
    md += markdown_design_table(st, s);
    for (std::size_t q = 0; q < s.responses.size(); ++q) {
      md += fmt::format("\n### ANOVA of {} ({})\n", s.responses[q].name, st.name);
      if (st.responses[q].analysis) {
        md += "\n```\n" + analysis_text(*st.responses[q].analysis) + "```\n";
        md += fmt::format("\n![Pareto chart](pareto_{}{}.svg)\n", st.name, file_suffix(s, q));
      } else {
        md += "\nNo model could be fitted (the response does not vary: see the runs above).\n";
      }
    }
  }
  md += "\nSignificant factors (working ranges, p < " + fmt::format("{}", s.significance) + "): ";
  for (std::size_t q = 0; q < s.responses.size(); ++q)
    md += fmt::format("{}{}: {}", q ? "; " : "", s.responses[q].name,
                      r.responses[q].significant.empty()
                          ? std::string("none")
                          : fmt::format("{}", fmt::join(r.responses[q].significant, ", ")));
  md += fmt::format(". Carried on (largest Σ w_i |b_ij| / s_i): {}.\n", fmt::join(r.chosen, ", "));
  md += "\n## Path of steepest descent of the joint objective\n\n" +
        markdown_design_table(r.steepest, s);
  md += fmt::format("\nLowest joint objective J: run {}.\n", r.steepest_best + 1);
  md += "\n## Box–Behnken design\n\n" + markdown_design_table(r.box_behnken, s);
  for (std::size_t q = 0; q < s.responses.size(); ++q) {
    const auto& a = r.box_behnken.responses[q].analysis;
    md += fmt::format("\n### Quadratic model of {}\n", s.responses[q].name);
    if (!a) {
      md += "\nNo quadratic model (the response does not vary).\n";
      continue;
    }
    md += "\n```\n" + analysis_text(*a) + "```\n";
    if (!r.responses[q].surface_significant) md += surface_warning(*a, s.significance);
    md += fmt::format("\n![Response-surface slices](surface_slices{}.svg)\n", file_suffix(s, q));
  }
  for (const auto& f : r.surface_plots) md += fmt::format("\n![Response surface]({})\n", f);
  md += "\n## Joint target and validation\n\n| factor | value |\n|---|---|\n";
  for (const auto& [name, v] : r.calibrated) md += fmt::format("| {} | {:.4g} |\n", name, v);
  md += fmt::format(
      "\nJoint objective on the fitted surfaces J = {:.3g}.\n\n| response | target | predicted | "
      "predicted misfit (sd) | validation runs | validation mean ± sd | validation misfit (sd) | "
      "time "
      "step (s) | validation wall (s) |\n|---|---|---|---|---|---|---|---|---|\n",
      r.joint_objective);
  for (std::size_t q = 0; q < s.responses.size(); ++q) {
    const auto& spec = s.responses[q];
    const auto& rr = r.responses[q];
    std::vector<std::string> v;
    for (double x : rr.validation) v.push_back(fmt::format("{:.4g}", x));
    md += fmt::format(
        "| {} | {} | {} | {:+.2f} | {} | {:.4g} ± {:.3g} | {:+.2f} | {:.3g} | {:.0f} |\n",
        spec.name, value_text(spec, spec.target), value_text(spec, rr.predicted),
        rr.predicted_misfit, fmt::join(v, ", "), rr.validation_mean, rr.validation_sd,
        rr.validation_misfit, rr.time_step_s, rr.validation_wall_s);
  }
  if (r.tradeoff) {
    const auto& t = *r.tradeoff;
    md += fmt::format("\n## Trade-off between {} and {}\n\n", s.responses[0].name,
                      s.responses[1].name);
    md += "**" + t.sentence + "**\n\n";
    md += fmt::format(
        "Pareto front on the fitted surfaces inside the Box–Behnken region: the minimum of "
        "λ z₁² + (1 − λ) z₂² for λ from 0 ({} only) to 1 ({} only).\n\n| λ |",
        s.responses[1].name, s.responses[0].name);
    for (const auto& c : r.chosen) md += fmt::format(" {} |", c);
    md += fmt::format(" {} | z₁ | {} | z₂ |\n|---|", s.responses[0].name, s.responses[1].name);
    for (std::size_t j = 0; j < r.chosen.size() + 4; ++j) md += "---|";
    md += "\n";
    for (const auto& p : t.front) {
      md += fmt::format("| {:.2f} |", p.lambda);
      for (const auto& c : r.chosen) md += fmt::format(" {:.4g} |", p.setting.at(c));
      md += fmt::format(" {} | {:+.2f} | {} | {:+.2f} |\n",
                        value_text(s.responses[0], p.predicted[0]), p.misfit[0],
                        value_text(s.responses[1], p.predicted[1]), p.misfit[1]);
    }
    md +=
        "\n![Trade-off](tradeoff.svg)\n\nThe front is read on the fitted quadratics: it is as good "
        "as the "
        "surfaces (see their warnings) and holds only inside the Box–Behnken region; the "
        "validation runs "
        "measure the chosen compromise.\n";
  }
  return md;
}

std::string report_markdown(const WorkflowSettings& s, const WorkflowResult& r) {
  return s.multi() ? report_multi(s, r) : report_single(s, r);
}

nlohmann::json stage_json(const StageResult& st, const WorkflowSettings& s) {
  nlohmann::json rows = nlohmann::json::array();
  const Eigen::MatrixXd a = st.physical();
  for (int i = 0; i < a.rows(); ++i) {
    nlohmann::json row;
    for (int j = 0; j < a.cols(); ++j) row[st.design.factors[j].name] = a(i, j);
    // The primary response keeps the single-response keys; the others are named.
    for (std::size_t q = 0; q < st.responses.size(); ++q) {
      const std::string pre = q == 0 ? std::string() : s.responses[q].name + "_";
      row[pre + "response"] = s.responses[q].from_model(st.responses[q].response[i]);
      row[pre + "per_seed"] = st.responses[q].per_seed[i];
    }
    rows.push_back(row);
  }
  nlohmann::json j{{"name", st.name}, {"kind", st.design.kind}, {"runs", rows}};
  if (st.responses.front().analysis) j["anova"] = analysis_json(*st.responses.front().analysis);
  if (s.multi()) {
    nlohmann::json per = nlohmann::json::object();
    for (std::size_t q = 0; q < st.responses.size(); ++q)
      if (st.responses[q].analysis)
        per[s.responses[q].name] = analysis_json(*st.responses[q].analysis);
    j["anova_by_response"] = per;
  }
  return j;
}

double sample_sd(const std::vector<double>& v, double mean) {
  if (v.size() < 2) return 0;
  double ss = 0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / static_cast<double>(v.size() - 1));
}

/// Strings of an array key (calibrate.responses, calibrate.cone.set); the default schema cannot
/// type an empty array, so each element is checked here.
std::vector<std::string> string_list(const Config& cfg, std::string_view key) {
  const toml::node* n = cfg.table().at_path(key).node();
  if (!n || !n->is_array()) cfg.fail(key, "an array of strings");
  std::vector<std::string> out;
  for (const auto& e : *n->as_array()) {
    if (!e.is_string()) cfg.fail(key, "an array of strings");
    out.push_back(e.as_string()->get());
  }
  return out;
}

}  // namespace

double CalibrationFactor::to_design(double v) const { return log_scale ? std::log10(v) : v; }
double CalibrationFactor::from_design(double u) const { return log_scale ? std::pow(10.0, u) : u; }

std::string ResponseSpec::store_key() const {
  if (name == "repose_angle" && overrides.empty()) return "";
  std::string k = name;
  for (const auto& o : overrides) k += "|" + o;
  return k;
}

Eigen::MatrixXd StageResult::physical() const {
  Eigen::MatrixXd a = design.actual();
  for (int j = 0; j < a.cols(); ++j)
    if (static_cast<std::size_t>(j) < log_factor.size() && log_factor[static_cast<std::size_t>(j)])
      a.col(j) = a.col(j).unaryExpr([](double u) { return std::pow(10.0, u); });
  return a;
}

ReferenceRow read_reference_row(const std::filesystem::path& csv, double depth_cm,
                                const Config& cfg, std::string_view key,
                                std::string_view depth_key) {
  std::ifstream in(csv);
  if (csv.empty() || !in)
    cfg.fail(
        key,
        "a readable CSV in the seed paper's Table 1 layout (depth_cm, then one column per repeat)");
  std::string line;
  if (!std::getline(in, line) || line.rfind("depth_cm", 0) != 0)
    cfg.fail(key, "a CSV whose header starts with depth_cm (Table 1 layout)");
  ReferenceRow row;
  bool found = false;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::stringstream ss(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(ss, cell, ',')) {
      try {
        std::size_t used = 0;
        v.push_back(std::stod(cell, &used));
        if (cell.find_first_not_of(" \t\r", used) != std::string::npos)
          throw std::invalid_argument(cell);
      } catch (const std::exception&) {
        cfg.fail(key, fmt::format("numbers on every data line (line {} of {}: '{}')", line_no,
                                  csv.string(), cell));
      }
    }
    if (v.size() < 3)
      cfg.fail(key, fmt::format("a depth and at least two repeats per line (line {} of {})",
                                line_no, csv.string()));
    row.depths.push_back(v[0]);
    if (std::abs(v[0] - depth_cm) < 1e-9) {
      found = true;
      row.depth_cm = v[0];
      row.repeats.assign(v.begin() + 1, v.end());
    }
  }
  if (!found) {
    std::vector<std::string> d;
    for (double x : row.depths) d.push_back(fmt::format("{:g}", x));
    cfg.fail(depth_key,
             fmt::format("one of the depths of {} ({} cm)", csv.string(), fmt::join(d, ", ")));
  }
  row.mean = std::accumulate(row.repeats.begin(), row.repeats.end(), 0.0) /
             static_cast<double>(row.repeats.size());
  row.sd = sample_sd(row.repeats, row.mean);
  if (!(row.mean > 0) || !(row.sd > 0))
    cfg.fail(key, fmt::format("repeats at {} cm with a positive mean and spread", depth_cm));
  return row;
}

WorkflowSettings read_workflow_settings(const Config& cfg, std::uint64_t seed) {
  WorkflowSettings s;
  const std::size_t n = cfg.array_size("calibrate.factors");
  if (n < 3 || n > 11) cfg.fail("calibrate.factors", "3 to 11 factors (Plackett–Burman 12 runs)");
  for (std::size_t i = 0; i < n; ++i) {
    const Config e = cfg.element("calibrate.factors", i);
    CalibrationFactor f;
    f.name = e.string("name");
    f.key = e.string("key");
    if (!cfg.has(f.key))
      e.fail("key", "a numeric key of the configuration, e.g. pairs.soil_soil.restitution");
    (void)cfg.number(f.key);  // InputError when the key is not a number
    f.limit_low = e.number("limit_low");
    f.limit_high = e.number("limit_high");
    if (!(f.limit_low < f.limit_high)) e.fail("limit_high", "above limit_low");
    f.log_scale = e.choice("scale", {"linear", "log"}) == "log";
    if (f.log_scale && !(f.limit_low > 0))
      e.fail("limit_low", "above 0 for a log-scale factor (scale = \"log\")");
    f.low = e.number("low", f.limit_low, f.limit_high);
    f.high = e.number("high", f.limit_low, f.limit_high);
    if (!(f.low < f.high)) e.fail("high", "above low");
    f.paper_low = e.number("paper_low", f.limit_low, f.limit_high);
    f.paper_high = e.number("paper_high", f.limit_low, f.limit_high);
    if (!(f.paper_low < f.paper_high)) e.fail("paper_high", "above paper_low");
    f.hold = e.number("hold", f.limit_low, f.limit_high);
    for (const auto& g : s.factors)
      if (g.name == f.name || g.key == f.key) e.fail("name", "a factor name and key used once");
    s.factors.push_back(f);
  }
  // Responses.
  const std::vector<std::string> names = string_list(cfg, "calibrate.responses");
  if (names.empty())
    cfg.fail("calibrate.responses", "at least one of \"repose_angle\", \"cone_index\"");
  s.responses.clear();
  for (const auto& name : names) {
    if (name != "repose_angle" && name != "cone_index")
      cfg.fail("calibrate.responses",
               fmt::format("responses from \"repose_angle\", \"cone_index\" (not \"{}\")", name));
    for (const auto& q : s.responses)
      if (q.name == name)
        cfg.fail("calibrate.responses", fmt::format("each response once (\"{}\" twice)", name));
    ResponseSpec q;
    q.name = name;
    if (name == "repose_angle") {
      q.target = cfg.number("calibrate.target_angle_deg", 0.0, 90.0);
      q.uncertainty = cfg.positive("calibrate.angle_uncertainty_deg");
      q.weight = cfg.positive("calibrate.angle_weight");
      q.source = "calibrate.target_angle_deg";
    } else {
      q.label = "cone index";
      q.unit = "kPa";
      const std::string csv = cfg.string("calibrate.cone.reference_csv");
      const double depth = cfg.positive("calibrate.cone.depth_cm");
      const ReferenceRow row = read_reference_row(csv, depth, cfg, "calibrate.cone.reference_csv",
                                                  "calibrate.cone.depth_cm");
      q.target = row.mean;
      q.uncertainty = row.sd;
      q.weight = cfg.positive("calibrate.cone.weight");
      q.log = cfg.boolean("calibrate.cone.log_response");
      q.overrides = string_list(cfg, "calibrate.cone.set");
      q.source =
          fmt::format("{} at {:g} cm: mean ± sd of {} repeats",
                      std::filesystem::path(csv).filename().string(), depth, row.repeats.size());
      // The overrides must be valid settings (InputError before any run) and leave the factors
      // alone.
      Config probe = cfg;
      for (const auto& o : q.overrides) {
        probe.set(o, "calibrate.cone.set");
        const std::string key = o.substr(0, o.find('='));
        for (const auto& f : s.factors)
          if (f.key == key)
            cfg.fail("calibrate.cone.set",
                     fmt::format("overrides of other keys than the factors' ({})", key));
      }
      const double lo = cfg.number("calibrate.cone.window_min_m", 0.0, 1.0);
      const double hi = cfg.number("calibrate.cone.window_max_m", 0.0, 1.0);
      if (!(hi > lo)) cfg.fail("calibrate.cone.window_max_m", "above calibrate.cone.window_min_m");
      s.cone_window_min_m = lo;
      s.cone_window_max_m = hi;
      const double pushed = probe.number("cone.depth_m");
      if (hi > pushed + 1e-12)
        cfg.fail(
            "calibrate.cone.window_max_m",
            fmt::format(
                "a base depth the cone reaches (cone.depth_m = {:g} m with calibrate.cone.set)",
                pushed));
    }
    s.responses.push_back(q);
  }
  s.seeds_per_point = static_cast<int>(cfg.integer("calibrate.seeds_per_point", 1, 100));
  s.parallel_runs = static_cast<int>(cfg.integer("calibrate.parallel_runs", 1, 1024));
  s.threads_per_run = static_cast<int>(cfg.integer("calibrate.threads_per_run", 1, 1024));
  s.significance = cfg.number("calibrate.significance", 1e-6, 0.5);
  s.chosen_factors =
      static_cast<int>(cfg.integer("calibrate.chosen_factors", 3, std::min<std::int64_t>(5, n)));
  s.steepest_points = static_cast<int>(cfg.integer("calibrate.steepest_points", 2, 20));
  s.steepest_step_coded = cfg.number("calibrate.steepest_step_coded", 0.05, 2.0);
  s.centre_points = static_cast<int>(cfg.integer("calibrate.centre_points", 1, 20));
  s.validation_runs = static_cast<int>(cfg.integer("calibrate.validation_runs", 1, 100));
  s.screen_paper_ranges = cfg.boolean("calibrate.screen_paper_ranges");
  s.pareto_points = static_cast<int>(cfg.integer("calibrate.pareto_points", 2, 1001));
  s.seed = seed;
  return s;
}

RunStore::RunStore(std::filesystem::path dir) : files_(std::move(dir), "", ".json") {
  ensure_directory(files_.dir());
}

namespace {
/// The key text of a run: "key=value;...;seed=N" (%.17g), ";response=<key>" when given.
std::string run_key(const Params& params, std::uint64_t seed, const std::string& response) {
  std::string text;
  for (const auto& [k, v] : params) text += fmt::format("{}={:.17g};", k, v);
  text += fmt::format("seed={}", seed);
  if (!response.empty()) text += ";response=" + response;
  return text;
}
}  // namespace

std::string RunStore::hash(const Params& params, std::uint64_t seed, const std::string& response) {
  return key_hash_hex(run_key(params, seed, response));
}

namespace {
/// The stored run's JSON when it is the run asked for (parameters, seed and response match).
std::optional<nlohmann::json> stored(const KeyedFiles& files, const Params& params,
                                     std::uint64_t seed, const std::string& response) {
  const auto path = files.find(run_key(params, seed, response));
  if (!path) return std::nullopt;
  const auto j = nlohmann::json::parse(read_file(*path), nullptr, false);
  // A file of another parameter set under the same hash (a collision) or a damaged one is redone.
  if (j.is_discarded() || !j.contains("response") || j.value("seed", std::uint64_t{0}) != seed)
    return std::nullopt;
  if (j.value("response_key", std::string()) != response) return std::nullopt;
  for (const auto& [k, v] : params)
    if (!j["parameters"].contains(k) || j["parameters"][k].get<double>() != v) return std::nullopt;
  return j;
}
}  // namespace

std::optional<double> RunStore::find(const Params& params, std::uint64_t seed,
                                     const std::string& response) const {
  const auto j = stored(files_, params, seed, response);
  if (!j) return std::nullopt;
  return (*j)["response"].get<double>();
}

std::optional<double> RunStore::find_wall_s(const Params& params, std::uint64_t seed,
                                            const std::string& response) const {
  const auto j = stored(files_, params, seed, response);
  if (!j) return std::nullopt;
  return j->contains("wall_s") && (*j)["wall_s"].is_number() ? (*j)["wall_s"].get<double>() : 0.0;
}

std::optional<double> RunStore::find_time_step_s(const Params& params, std::uint64_t seed,
                                                 const std::string& response) const {
  const auto j = stored(files_, params, seed, response);
  if (!j) return std::nullopt;
  return j->contains("time_step_s") && (*j)["time_step_s"].is_number()
             ? (*j)["time_step_s"].get<double>()
             : 0.0;
}

void RunStore::put(const Params& params, std::uint64_t seed, double response, double wall_s,
                   const std::string& response_key, double time_step_s) const {
  nlohmann::json j{
      {"parameters", params}, {"seed", seed}, {"response", response}, {"wall_s", wall_s}};
  if (!response_key.empty()) j["response_key"] = response_key;
  if (time_step_s > 0) j["time_step_s"] = time_step_s;
  files_.store(run_key(params, seed, response_key), j.dump(2) + "\n");
}

WorkflowResult run_workflow(const Config& base, const WorkflowSettings& s, const VirtualTest& test,
                            const std::filesystem::path& out_dir) {
  const auto t0 = Clock::now();
  ensure_directory(out_dir);
  const RunStore store(out_dir / "runs");
  WorkflowResult r;
  Runner runner(base, s, test, store, r);
  const int k = static_cast<int>(s.factors.size());
  const std::size_t nr = s.responses.size();
  std::vector<int> all(k);
  std::iota(all.begin(), all.end(), 0);
  auto factors_of = [&](const std::vector<int>& cols, bool paper) {
    std::vector<Factor> f;
    for (int c : cols) {
      const auto& cf = s.factors[c];
      f.push_back({cf.name, cf.to_design(paper ? cf.paper_low : cf.low),
                   cf.to_design(paper ? cf.paper_high : cf.high)});
    }
    return f;
  };
  r.responses.resize(nr);
  for (std::size_t q = 0; q < nr; ++q) r.responses[q].name = s.responses[q].name;
  // J of observed (modelled-scale) responses of row i of a stage.
  auto observed_j = [&](const StageResult& st, int i) {
    double j = 0;
    for (std::size_t q = 0; q < nr; ++q) {
      const double z =
          (st.responses[q].response[i] - s.responses[q].target_model()) / s.responses[q].sd_model();
      j += s.responses[q].weight * z * z;
    }
    return j;
  };

  // ---- 1. screening (Plackett–Burman 12) over the working ranges, and the paper's for comparison
  for (bool paper : {false, true}) {
    if (paper && !s.screen_paper_ranges) continue;
    StageResult st =
        run_stage(runner, s, paper ? "screening_paper_ranges" : "screening",
                  plackett_burman_12(factors_of(all, paper)), all, s.seeds_per_point, s.seed);
    try_analyze(st, s, ModelKind::linear);
    for (std::size_t q = 0; q < nr; ++q)
      write_pareto(out_dir / fmt::format("pareto_{}{}.svg", st.name, file_suffix(s, q)),
                   s.multi() ? fmt::format("Pareto chart of the {} effects on {} (|t|)", st.name,
                                           s.responses[q].name)
                             : fmt::format("Pareto chart of the {} effects (|t|)", st.name),
                   st.responses[q].analysis);
    r.screening.push_back(std::move(st));
  }
  const StageResult& screen = r.screening.front();

  // First-order coefficients per response and factor (0 without a model), the centre predictions.
  std::vector<std::vector<double>> b(nr, std::vector<double>(k, 0.0));
  std::vector<double> b0(nr);
  for (std::size_t q = 0; q < nr; ++q) {
    const auto& a = screen.responses[q].analysis;
    b0[q] = a ? a->intercept_coded : screen.responses[q].response.mean();
    if (!a) continue;
    for (int j = 0; j < k; ++j) {
      b[q][j] = a->terms[j].coef_coded[0];
      if (a->terms[j].anova.p && *a->terms[j].anova.p < s.significance)
        r.responses[q].significant.push_back(s.factors[j].name);
    }
  }
  for (int j = 0; j < k; ++j)
    for (std::size_t q = 0; q < nr; ++q)
      if (std::count(r.responses[q].significant.begin(), r.responses[q].significant.end(),
                     s.factors[j].name)) {
        r.significant.push_back(s.factors[j].name);
        break;
      }

  // The factors carried on: the largest |t| (all |t| are equal-se in an orthogonal design, so
  // this is the largest |effect|); with several responses the largest Σ w |b| / s.
  std::vector<std::pair<double, int>> order;
  for (int j = 0; j < k; ++j) {
    double score = 0;
    for (std::size_t q = 0; q < nr; ++q)
      score += s.multi() ? s.responses[q].weight * std::abs(b[q][j]) / s.responses[q].sd_model()
                         : std::abs(b[q][j]);
    order.emplace_back(-score, j);
  }
  std::stable_sort(order.begin(), order.end());
  std::vector<int> chosen;
  for (int j = 0; j < s.chosen_factors; ++j) chosen.push_back(order[j].second);
  std::sort(chosen.begin(), chosen.end());
  for (int c : chosen) r.chosen.push_back(s.factors[c].name);

  // ---- 2. path of steepest ascent (or descent) from the screening centre towards the target.
  // One response: along ±b towards the target (the paper's way). Several: down the gradient of
  // J at the centre, ∂J/∂x_j ∝ Σ w (b0 − t)/s² b_j.
  const std::vector<Factor> chosen_f = factors_of(chosen, false);
  std::vector<double> chosen_coef;
  bool ascent = false;
  if (!s.multi()) {
    for (int c : chosen) chosen_coef.push_back(b[0][c]);
    ascent = s.responses[0].target_model() > b0[0];
  } else {
    for (int c : chosen) {
      double g = 0;
      for (std::size_t q = 0; q < nr; ++q) {
        const double sd = s.responses[q].sd_model();
        g += s.responses[q].weight * (b0[q] - s.responses[q].target_model()) / (sd * sd) * b[q][c];
      }
      chosen_coef.push_back(g);
    }
  }
  const bool flat =
      std::all_of(chosen_coef.begin(), chosen_coef.end(), [](double x) { return x == 0; });
  Design path =
      flat ? box_behnken(chosen_f, 1)  // no gradient: the path degenerates to the centre
           : steepest_path_gradient(chosen_f, chosen_coef, std::vector<double>(chosen.size(), 0.0),
                                    s.steepest_step_coded, s.steepest_points, ascent);
  if (flat) path.coded = Eigen::MatrixXd::Zero(1, static_cast<int>(chosen.size()));
  // Stay inside the physical limits: a path point beyond them is clipped onto them.
  for (int i = 0; i < path.coded.rows(); ++i)
    for (std::size_t j = 0; j < chosen.size(); ++j) {
      const auto& cf = s.factors[chosen[j]];
      const double a = std::clamp(chosen_f[j].to_actual(path.coded(i, j)),
                                  cf.to_design(cf.limit_low), cf.to_design(cf.limit_high));
      path.coded(i, j) = chosen_f[j].to_coded(a);
    }
  path.standard_order.resize(path.coded.rows());
  std::iota(path.standard_order.begin(), path.standard_order.end(), 1);
  r.steepest = run_stage(runner, s, "steepest", path, chosen, s.seeds_per_point, s.seed);
  {
    double best = HUGE_VAL;
    for (int i = 0; i < r.steepest.responses[0].response.size(); ++i) {
      const double d =
          s.multi() ? observed_j(r.steepest, i)
                    : std::abs(r.steepest.responses[0].response[i] - s.responses[0].target_model());
      if (d < best) best = d, r.steepest_best = i;
    }
  }

  // ---- 3. Box–Behnken around the best path point: ± one path step per factor, inside the limits
  std::vector<Factor> bbd_f;
  const Eigen::RowVectorXd best_actual = r.steepest.design.actual().row(r.steepest_best);
  const double step_max = s.steepest_step_coded;
  const double bmax = flat ? 1.0
                           : std::abs(*std::max_element(
                                 chosen_coef.begin(), chosen_coef.end(),
                                 [](double x, double y) { return std::abs(x) < std::abs(y); }));
  for (std::size_t j = 0; j < chosen.size(); ++j) {
    const auto& cf = s.factors[chosen[j]];
    const double lim_lo = cf.to_design(cf.limit_low), lim_hi = cf.to_design(cf.limit_high);
    // Half-range: the factor's own step along the path, at least a quarter of the working
    // half-range so the quadratic terms stay estimable for a factor with a small effect.
    const double step_coded = std::max(0.25, step_max * std::abs(chosen_coef[j]) / bmax);
    double half = step_coded * chosen_f[j].half_range();
    double lo = best_actual[static_cast<int>(j)] - half,
           hi = best_actual[static_cast<int>(j)] + half;
    if (lo < lim_lo) hi += lim_lo - lo, lo = lim_lo;
    if (hi > lim_hi) lo -= hi - lim_hi, hi = lim_hi;
    lo = std::max(lo, lim_lo);
    bbd_f.push_back({cf.name, lo, hi});
  }
  r.box_behnken = run_stage(runner, s, "box_behnken", box_behnken(bbd_f, s.centre_points), chosen,
                            s.seeds_per_point, s.seed);
  try_analyze(r.box_behnken, s, ModelKind::quadratic);
  r.surface_significant = true;
  for (std::size_t q = 0; q < nr; ++q) {
    const auto& a = r.box_behnken.responses[q].analysis;
    if (!a) {
      r.surface_significant = false;
      continue;
    }
    // The surface is worth reading when the model is significant and its lack of fit is not.
    const bool lof_ok =
        !a->lack_of_fit || !a->lack_of_fit->p || *a->lack_of_fit->p >= s.significance;
    r.responses[q].surface_significant = a->model.p && *a->model.p < s.significance && lof_ok;
    r.surface_significant = r.surface_significant && r.responses[q].surface_significant;
    if (!r.responses[q].surface_significant)
      spdlog::warn(
          "calibrate: the Box–Behnken quadratic model does not describe {} (model p {}, lack of "
          "fit p {}); the target search reads it anyway",
          s.responses[q].name, anova_p_text(a->model.p),
          anova_p_text(a->lack_of_fit ? a->lack_of_fit->p : std::nullopt));
  }

  // ---- 4. target search on the quadratic surface(s)
  Eigen::VectorXd chosen_actual(static_cast<int>(chosen.size()));  // design coordinates
  const bool all_models =
      std::all_of(r.box_behnken.responses.begin(), r.box_behnken.responses.end(),
                  [](const StageResponse& x) { return x.analysis.has_value(); });
  std::vector<double> predicted_model(nr, 0.0);
  if (!s.multi() && all_models) {
    // One response: every near-equivalent solution of the desirability target (the paper's way).
    const Analysis& a = *r.box_behnken.responses[0].analysis;
    const double target = s.responses[0].target_model();
    ResponseGoal goal;
    goal.goal = Goal::target;
    goal.target = target;
    // Design-Expert's limits are the observed range; widened to contain the target so that a
    // target just outside it still gets the nearest setting (d then stays below 1).
    goal.lower = std::min(a.y.minCoeff(), target) - 1e-9;
    goal.upper = std::max(a.y.maxCoeff(), target) + 1e-9;
    TargetSearchOptions opt;
    opt.seed = s.seed;
    r.solutions = optimise_target(a, goal, opt);
    if (r.solutions.empty()) throw RunError("calibrate: the target search found no setting");
    chosen_actual = r.solutions.front().actual;
    predicted_model[0] = r.solutions.front().predicted;
    write_surface_slices(out_dir / "surface_slices.svg", a, r.solutions.front().coded, target,
                         surface_label(s.responses[0]));
    r.surface_plots =
        write_surface_pairs(out_dir, a, r.solutions.front().coded, target,
                            surface_label(s.responses[0]), "", r.box_behnken.log_factor);
  } else if (s.multi() && all_models) {
    // Several: the minimum of J on the fitted quadratics, and the Pareto front of the first two.
    std::vector<JointTerm> terms;
    for (std::size_t q = 0; q < nr; ++q)
      terms.push_back({&*r.box_behnken.responses[q].analysis, s.responses[q].target_model(),
                       s.responses[q].sd_model(), s.responses[q].weight});
    std::vector<Eigen::VectorXd> starts;
    for (int i = 0; i < r.box_behnken.design.coded.rows(); ++i)
      starts.push_back(r.box_behnken.design.coded.row(i).transpose());
    JointOptions jo;
    jo.seed = s.seed;
    const JointPoint best = minimise_joint(terms, starts, jo);
    for (std::size_t j = 0; j < chosen.size(); ++j)
      chosen_actual[static_cast<int>(j)] = bbd_f[j].to_actual(best.coded[static_cast<int>(j)]);
    predicted_model = best.predicted;
    r.joint_objective = best.objective;
    for (std::size_t q = 0; q < nr; ++q) {
      const Analysis& a = *r.box_behnken.responses[q].analysis;
      write_surface_slices(out_dir / fmt::format("surface_slices{}.svg", file_suffix(s, q)), a,
                           best.coded, s.responses[q].target_model(),
                           surface_label(s.responses[q]));
      const auto files = write_surface_pairs(out_dir, a, best.coded, s.responses[q].target_model(),
                                             surface_label(s.responses[q]), file_suffix(s, q),
                                             r.box_behnken.log_factor);
      r.surface_plots.insert(r.surface_plots.end(), files.begin(), files.end());
    }
    Tradeoff t;
    // The front's sweep starts from the design points, the joint optimum and fewer random points.
    JointOptions jf = jo;
    jf.random_starts = 20;
    std::vector<Eigen::VectorXd> front_starts = starts;
    front_starts.push_back(best.coded);
    for (const auto& p : pareto_front(terms, front_starts, s.pareto_points, jf)) {
      Tradeoff::Point tp;
      tp.lambda = p.lambda;
      for (std::size_t j = 0; j < chosen.size(); ++j)
        tp.setting[s.factors[chosen[j]].name] = s.factors[chosen[j]].from_design(
            bbd_f[j].to_actual(p.point.coded[static_cast<int>(j)]));
      for (std::size_t q = 0; q < nr; ++q)
        tp.predicted.push_back(s.responses[q].from_model(p.point.predicted[q]));
      tp.misfit = p.point.misfit;
      t.front.push_back(tp);
    }
    t.both_met = all_met(best);
    const ResponseSpec& a = s.responses[0];
    const ResponseSpec& c = s.responses[1];
    auto far = [](const ResponseSpec& q, double z, double y) {
      return q.log ? fmt::format("{:.1f} sd, ×{:.3g} of the target", std::abs(z), y / q.target)
                   : fmt::format("{:.1f} sd, {:+.3g} {}", std::abs(z), y - q.target, q.unit);
    };
    const double ya = a.from_model(best.predicted[0]), yc = c.from_model(best.predicted[1]);
    if (t.both_met) {
      t.sentence = fmt::format(
          "Both targets are met within their uncertainty on the fitted surfaces: {} {} "
          "({:+.2f} sd), {} {} ({:+.2f} sd).",
          a.name, value_text(a, ya), best.misfit[0], c.name, value_text(c, yc), best.misfit[1]);
    } else {
      const auto& ends_a = t.front.back();   // λ = 1: the first response alone
      const auto& ends_c = t.front.front();  // λ = 0: the second alone
      t.sentence = fmt::format(
          "Both targets cannot be met inside the Box–Behnken region: the best compromise (weights "
          "{:.3g} : {:.3g}) "
          "gives {} {} ({} from its target) and {} {} ({}). Meeting {} alone leaves {} at {} "
          "({:+.1f} sd); "
          "meeting {} alone leaves {} at {} ({:+.1f} sd).",
          a.weight, c.weight, a.name, value_text(a, ya), far(a, best.misfit[0], ya), c.name,
          value_text(c, yc), far(c, best.misfit[1], yc), a.name, c.name,
          value_text(c, ends_a.predicted[1]), ends_a.misfit[1], c.name, a.name,
          value_text(a, ends_c.predicted[0]), ends_c.misfit[0]);
    }
    spdlog::info("calibrate: {}", t.sentence);
    r.tradeoff = std::move(t);
  } else {
    // No model for some response: the Box–Behnken run closest to the target(s).
    int best = 0;
    auto dist = [&](int i) {
      return s.multi()
                 ? observed_j(r.box_behnken, i)
                 : std::abs(r.box_behnken.responses[0].response[i] - s.responses[0].target_model());
    };
    for (int i = 0; i < r.box_behnken.responses[0].response.size(); ++i)
      if (dist(i) < dist(best)) best = i;
    chosen_actual = r.box_behnken.design.actual().row(best).transpose();
    for (std::size_t q = 0; q < nr; ++q)
      predicted_model[q] = r.box_behnken.responses[q].response[best];
    r.joint_objective = observed_j(r.box_behnken, best);
  }
  for (const auto& f : s.factors) r.calibrated[f.name] = f.hold;
  for (std::size_t j = 0; j < chosen.size(); ++j)
    r.calibrated[s.factors[chosen[j]].name] =
        s.factors[chosen[j]].from_design(chosen_actual[static_cast<int>(j)]);

  // ---- 5. validation: new seeds (after every seed the design stages used) at the chosen setting
  Params p;
  for (const auto& f : s.factors) p[f.key] = r.calibrated[f.name];
  constexpr std::uint64_t kValidationSeedOffset = 1000;
  const Grid v =
      runner.evaluate({p}, s.seed + kValidationSeedOffset, s.validation_runs, "validation");
  for (std::size_t q = 0; q < nr; ++q) {
    ResponseResult& rr = r.responses[q];
    const ResponseSpec& spec = s.responses[q];
    rr.predicted = spec.from_model(predicted_model[q]);
    rr.predicted_misfit = (predicted_model[q] - spec.target_model()) / spec.sd_model();
    for (const auto& rec : v[q].front()) {
      rr.validation.push_back(rec.value);
      rr.validation_wall_s += rec.wall_s;
      if (rec.time_step_s > 0) rr.time_step_s = rec.time_step_s;
    }
    rr.validation_mean = std::accumulate(rr.validation.begin(), rr.validation.end(), 0.0) /
                         static_cast<double>(rr.validation.size());
    rr.validation_sd = sample_sd(rr.validation, rr.validation_mean);
    rr.validation_misfit =
        (spec.to_model(rr.validation_mean) - spec.target_model()) / spec.sd_model();
  }
  const ResponseResult& primary = r.responses.front();
  r.predicted = primary.predicted;
  r.validation = primary.validation;
  r.validation_mean = primary.validation_mean;
  r.validation_sd = primary.validation_sd;
  r.relative_error_pct =
      100.0 * std::abs(r.validation_mean - s.responses[0].target) / s.responses[0].target;
  r.wall_s = seconds_since(t0);
  if (r.tradeoff) write_tradeoff_svg(out_dir / "tradeoff.svg", s, r);
  write_file_atomic(out_dir / "report.md", report_markdown(s, r));
  return r;
}

nlohmann::json workflow_json(const WorkflowSettings& s, const WorkflowResult& r) {
  nlohmann::json screening = nlohmann::json::array();
  for (const auto& st : r.screening) screening.push_back(stage_json(st, s));
  const auto& bbd0 = r.box_behnken.responses.front().analysis;
  nlohmann::json sol = !s.multi() && bbd0 ? solutions_json(*bbd0, r.solutions) : nlohmann::json();
  nlohmann::json responses = nlohmann::json::object();
  for (std::size_t q = 0; q < s.responses.size(); ++q) {
    const auto& spec = s.responses[q];
    const auto& rr = r.responses[q];
    responses[spec.name] = {{"unit", spec.unit == "°" ? "deg" : spec.unit},
                            {"target", spec.target},
                            {"uncertainty", spec.uncertainty},
                            {"weight", spec.weight},
                            {"log_response", spec.log},
                            {"predicted", rr.predicted},
                            {"predicted_misfit_sd", rr.predicted_misfit},
                            {"validation", rr.validation},
                            {"validation_mean", rr.validation_mean},
                            {"validation_sd", rr.validation_sd},
                            {"validation_misfit_sd", rr.validation_misfit},
                            {"significant_factors", rr.significant},
                            {"surface_significant", rr.surface_significant},
                            {"time_step_s", rr.time_step_s},
                            {"validation_wall_s", rr.validation_wall_s}};
  }
  nlohmann::json j{{"calibrated", r.calibrated},
                   {"significant_factors", r.significant},
                   {"chosen_factors", r.chosen},
                   {"screening", screening},
                   {"steepest", stage_json(r.steepest, s)},
                   {"steepest_best_run", r.steepest_best + 1},
                   {"box_behnken", stage_json(r.box_behnken, s)},
                   {"target_solutions", sol},
                   {"responses", responses},
                   {"runs_executed", r.runs_executed},
                   {"runs_reused", r.runs_reused},
                   {"runs_wall_s", r.runs_wall_s},
                   {"surface_significant", r.surface_significant},
                   {"calibration_wall_s", r.wall_s}};
  // The CLI.md keys of the repose calibration.
  for (std::size_t q = 0; q < s.responses.size(); ++q) {
    if (s.responses[q].name != "repose_angle") continue;
    const auto& rr = r.responses[q];
    j["predicted_angle_deg"] = rr.predicted;
    j["validation_angles_deg"] = rr.validation;
    j["validation_mean_deg"] = rr.validation_mean;
    j["validation_sd_deg"] = rr.validation_sd;
    j["relative_error_pct"] =
        100.0 * std::abs(rr.validation_mean - s.responses[q].target) / s.responses[q].target;
    j["target_angle_deg"] = s.responses[q].target;
  }
  if (!j.contains("relative_error_pct")) j["relative_error_pct"] = r.relative_error_pct;
  if (r.tradeoff) {
    nlohmann::json front = nlohmann::json::array();
    for (const auto& p : r.tradeoff->front)
      front.push_back({{"lambda", p.lambda},
                       {"setting", p.setting},
                       {"predicted", p.predicted},
                       {"misfit_sd", p.misfit}});
    j["tradeoff"] = {{"responses", {s.responses[0].name, s.responses[1].name}},
                     {"both_met", r.tradeoff->both_met},
                     {"joint_objective", r.joint_objective},
                     {"conclusion", r.tradeoff->sentence},
                     {"front", front}};
  }
  return j;
}

}  // namespace auger::calibrate
