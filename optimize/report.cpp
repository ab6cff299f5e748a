#include "optimize/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "core/files.hpp"
#include "io/plot.hpp"
#include "optimize/design.hpp"

namespace auger::optimize {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

double num(const json& j, double fallback = std::nan("")) {
  return j.is_number() ? j.get<double>() : fallback;
}

std::string g4(const json& j) {
  return j.is_number() ? fmt::format("{:.4g}", j.get<double>()) : std::string("–");
}

/// Axis title of the objective, with its unit (optimize/drill_chain.hpp defines the objectives).
std::string objective_axis(const json& summary) {
  const std::string o = summary.value("objective", "objective");
  if (o == "mean_power") return "mean drilling power M ω + Fy v (W)";
  if (o == "peak_power") return "peak power M_max n / 9550 (W)";
  if (o == "energy_per_hole") return "energy per hole (J)";
  return o;
}

struct Row {
  std::vector<double> x;
  double objective = std::nan("");
  std::vector<double> g;
  bool ok = false, feasible = false;
  json extra;
};

/// The store's rows; `names` and `limits` of the constraints in the store's order.
std::vector<Row> read_rows(const fs::path& store, std::vector<std::string>& names,
                           std::vector<double>& limits) {
  std::vector<Row> rows;
  std::ifstream in(store);
  if (!in) return rows;
  json j;
  try {
    j = json::parse(in);
  } catch (const std::exception&) {
    return rows;
  }
  names.clear();
  limits.clear();
  for (const auto& n : j.value("constraints", json::array())) names.push_back(n.get<std::string>());
  for (const auto& l : j.value("constraint_limits", json::array())) limits.push_back(num(l));
  if (limits.size() != names.size()) return {};
  for (const auto& e : j.value("evaluations", json::array())) {
    Row r;
    for (const auto& v : e["x"]) r.x.push_back(num(v));
    r.ok = e.value("ok", false);
    r.objective = num(e["objective"]);
    for (const auto& v : e["constraints"]) r.g.push_back(num(v));
    r.feasible = r.ok && r.g.size() == limits.size();
    for (std::size_t k = 0; r.feasible && k < limits.size(); ++k) r.feasible = r.g[k] <= limits[k];
    r.extra = e.value("extra", json::object());
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace

void write_study_report(const fs::path& out_dir, const json& summary, const fs::path& store) {
  const auto& names = auger_design_variable_names();
  // Named copies: iterating .items() of a temporary would dangle.
  const json constraints = summary.value("constraints", json::object());
  const json surrogates = summary.value("surrogates", json::object());
  std::vector<std::string> cnames;
  std::vector<double> limits;
  const std::vector<Row> rows = read_rows(store, cnames, limits);
  double evaluation_s = 0;
  for (const auto& r : rows) evaluation_s += num(r.extra.value("wall_s", json()), 0.0);
  std::vector<double> xopt;
  for (const auto& n : names) xopt.push_back(num(summary["optimum"].value(n, json())));

  // Convergence: every evaluation, and the best feasible objective so far.
  io::Plot conv{
      "Design study: objective of each evaluation", "evaluation", objective_axis(summary), {}};
  io::PlotSeries all{"evaluated", {}, {}, true}, bad{"infeasible", {}, {}, true},
      best{"best feasible so far", {}, {}, false};
  double best_so_far = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (!rows[i].ok) continue;
    (rows[i].feasible ? all : bad).x.push_back(static_cast<double>(i + 1));
    (rows[i].feasible ? all : bad).y.push_back(rows[i].objective);
    if (rows[i].feasible) best_so_far = std::min(best_so_far, rows[i].objective);
    best.x.push_back(static_cast<double>(i + 1));
    best.y.push_back(std::isfinite(best_so_far) ? best_so_far : std::nan(""));
  }
  conv.series = {all, bad, best};
  io::write_svg_plot(out_dir / "convergence.svg", conv);

  // The objective over the design space, one variable at a time.
  std::vector<std::string> plots;
  for (std::size_t v = 0; v < names.size(); ++v) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& r : rows)
      if (r.x.size() == names.size()) lo = std::min(lo, r.x[v]), hi = std::max(hi, r.x[v]);
    if (!(hi > lo)) continue;  // fixed
    io::Plot p{
        fmt::format("Objective against {}", names[v]), names[v], objective_axis(summary), {}};
    io::PlotSeries f{"feasible", {}, {}, true}, inf{"infeasible", {}, {}, true},
        o{"optimum", {}, {}, true};
    for (const auto& r : rows) {
      if (!r.ok || r.x.size() != names.size()) continue;
      (r.feasible ? f : inf).x.push_back(r.x[v]);
      (r.feasible ? f : inf).y.push_back(r.objective);
    }
    if (std::isfinite(xopt[v]) && summary["power_w"].is_number()) {
      o.x.push_back(xopt[v]);
      o.y.push_back(summary["power_w"].get<double>());
    }
    p.series = {f, inf, o};
    const std::string file = fmt::format("power_vs_{}.svg", names[v]);
    io::write_svg_plot(out_dir / file, p);
    plots.push_back(file);
  }

