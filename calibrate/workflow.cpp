#include "calibrate/workflow.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <numeric>
#include <thread>

#include "calibrate/report.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "io/plot.hpp"

namespace auger::calibrate {
namespace {

using Clock = std::chrono::steady_clock;
using Params = std::map<std::string, double>;  // config key → value

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// The parameter set of one design row: every factor's key, chosen factors from the row, the
/// others at their hold value.
Params row_params(const WorkflowSettings& s, const std::vector<int>& columns, const Eigen::RowVectorXd& actual) {
  Params p;
  for (const auto& f : s.factors) p[f.key] = f.hold;
  for (std::size_t j = 0; j < columns.size(); ++j) p[s.factors[columns[j]].key] = actual[static_cast<int>(j)];
  return p;
}

/// Runs every (row, seed) of a stage: stored ones are read back, the rest run in parallel
/// batches of `parallel_runs` workers, each result stored as soon as it is known.
class Runner {
 public:
  Runner(const Config& base, const WorkflowSettings& s, const VirtualTest& test, const RunStore& store,
         WorkflowResult& totals)
      : base_(base), s_(s), test_(test), store_(store), totals_(totals) {}

  /// Mean response of each parameter set over `seeds` (seed, seed+1, ...).
  std::vector<std::vector<double>> evaluate(const std::vector<Params>& points, std::uint64_t seed0, int seeds,
                                            const std::string& stage) {
    struct Job {
      std::size_t point;
      int k;
      std::uint64_t seed;
    };
    std::vector<std::vector<double>> out(points.size(), std::vector<double>(seeds, NAN));
    std::vector<Job> todo;
    for (std::size_t i = 0; i < points.size(); ++i) {
      // Replicates (e.g. Box–Behnken centre runs) are independent tests: the n-th repeat of a
      // parameter set in this stage takes the seeds after those of the earlier repeats.
      const auto repeat = static_cast<std::uint64_t>(std::count(points.begin(), points.begin() + static_cast<std::ptrdiff_t>(i), points[i]));
      for (int k = 0; k < seeds; ++k) {
        const std::uint64_t seed = seed0 + repeat * static_cast<std::uint64_t>(seeds) + static_cast<std::uint64_t>(k);
        if (auto v = store_.find(points[i], seed)) {
          out[i][k] = *v;
          ++totals_.runs_reused;
          totals_.runs_wall_s += store_.find_wall_s(points[i], seed).value_or(0.0);
        } else {
          todo.push_back({i, k, seed});
        }
      }
    }
    if (todo.empty()) return out;
    spdlog::info("calibrate {}: {} runs to do ({} stored)", stage, todo.size(), points.size() * seeds - todo.size());
    std::atomic<std::size_t> next{0};
    std::mutex mutex;
    std::exception_ptr failure;
    auto worker = [&]() {
      while (true) {
        {
          const std::lock_guard<std::mutex> lock(mutex);
          if (failure) return;
        }
        const std::size_t j = next.fetch_add(1);
        if (j >= todo.size()) return;
        const Job& job = todo[j];
        try {
          Config cfg = base_;
          for (const auto& [key, value] : points[job.point]) cfg.set_number(key, value, "calibrate");
          const auto t0 = Clock::now();
          const double y = test_(RunRequest{&cfg, job.seed, s_.threads_per_run});
          if (!std::isfinite(y)) throw RunError(fmt::format("calibrate {}: the virtual test returned {}", stage, y));
          store_.put(points[job.point], job.seed, y, seconds_since(t0));
          const std::lock_guard<std::mutex> lock(mutex);
          out[job.point][job.k] = y;
          ++totals_.runs_executed;
          totals_.runs_wall_s += seconds_since(t0);
          spdlog::info("calibrate {}: run {} seed {} → {:.3f} ({:.1f} s)", stage, job.point + 1, job.seed, y,
                       seconds_since(t0));
        } catch (...) {
          const std::lock_guard<std::mutex> lock(mutex);
          if (!failure) failure = std::current_exception();
        }
      }
    };
    const int n = std::max(1, std::min<int>(s_.parallel_runs, static_cast<int>(todo.size())));
    std::vector<std::thread> pool;
    for (int t = 0; t < n; ++t) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
    if (failure) std::rethrow_exception(failure);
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
StageResult run_stage(Runner& runner, const WorkflowSettings& s, const std::string& name, Design design,
                      const std::vector<int>& columns, int seeds, std::uint64_t seed0) {
  StageResult st;
  st.name = name;
  st.design = std::move(design);
  const Eigen::MatrixXd actual = st.design.actual();
  std::vector<Params> points;
  for (int i = 0; i < actual.rows(); ++i) points.push_back(row_params(s, columns, actual.row(i)));
  st.per_seed = runner.evaluate(points, seed0, seeds, name);
  st.response.resize(static_cast<int>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i)
    st.response[static_cast<int>(i)] =
        std::accumulate(st.per_seed[i].begin(), st.per_seed[i].end(), 0.0) / static_cast<double>(seeds);
  return st;
}

Dataset dataset_of(const StageResult& st) {
  Dataset d;
  for (const auto& f : st.design.factors) d.factor_names.push_back(f.name);
  d.x = st.design.actual();
  d.y = st.response;
  d.response = "repose_angle_deg";
  return d;
}

/// Fit, or leave the analysis empty with a logged reason (a response that does not vary, e.g.
/// every run a standing face, cannot be analysed; the report says so).
std::optional<Analysis> try_analyze(const StageResult& st, ModelKind kind) {
  try {
    return analyze(dataset_of(st), kind, st.design.factors);
  } catch (const InputError& e) {
    spdlog::warn("calibrate {}: no model: {}", st.name, e.what());
    return std::nullopt;
  }
}

std::string markdown_design_table(const StageResult& st) {
  std::string t = "| run |";
  for (const auto& f : st.design.factors) t += fmt::format(" {} |", f.name);
  const std::size_t seeds = st.per_seed.empty() ? 0 : st.per_seed[0].size();
  t += " angle (mean) |";
  if (seeds > 1) t += " per seed |";
  t += "\n|---|";
  for (std::size_t j = 0; j < st.design.factors.size(); ++j) t += "---|";
  t += seeds > 1 ? "---|---|\n" : "---|\n";
  const Eigen::MatrixXd a = st.design.actual();
  for (int i = 0; i < a.rows(); ++i) {
    t += fmt::format("| {} |", i + 1);
    for (int j = 0; j < a.cols(); ++j) t += fmt::format(" {:.4g} |", a(i, j));
    t += fmt::format(" {:.2f} |", st.response[i]);
    if (seeds > 1) {
      std::string ps;
      for (double v : st.per_seed[i]) ps += fmt::format("{}{:.2f}", ps.empty() ? "" : ", ", v);
      t += " " + ps + " |";
    }
    t += "\n";
  }
  return t;
}

/// Pareto chart of the standardised screening effects |t| = |b| / se with the two-sided 95 %
/// t limit (Design-Expert's Pareto chart).
void write_pareto(const std::filesystem::path& path, const StageResult& st) {
  if (!st.analysis) return;
  std::vector<std::pair<double, std::string>> e;
  for (const auto& term : st.analysis->terms) {
    const double se = term.std_error.size() ? term.std_error[0] : 0;
    const double t = se > 0 ? std::abs(term.coef_coded[0]) / se : 0;
    e.emplace_back(t, term.name);
  }
  std::sort(e.begin(), e.end(), [](auto& a, auto& b) { return a.first > b.first; });
  std::vector<std::string> labels;
  std::vector<double> values;
  for (auto& [v, n] : e) labels.push_back(n), values.push_back(v);
  io::write_svg_bars(path, fmt::format("Pareto chart of the {} effects (|t|)", st.name), labels, values,
                     st.analysis->t_crit_95, "t limit (95 %)");
}

/// Line plots through the chosen optimum: each factor swept over its coded range −1..1, the
/// others at the optimum (slices of the response surface).
void write_surface_slices(const std::filesystem::path& path, const Analysis& a, const Eigen::VectorXd& opt_coded,
                          double target) {
  io::Plot plot;
  plot.title = "Response surface through the chosen setting";
  plot.x_label = "factor, coded (−1 … +1 of the Box–Behnken range)";
  plot.y_label = "predicted repose angle, deg";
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
/// (actual units, over the Box–Behnken range) at factor j's low, centre and high level, the other
/// factors at the chosen setting; with the target as a line (Design-Expert's interaction plot,
/// the 2-D reading of its 3-D surface). Returns the file names written.
std::vector<std::string> write_surface_pairs(const std::filesystem::path& dir, const Analysis& a,
                                             const Eigen::VectorXd& opt_coded, double target) {
  std::vector<std::string> files;
  constexpr int kPoints = 41;
  const int n = static_cast<int>(opt_coded.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {  // one picture per pair: i along the axis, j the curves
      const Factor& fi = a.factors[i];
      const Factor& fj = a.factors[j];
      io::Plot plot;
      plot.title = fmt::format("Response surface: {} × {} (others at the chosen setting)", fi.name, fj.name);
      plot.x_label = fmt::format("{} (actual units)", fi.name);
      plot.y_label = "predicted repose angle, deg";
      for (double cj : {-1.0, 0.0, 1.0}) {
        io::PlotSeries sr;
        sr.label = fmt::format("{} = {:.4g}", fj.name, fj.to_actual(cj));
        for (int k = 0; k < kPoints; ++k) {
          Eigen::VectorXd x = opt_coded;
          x[i] = -1.0 + 2.0 * k / (kPoints - 1);
          x[j] = cj;
          sr.x.push_back(fi.to_actual(x[i]));
          sr.y.push_back(a.predict_coded(x));
        }
        plot.series.push_back(sr);
      }
      plot.series.push_back({fmt::format("target {:.2f}", target), {fi.low, fi.high}, {target, target}, false});
      const std::string name = fmt::format("surface_{}_{}.svg", fi.name, fj.name);
      io::write_svg_plot(dir / name, plot);
      files.push_back(name);
    }
  return files;
}

std::string anova_p_text(const std::optional<double>& p) { return p ? fmt::format("{:.4f}", *p) : std::string("n/a"); }

std::string report_markdown(const WorkflowSettings& s, const WorkflowResult& r) {
  std::string md = "# Calibration report\n\n";
  md += fmt::format("Target response {:.2f}°; {} virtual test(s) per point; {} runs executed, {} read back from "
                    "runs/; this start took {:.0f} s wall; the runs themselves took {:.0f} s of wall time in all "
                    "({} at once, {} thread(s) each).\n\n",
                    s.target, s.seeds_per_point, r.runs_executed, r.runs_reused, r.wall_s, r.runs_wall_s,
                    s.parallel_runs, s.threads_per_run);
  md += "## Factors\n\n| factor | key | working range | paper range | held at |\n|---|---|---|---|---|\n";
  for (const auto& f : s.factors)
    md += fmt::format("| {} | `{}` | {:.4g} … {:.4g} | {:.4g} … {:.4g} | {:.4g} |\n", f.name, f.key, f.low, f.high,
                      f.paper_low, f.paper_high, f.hold);
  for (const auto& st : r.screening) {
    md += fmt::format("\n## Screening: {}\n\n", st.name);
    md += markdown_design_table(st);
    if (st.analysis) {
      md += "\n```\n" + analysis_text(*st.analysis) + "```\n";
      md += fmt::format("\n![Pareto chart](pareto_{}.svg)\n", st.name);
    } else {
      md += "\nNo model could be fitted (the response does not vary: see the runs above).\n";
    }
  }
  md += "\nSignificant factors (working ranges, p < " + fmt::format("{}", s.significance) + "): ";
  md += r.significant.empty() ? std::string("none") : fmt::format("{}", fmt::join(r.significant, ", "));
  md += fmt::format("; carried on (largest |t|): {}.\n", fmt::join(r.chosen, ", "));
  md += "\n## Path of steepest ascent/descent\n\n" + markdown_design_table(r.steepest);
  md += fmt::format("\nClosest to the target: run {}.\n", r.steepest_best + 1);
  md += "\n## Box–Behnken design\n\n" + markdown_design_table(r.box_behnken);
  if (r.box_behnken.analysis) {
    md += "\n```\n" + analysis_text(*r.box_behnken.analysis) + "```\n";
    if (!r.surface_significant)
      md += fmt::format("\n**Warning: the quadratic model does not describe the response** (model p {}, lack of fit p "
                        "{}; significant means p < {}). The target search below reads a surface the runs do not "
                        "support: the chosen setting is then about the design centre, and only the validation "
                        "runs say what it gives. More virtual tests per point (calibrate.seeds_per_point) or a "
                        "narrower region help.\n",
                        anova_p_text(r.box_behnken.analysis->model.p),
                        anova_p_text(r.box_behnken.analysis->lack_of_fit ? r.box_behnken.analysis->lack_of_fit->p
                                                                         : std::nullopt),
                        s.significance);
    md += "\n## Target search\n\n```\n" + solutions_text(*r.box_behnken.analysis, r.solutions) + "```\n";
    md += "\n![Response-surface slices](surface_slices.svg)\n";
    for (const auto& f : r.surface_plots) md += fmt::format("\n![Response surface]({})\n", f);
  } else {
    md += "\nNo quadratic model (the response does not vary); the chosen point is the design run closest to "
          "the target.\n";
  }
  md += "\n## Chosen setting and validation\n\n| factor | value |\n|---|---|\n";
  for (const auto& [name, v] : r.calibrated) md += fmt::format("| {} | {:.4g} |\n", name, v);
  md += fmt::format("\nPredicted {:.2f}°; validation runs: {:.2f}°; mean {:.2f}° ± {:.2f}° (sample sd); relative "
                    "error of the mean to the target {:.2f} %.\n",
                    r.predicted, fmt::join(r.validation, "°, "), r.validation_mean, r.validation_sd, r.relative_error_pct);
  return md;
}

nlohmann::json stage_json(const StageResult& st) {
  nlohmann::json rows = nlohmann::json::array();
  const Eigen::MatrixXd a = st.design.actual();
  for (int i = 0; i < a.rows(); ++i) {
    nlohmann::json row;
    for (int j = 0; j < a.cols(); ++j) row[st.design.factors[j].name] = a(i, j);
    row["response"] = st.response[i];
    row["per_seed"] = st.per_seed[i];
    rows.push_back(row);
  }
  nlohmann::json j{{"name", st.name}, {"kind", st.design.kind}, {"runs", rows}};
  if (st.analysis) j["anova"] = analysis_json(*st.analysis);
  return j;
}

}  // namespace

WorkflowSettings read_workflow_settings(const Config& cfg, std::uint64_t seed) {
  WorkflowSettings s;
  const std::size_t n = cfg.array_size("calibrate.factors");
  if (n < 3 || n > 11) cfg.fail("calibrate.factors", "3 to 11 factors (Plackett–Burman 12 runs)");
  for (std::size_t i = 0; i < n; ++i) {
    const Config e = cfg.element("calibrate.factors", i);
    CalibrationFactor f;
    f.name = e.string("name");
    f.key = e.string("key");
    if (!cfg.has(f.key)) e.fail("key", "a numeric key of the configuration, e.g. pairs.soil_soil.restitution");
    (void)cfg.number(f.key);  // InputError when the key is not a number
    f.limit_low = e.number("limit_low");
    f.limit_high = e.number("limit_high");
    if (!(f.limit_low < f.limit_high)) e.fail("limit_high", "above limit_low");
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
  s.target = cfg.number("calibrate.target_angle_deg", 0.0, 90.0);
  s.seeds_per_point = static_cast<int>(cfg.integer("calibrate.seeds_per_point", 1, 100));
  s.parallel_runs = static_cast<int>(cfg.integer("calibrate.parallel_runs", 1, 1024));
  s.threads_per_run = static_cast<int>(cfg.integer("calibrate.threads_per_run", 1, 1024));
  s.significance = cfg.number("calibrate.significance", 1e-6, 0.5);
  s.chosen_factors = static_cast<int>(cfg.integer("calibrate.chosen_factors", 3, std::min<std::int64_t>(5, n)));
  s.steepest_points = static_cast<int>(cfg.integer("calibrate.steepest_points", 2, 20));
  s.steepest_step_coded = cfg.number("calibrate.steepest_step_coded", 0.05, 2.0);
  s.centre_points = static_cast<int>(cfg.integer("calibrate.centre_points", 1, 20));
  s.validation_runs = static_cast<int>(cfg.integer("calibrate.validation_runs", 1, 100));
  s.screen_paper_ranges = cfg.boolean("calibrate.screen_paper_ranges");
  s.seed = seed;
  return s;
}

RunStore::RunStore(std::filesystem::path dir) : dir_(std::move(dir)) { ensure_directory(dir_); }

std::string RunStore::hash(const Params& params, std::uint64_t seed) {
  std::string text;
  for (const auto& [k, v] : params) text += fmt::format("{}={:.17g};", k, v);
  text += fmt::format("seed={}", seed);
  // FNV-1a, 64 bit (Fowler, Noll, Vo): stable across platforms and runs.
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

std::optional<double> RunStore::find_wall_s(const Params& params, std::uint64_t seed) const {
  if (!find(params, seed)) return std::nullopt;
  const auto j = nlohmann::json::parse(read_file(dir_ / (hash(params, seed) + ".json")), nullptr, false);
  return j.is_object() && j.contains("wall_s") && j["wall_s"].is_number() ? j["wall_s"].get<double>() : 0.0;
}

std::optional<double> RunStore::find(const Params& params, std::uint64_t seed) const {
  const auto path = dir_ / (hash(params, seed) + ".json");
  if (!std::filesystem::exists(path)) return std::nullopt;
  const auto j = nlohmann::json::parse(read_file(path), nullptr, false);
  // A file of another parameter set under the same hash (a collision) or a damaged one is redone.
  if (j.is_discarded() || !j.contains("response") || j.value("seed", std::uint64_t{0}) != seed) return std::nullopt;
  for (const auto& [k, v] : params)
    if (!j["parameters"].contains(k) || j["parameters"][k].get<double>() != v) return std::nullopt;
  return j["response"].get<double>();
}

void RunStore::put(const Params& params, std::uint64_t seed, double response, double wall_s) const {
  nlohmann::json j{{"parameters", params}, {"seed", seed}, {"response", response}, {"wall_s", wall_s}};
  write_json_atomic(dir_ / (hash(params, seed) + ".json"), j);
}

WorkflowResult run_workflow(const Config& base, const WorkflowSettings& s, const VirtualTest& test,
                            const std::filesystem::path& out_dir) {
  const auto t0 = Clock::now();
  ensure_directory(out_dir);
  const RunStore store(out_dir / "runs");
  WorkflowResult r;
  Runner runner(base, s, test, store, r);
  const int k = static_cast<int>(s.factors.size());
  std::vector<int> all(k);
  std::iota(all.begin(), all.end(), 0);
  auto factors_of = [&](const std::vector<int>& cols, bool paper) {
    std::vector<Factor> f;
    for (int c : cols) {
      const auto& cf = s.factors[c];
      f.push_back({cf.name, paper ? cf.paper_low : cf.low, paper ? cf.paper_high : cf.high});
    }
    return f;
  };

  // ---- 1. screening (Plackett–Burman 12) over the working ranges, and the paper's for comparison
  for (bool paper : {false, true}) {
    if (paper && !s.screen_paper_ranges) continue;
    StageResult st = run_stage(runner, s, paper ? "screening_paper_ranges" : "screening",
                               plackett_burman_12(factors_of(all, paper)), all, s.seeds_per_point, s.seed);
    st.analysis = try_analyze(st, ModelKind::linear);
    write_pareto(out_dir / fmt::format("pareto_{}.svg", st.name), st);
    r.screening.push_back(std::move(st));
  }
  const StageResult& screen = r.screening.front();

  // The factors carried on: the largest |t| (all |t| are equal-se in an orthogonal design, so
  // this is the largest |effect|); significant ones are named in the report.
  std::vector<std::pair<double, int>> order;
  std::vector<double> coef(k, 0.0);
  if (screen.analysis) {
    for (int j = 0; j < k; ++j) {
      const auto& term = screen.analysis->terms[j];
      coef[j] = term.coef_coded[0];
      order.emplace_back(-std::abs(coef[j]), j);
      if (term.anova.p && *term.anova.p < s.significance) r.significant.push_back(s.factors[j].name);
    }
  } else {
    for (int j = 0; j < k; ++j) order.emplace_back(0.0, j);
  }
  std::stable_sort(order.begin(), order.end());
  std::vector<int> chosen;
  for (int j = 0; j < s.chosen_factors; ++j) chosen.push_back(order[j].second);
  std::sort(chosen.begin(), chosen.end());
  for (int c : chosen) r.chosen.push_back(s.factors[c].name);

  // ---- 2. path of steepest ascent (or descent) from the screening centre towards the target
  const std::vector<Factor> chosen_f = factors_of(chosen, false);
  std::vector<double> chosen_coef;
  for (int c : chosen) chosen_coef.push_back(coef[c]);
  const double centre_prediction = screen.analysis ? screen.analysis->intercept_coded : screen.response.mean();
  const bool ascent = s.target > centre_prediction;
  const bool flat = std::all_of(chosen_coef.begin(), chosen_coef.end(), [](double b) { return b == 0; });
  Design path = flat ? box_behnken(chosen_f, 1)  // no gradient: the path degenerates to the centre
                     : steepest_path_gradient(chosen_f, chosen_coef, std::vector<double>(chosen.size(), 0.0),
                                              s.steepest_step_coded, s.steepest_points, ascent);
  if (flat) path.coded = Eigen::MatrixXd::Zero(1, static_cast<int>(chosen.size()));
  // Stay inside the physical limits: a path point beyond them is clipped onto them.
  for (int i = 0; i < path.coded.rows(); ++i)
    for (std::size_t j = 0; j < chosen.size(); ++j) {
      const auto& cf = s.factors[chosen[j]];
      const double a = std::clamp(chosen_f[j].to_actual(path.coded(i, j)), cf.limit_low, cf.limit_high);
      path.coded(i, j) = chosen_f[j].to_coded(a);
    }
  path.standard_order.resize(path.coded.rows());
  std::iota(path.standard_order.begin(), path.standard_order.end(), 1);
  r.steepest = run_stage(runner, s, "steepest", path, chosen, s.seeds_per_point, s.seed);
  {
    double best = HUGE_VAL;
    for (int i = 0; i < r.steepest.response.size(); ++i)
      if (std::abs(r.steepest.response[i] - s.target) < best) best = std::abs(r.steepest.response[i] - s.target), r.steepest_best = i;
  }

  // ---- 3. Box–Behnken around the best path point: ± one path step per factor, inside the limits
  std::vector<Factor> bbd_f;
  const Eigen::RowVectorXd best_actual = r.steepest.design.actual().row(r.steepest_best);
  const double step_max = s.steepest_step_coded;
  const double bmax = flat ? 1.0 : std::abs(*std::max_element(chosen_coef.begin(), chosen_coef.end(),
                                                              [](double a, double b) { return std::abs(a) < std::abs(b); }));
  for (std::size_t j = 0; j < chosen.size(); ++j) {
    const auto& cf = s.factors[chosen[j]];
    // Half-range: the factor's own step along the path, at least a quarter of the working
    // half-range so the quadratic terms stay estimable for a factor with a small effect.
    const double step_coded = std::max(0.25, step_max * std::abs(chosen_coef[j]) / bmax);
    double half = step_coded * chosen_f[j].half_range();
    double lo = best_actual[static_cast<int>(j)] - half, hi = best_actual[static_cast<int>(j)] + half;
    if (lo < cf.limit_low) hi += cf.limit_low - lo, lo = cf.limit_low;
    if (hi > cf.limit_high) lo -= hi - cf.limit_high, hi = cf.limit_high;
    lo = std::max(lo, cf.limit_low);
    bbd_f.push_back({cf.name, lo, hi});
  }
  r.box_behnken = run_stage(runner, s, "box_behnken", box_behnken(bbd_f, s.centre_points), chosen,
                            s.seeds_per_point, s.seed);
  r.box_behnken.analysis = try_analyze(r.box_behnken, ModelKind::quadratic);
  if (r.box_behnken.analysis) {
    // The surface is worth reading when the model is significant and its lack of fit is not.
    const Analysis& a = *r.box_behnken.analysis;
    const bool lof_ok = !a.lack_of_fit || !a.lack_of_fit->p || *a.lack_of_fit->p >= s.significance;
    r.surface_significant = a.model.p && *a.model.p < s.significance && lof_ok;
    if (!r.surface_significant)
      spdlog::warn("calibrate: the Box–Behnken quadratic model does not describe the response (model p {}, lack of "
                   "fit p {}); the target search reads it anyway", anova_p_text(a.model.p),
                   anova_p_text(a.lack_of_fit ? a.lack_of_fit->p : std::nullopt));
  }

  // ---- 4. target search on the quadratic surface: every near-equivalent solution
  Eigen::VectorXd chosen_actual(static_cast<int>(chosen.size()));
  if (r.box_behnken.analysis) {
    const Analysis& a = *r.box_behnken.analysis;
    ResponseGoal goal;
    goal.goal = Goal::target;
    goal.target = s.target;
    // Design-Expert's limits are the observed range; widened to contain the target so that a
    // target just outside it still gets the nearest setting (d then stays below 1).
    goal.lower = std::min(a.y.minCoeff(), s.target) - 1e-9;
    goal.upper = std::max(a.y.maxCoeff(), s.target) + 1e-9;
    TargetSearchOptions opt;
    opt.seed = s.seed;
    r.solutions = optimise_target(a, goal, opt);
    if (r.solutions.empty()) throw RunError("calibrate: the target search found no setting");
    chosen_actual = r.solutions.front().actual;
    r.predicted = r.solutions.front().predicted;
    write_surface_slices(out_dir / "surface_slices.svg", a, r.solutions.front().coded, s.target);
    r.surface_plots = write_surface_pairs(out_dir, a, r.solutions.front().coded, s.target);
  } else {
    int best = 0;
    for (int i = 0; i < r.box_behnken.response.size(); ++i)
      if (std::abs(r.box_behnken.response[i] - s.target) < std::abs(r.box_behnken.response[best] - s.target)) best = i;
    chosen_actual = r.box_behnken.design.actual().row(best).transpose();
    r.predicted = r.box_behnken.response[best];
  }
  for (const auto& f : s.factors) r.calibrated[f.name] = f.hold;
  for (std::size_t j = 0; j < chosen.size(); ++j) r.calibrated[s.factors[chosen[j]].name] = chosen_actual[static_cast<int>(j)];

  // ---- 5. validation: new seeds (after every seed the design stages used) at the chosen setting
  Params p;
  for (const auto& f : s.factors) p[f.key] = r.calibrated[f.name];
  constexpr std::uint64_t kValidationSeedOffset = 1000;
  const auto v = runner.evaluate({p}, s.seed + kValidationSeedOffset, s.validation_runs, "validation");
  r.validation = v.front();
  r.validation_mean = std::accumulate(r.validation.begin(), r.validation.end(), 0.0) / static_cast<double>(r.validation.size());
  r.relative_error_pct = 100.0 * std::abs(r.validation_mean - s.target) / s.target;
  if (r.validation.size() > 1) {
    double ss = 0;
    for (double v : r.validation) ss += (v - r.validation_mean) * (v - r.validation_mean);
    r.validation_sd = std::sqrt(ss / static_cast<double>(r.validation.size() - 1));
  }
  r.wall_s = seconds_since(t0);
  write_file_atomic(out_dir / "report.md", report_markdown(s, r));
  return r;
}

nlohmann::json workflow_json(const WorkflowSettings& s, const WorkflowResult& r) {
  nlohmann::json screening = nlohmann::json::array();
  for (const auto& st : r.screening) screening.push_back(stage_json(st));
  nlohmann::json sol = r.box_behnken.analysis ? solutions_json(*r.box_behnken.analysis, r.solutions) : nlohmann::json();
  return {{"calibrated", r.calibrated},
          {"predicted_angle_deg", r.predicted},
          {"validation_angles_deg", r.validation},
          {"validation_mean_deg", r.validation_mean},
          {"validation_sd_deg", r.validation_sd},
          {"relative_error_pct", r.relative_error_pct},
          {"target_angle_deg", s.target},
          {"significant_factors", r.significant},
          {"chosen_factors", r.chosen},
          {"screening", screening},
          {"steepest", stage_json(r.steepest)},
          {"steepest_best_run", r.steepest_best + 1},
          {"box_behnken", stage_json(r.box_behnken)},
          {"target_solutions", sol},
          {"runs_executed", r.runs_executed},
          {"runs_reused", r.runs_reused},
          {"runs_wall_s", r.runs_wall_s},
          {"surface_significant", r.surface_significant},
          {"calibration_wall_s", r.wall_s}};
}

}  // namespace auger::calibrate