  // Constraints as value / limit.
  io::Plot cp{"Constraints of each evaluation (value / limit; <= 1 holds)",
              "evaluation",
              "value / limit",
              {}};
  for (std::size_t k = 0; k < cnames.size(); ++k) {
    io::PlotSeries s{cnames[k], {}, {}, true};
    for (std::size_t i = 0; i < rows.size(); ++i)
      if (rows[i].ok && k < rows[i].g.size() && limits[k] != 0) {
        s.x.push_back(static_cast<double>(i + 1));
        s.y.push_back(rows[i].g[k] / limits[k]);
      }
    cp.series.push_back(s);
  }
  cp.series.push_back(
      {"limit", {1.0, std::max<double>(2.0, static_cast<double>(rows.size()))}, {1.0, 1.0}, false});
  io::write_svg_plot(out_dir / "constraints.svg", cp);

  // Trust-region history.
  io::Plot tr{"Trust-region rounds",
              "round",
              "radius (scaled units) / objective (scaled by first evaluated)",
              {}};
  io::PlotSeries rad{"radius", {}, {}, false}, pred{"predicted objective / f0", {}, {}, true},
      act{"evaluated objective / f0", {}, {}, true};
  double f0 = 0;
  for (const auto& r : rows)
    if (r.ok && std::isfinite(r.objective) && r.objective != 0) {
      f0 = std::abs(r.objective);
      break;
    }
  for (const auto& h : summary.value("history", json::array())) {
    const double round = num(h["round"]);
    rad.x.push_back(round);
    rad.y.push_back(num(h["radius"]));
    if (f0 > 0 && h.contains("predicted")) {
      pred.x.push_back(round);
      pred.y.push_back(num(h["predicted"]["objective"]) / f0);
    }
    if (f0 > 0 && h.contains("actual") && h["actual"].value("ok", false)) {
      act.x.push_back(round);
      act.y.push_back(num(h["actual"]["objective"]) / f0);
    }
  }
  tr.series = {rad, pred, act};
  io::write_svg_plot(out_dir / "trust_region.svg", tr);

  // report.md
  std::string md;
  md += "# Design study (auger optimize)\n\n";
  md += fmt::format(
      "Minimise **{}** over the design variables below, subject to the constraints, with "
      "surrogates "
      "fitted to DEM drilling + FEM blade evaluations (optimize/README.md).\n\n",
      summary.value("objective", "mean_power"));
  const auto sets = summary.value("evaluation_set", json::array());
  if (!sets.empty()) {
    md += fmt::format(
        "Study evaluations drill a reduced case (optimize.evaluation.set): `{}`; hole depth {} m, "
        "evaluation depth {} m.\n\n",
        sets.dump(), g4(summary["hole_depth_m"]), g4(summary["evaluation_depth_m"]));
  }
  md += fmt::format(
      "Stop: **{}** after {} rounds; {} evaluations ({} new, {} from the store, {} failed); this "
      "run "
      "{:.0f} s for the study and {:.0f} s in all; the evaluations took {:.0f} s together (child "
      "processes, in parallel where the study ran with several threads).\n\n",
      summary.value("stop_reason", "?"), summary.value("rounds", 0),
      summary.value("evaluations", 0), summary.value("evaluations_new", 0),
      summary.value("evaluations_cached", 0), summary.value("evaluations_failed", 0),
      num(summary["study_wall_s"], 0), num(summary["wall_s"], 0), evaluation_s);
  md += "## Optimum\n\n| variable | value |\n|---|---|\n";
  for (std::size_t v = 0; v < names.size(); ++v)
    md += fmt::format("| {} | {:.5g} |\n", names[v], xopt[v]);
  md += fmt::format("\nObjective at the optimum: evaluated {} (surrogate {}).\n\n",
                    g4(summary["power_w"]), g4(summary["predicted_power_w"]));
  md += "| constraint | value | limit | active | multiplier (scaled) |\n|---|---|---|---|---|\n";
  for (const auto& [name, c] : constraints.items())
    md += fmt::format("| {} | {} | {} | {} | {} |\n", name, g4(c["value"]), g4(c["limit"]),
                      c.value("active", false) ? "yes" : "no", g4(c.value("multiplier", json())));
  if (summary.contains("active_bounds") && !summary["active_bounds"].empty())
    md += fmt::format("\nVariables on a bound of the design space: {}.\n",
                      summary["active_bounds"].dump());
  if (summary.contains("verified")) {
    const json& v = summary["verified"];
    md += "\n## The optimum with the full model\n\n";
    if (v.value("ok", false)) {
      md += fmt::format(
          "Full-fidelity DEM + FEM run (no reductions, ParaView series in `optimum/`): objective "
          "{}; "
          "every constraint holds: **{}**.\n\n| constraint | value | limit | holds "
          "|\n|---|---|---|---|\n",
          g4(v["power_w"]), v.value("all_satisfied", false) ? "yes" : "NO");
      for (const auto& [name, c] : v["constraints"].items())
        md += fmt::format("| {} | {} | {} | {} |\n", name, g4(c["value"]), g4(c["limit"]),
                          c.value("satisfied", false) ? "yes" : "no");
      const json& e = v.value("extra", json::object());
      md += fmt::format(
          "\nPeak torque {} N·m, mean torque {} N·m, paper power M n / 9550 = {} kW, safety factor "
          "{}, "
          "holes to the wear allowance {}; run folder `{}`.\n",
          g4(e.value("max_torque_nm", json())), g4(e.value("mean_torque_nm", json())),
          g4(e.value("power_paper_kw", json())), g4(e.value("safety_factor", json())),
          g4(e.value("holes_to_wear_allowance", json())), e.value("dir", std::string("?")));
    } else {
      md += fmt::format("The full-fidelity run failed: {}\n", v.value("error", std::string("?")));
    }
  }
  md +=
      "\n## Surrogates\n\n| output | chosen | LOO RMSE quadratic | LOO RMSE GP "
      "|\n|---|---|---|---|\n";
  for (const auto& [name, s] : surrogates.items())
    md +=
        fmt::format("| {} | {} | {} | {} |\n", name, s.value("chosen", std::string("?")),
                    g4(s.value("loo_rmse_quadratic", json())), g4(s.value("loo_rmse_gp", json())));
  md +=
      "\n## Trust-region rounds\n\n| round | radius | predicted | evaluated | ratio | action "
      "|\n|---|---|---|---|---|---|\n";
  for (const auto& h : summary.value("history", json::array()))
    md += fmt::format("| {} | {} | {} | {} | {} | {} |\n", h.value("round", 0), g4(h["radius"]),
                      g4(h.contains("predicted") ? h["predicted"]["objective"] : json()),
                      g4(h.contains("actual") ? h["actual"].value("objective", json()) : json()),
                      g4(h["ratio"]), h.value("action", std::string("?")));
  md += "\n## Evaluations\n\n| # | ";
  for (const auto& n : names) md += n + " | ";
  md += "objective | ";
  for (const auto& c : cnames) md += c + " | ";
  md += "feasible | wall s |\n|";
  for (std::size_t k = 0; k < names.size() + cnames.size() + 4; ++k) md += "---|";
  md += "\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    md += fmt::format("| {} | ", i + 1);
    for (double v : rows[i].x) md += fmt::format("{:.4g} | ", v);
    md += fmt::format("{} | ", rows[i].ok ? fmt::format("{:.4g}", rows[i].objective) : "failed");
    for (std::size_t k = 0; k < cnames.size(); ++k)
      md += k < rows[i].g.size() && std::isfinite(rows[i].g[k])
                ? fmt::format("{:.4g} | ", rows[i].g[k])
                : "– | ";
    md += fmt::format("{} | {} |\n", rows[i].feasible ? "yes" : "no",
                      g4(rows[i].extra.value("wall_s", json())));
  }
  md +=
      "\n## Plots\n\n![convergence](convergence.svg)\n![constraints](constraints.svg)\n![trust "
      "region](trust_region.svg)\n";
  for (const auto& p : plots) md += fmt::format("![{}]({})\n", p, p);
  write_file_atomic(out_dir / "report.md", md);
}

void write_table_report(const fs::path& out_dir, const json& s) {
  std::string md = "# Design study on published runs (auger optimize --table)\n\n";
  md += fmt::format(
      "Table: `{}` ({} runs). Surrogate of the peak torque M(n, v): {} (leave-one-out RMSE: "
      "quadratic "
      "{} N·m, GP {} N·m). Minimise P = M · 2πn/60 subject to the time per hole.\n\n",
      s.value("table", std::string("?")), s.value("evaluations", 0),
      s["surrogate"].value("chosen", std::string("?")),
      g4(s["surrogate"].value("loo_rmse_quadratic_nm", json())),
      g4(s["surrogate"].value("loo_rmse_gp_nm", json())));
  if (!s["optimum"].is_object()) {
    md += fmt::format("No optimum found (Ipopt: {}).\n", s.value("ipopt_status", std::string("?")));
  } else {
    md += fmt::format(
        "| speed_rpm | feed_m_s | M (N·m) | P (W) | P = M n / 9550 (kW) |\n|---|---|---|---|---|\n"
        "| {:.4g} | {:.4g} | {} | {} | {} |\n\n",
        num(s["optimum"]["speed_rpm"]), num(s["optimum"]["feed_m_s"]), g4(s["max_torque_nm"]),
        g4(s["power_w"]), g4(s["power_paper_kw"]));
    for (const auto& [name, c] : s["constraints"].items())
      md += fmt::format("Constraint {}: {} (limit {}), active: {}.\n", name, g4(c["value"]),
                        g4(c["limit"]), c.value("active", false) ? "yes" : "no");
    md += "\nThe seed paper's optimum: n = 100 rpm, v = 0.05 m/s, M = 30 N·m, P = 0.314 kW.\n";
  }
  write_file_atomic(out_dir / "report.md", md);
}

}  // namespace auger::optimize
