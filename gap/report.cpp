// Markdown report and SVG plots of a gap diagnosis.
#include <fmt/format.h>

#include "core/files.hpp"
#include "gap/diagnosis.hpp"
#include "io/plot.hpp"

namespace auger::gap {

namespace {

std::string number_or_dash(const nlohmann::json& j, const char* fmt_spec = "{:.1f}") {
  return j.is_number() ? fmt::format(fmt::runtime(fmt_spec), j.get<double>()) : std::string("–");
}

const Effect* find_effect(const GapOptions& o, const std::string& name) {
  for (const auto& e : o.effects)
    if (e->name() == name) return e.get();
  return nullptr;
}

std::shared_ptr<const Effect> find_shared(const GapOptions& o, const std::string& name) {
  for (const auto& e : o.effects)
    if (e->name() == name) return e;
  return nullptr;
}

}  // namespace

void write_report(const std::filesystem::path& dir, const nlohmann::json& r,
                  const MeasuredData& data, CaseSimulator& sim, const GapOptions& o) {
  ensure_directory(dir);
  std::string md;
  md += "# Sim-to-real gap diagnosis\n\n";
  md += fmt::format(
      "Measured data: `{}`, {} cases ({}), {} compared quantities, {} cross-validation folds.\n\n",
      data.source.string(), r["cases"].get<std::size_t>(), r["data"].get<std::string>(),
      r["compared_quantities"].get<std::size_t>(), r["folds"].get<std::size_t>());
  md += "Gap = 100 (simulated − measured) / measured (the scale is floored at " +
        fmt::format("{:g}", 100.0 * o.relative_floor) +
        " % of the signal's typical peak so near-zero quantities stay finite); intervals are " +
        fmt::format("{:g}", 100.0 * o.confidence) + " % t-intervals over cases.\n\n";

  if (r.contains("realisation_scatter")) {
    md += fmt::format(
        "Realisation check (gap.max_realisation_scatter = {:g} %): the baseline at a second soil "
        "realisation; {} quantities scatter more than that and are not compared.\n\n"
        "| quantity | scatter % (one realisation's sd) | compared |\n|---|---:|---|\n",
        100.0 * o.max_realisation_scatter, r["irreproducible_quantities"].get<std::size_t>());
    for (const auto& q : r["realisation_scatter"])
      md += fmt::format("| {} | {:.1f} | {} |\n", q["quantity"].get<std::string>(),
                        q["scatter_pct"].get<double>(), q["compared"].get<bool>() ? "yes" : "no");
    md += "\n";
  }
  md += "## Where\n\n**" + r["where_sentence"].get<std::string>() + "**\n\n";
  if (r.contains("where_words") && !r["where_words"].empty()) {
    md +=
        "In words, over the signal features (depth profile, lag, spikes, level before contact), "
        "strongest first:\n\n";
    for (const auto& w : r["where_words"])
      md += fmt::format("- {} ({})\n", w["sentence"].get<std::string>(),
                        w["kind"].get<std::string>());
    md += "\n";
  }
  md +=
      "| condition | signal | phase | statistic | gap % | ± % | cases "
      "|\n|---|---|---|---|---:|---:|---:|\n";
  for (const auto& w : r["where"])
    md +=
        fmt::format("| {} | {} | {} | {} | {:.1f} | {} | {} |\n", w["condition"].get<std::string>(),
                    w["signal"].get<std::string>(), w["phase"].get<std::string>(),
                    w["statistic"].get<std::string>(), w["gap_pct"].get<double>(),
                    number_or_dash(w["ci_pct"]), w["cases"].get<std::size_t>());
  for (const char* part : {"by_signal", "by_phase", "by_statistic"}) {
    md += fmt::format("\n{}:\n\n| | mean gap % | ± % | RMS % |\n|---|---:|---:|---:|\n", part);
    for (const auto& [k, v] : r[part].items())
      md += fmt::format("| {} | {:.1f} | {} | {:.1f} |\n", k, v["gap_pct"].get<double>(),
                        number_or_dash(v["ci_pct"]), v["rms_pct"].get<double>());
  }
  md +=
      "\nby_condition:\n\n| condition | mean gap % | ± % | RMS % | cases "
      "|\n|---|---:|---:|---:|---:|\n";
  for (const auto& v : r["by_condition"])
    md += fmt::format("| {} | {:.1f} | {} | {:.1f} | {} |\n", v["condition"].get<std::string>(),
                      v["gap_pct"].get<double>(), number_or_dash(v["ci_pct"]),
                      v["rms_pct"].get<double>(), v["cases"].get<std::size_t>());

  md +=
      "\n## Which\n\nThe model-form error (a soil-strength scale with a depth trend) is fitted "
      "first; each "
      "candidate effect is fitted jointly with it by bounded least squares on the training cases "
      "and scored on the "
      "held-out cases (RMS gap, every feature kind weighing the same). Selection: " +
      r["selection"].get<std::string>() + ".\n\n";
  if (r.contains("model_error")) {
    const auto& m = r["model_error"];
    md += fmt::format(
        "Model error alone: {}; held-out gap {:.2f} % (p = {:.2g} against the model as it "
        "is){}.\n\n",
        m["words"].get<std::string>(), m["held_out_gap_pct"].get<double>(),
        m["p_value"].get<double>(),
        m["significant"].get<bool>() ? ", significant" : ", not significant");
  }
  md +=
      "| effect | parameters | fitted | gap % | held-out gap % | p | ΔAICc "
      "|\n|---|---:|---|---:|---:|---:|---:|\n";
  md += fmt::format("| baseline | 0 | | {:.2f} | {:.2f} | | 0 |\n",
                    r["baseline"]["gap_pct"].get<double>(),
                    r["baseline"]["held_out_gap_pct"].get<double>());
  for (const auto& c : r["candidates"]) {
    std::string fitted;
    for (const auto& [k, v] : c["parameters"].items())
      fitted += fmt::format("{} = {:.4g}; ", k, v.get<double>());
    md += fmt::format("| {}{} | {} | {} | {:.2f} | {:.2f} | {:.2g} | {:.1f} |\n",
                      c["effect"].get<std::string>(), c["significant"].get<bool>() ? " *" : "",
                      c["parameter_count"].get<std::size_t>(), fitted, c["gap_pct"].get<double>(),
                      c["held_out_gap_pct"].get<double>(), c["p_value"].get<double>(),
                      c["delta_aicc"].get<double>());
  }
  md += "\n**" + r["conclusion"].get<std::string>() + "**\n\n";
  md += "## How far\n\n| | before % | after % |\n|---|---:|---:|\n";
  md += fmt::format("| training cases | {:.2f} | {:.2f} |\n| held-out cases | {:.2f} | {:.2f} |\n",
                    r["gap_before_pct"].get<double>(), r["gap_after_pct"].get<double>(),
                    r["held_out_gap_before_pct"].get<double>(),
                    r["held_out_gap_after_pct"].get<double>());
  md += fmt::format(
      "\nCost of the diagnosis: {} simulations (records fetched from the simulator: DEM runs, "
      "surrogate blends or cache reads), {:.1f} s wall time.\n\n",
      r["cost"]["simulations"].get<std::size_t>(), r["cost"]["wall_s"].get<double>());
  md += "\nPlots: `where.svg` (leading regimes), `ranking.svg` (held-out gap per candidate)";

  // Plots.
  {
    std::vector<std::string> labels;
    std::vector<double> values;
    for (const auto& w : r["where"]) {
      labels.push_back(fmt::format("{} {} {} [{}]", w["signal"].get<std::string>(),
                                   w["phase"].get<std::string>(), w["statistic"].get<std::string>(),
                                   w["condition"].get<std::string>()));
      values.push_back(w["gap_pct"].get<double>());
    }
    io::write_svg_bars(dir / "where.svg", "Gap by regime, % (simulated - measured)", labels,
                       values);
  }
  {
    std::vector<std::string> labels;
    std::vector<double> values;
    for (const auto& c : r["candidates"]) {
      labels.push_back(c["effect"].get<std::string>());
      values.push_back(c["held_out_gap_pct"].get<double>());
    }
    io::write_svg_bars(dir / "ranking.svg", "Held-out RMS gap per candidate effect, %", labels,
                       values, r["baseline"]["held_out_gap_pct"].get<double>(), "baseline");
  }
  if (data.time_series() && !data.cases.empty()) {
    const MeasuredCase& mc = data.cases.front();
    io::Plot plot;
    plot.title = "Torque, case " + mc.conditions.name;
    plot.x_label = "t (s)";
    plot.y_label = "M (N m)";
    plot.series.push_back({"measured", mc.signals->t_s, mc.signals->torque_nm, false});
    const Signals base = simulate_with(sim, mc.conditions, nullptr, {});
    plot.series.push_back({"simulated", base.t_s, base.torque_nm, false});
    const Effect* e = find_effect(o, r["effect"].get<std::string>());
    std::vector<double> p;
    if (e != nullptr)
      for (const auto& q : e->parameters()) p.push_back(r["fitted"][q.name].get<double>());
    const bool model = o.discrepancy && r.contains("fitted_model") && !r["fitted_model"].empty();
    if (model) {
      for (const auto& q : o.discrepancy->parameters())
        p.push_back(r["fitted_model"][q.name].get<double>());
      std::shared_ptr<const Effect> inner = e != nullptr ? find_shared(o, e->name()) : nullptr;
      if (inner) {
        const WithDiscrepancy joint(inner, o.discrepancy);
        const Signals after = simulate_with(sim, mc.conditions, &joint, p);
        plot.series.push_back(
            {"simulated + " + e->name() + " + model error", after.t_s, after.torque_nm, false});
      } else {
        const Signals after = simulate_with(sim, mc.conditions, o.discrepancy.get(), p);
        plot.series.push_back({"simulated + model error", after.t_s, after.torque_nm, false});
      }
    } else if (e != nullptr) {
      const Signals after = simulate_with(sim, mc.conditions, e, p);
      plot.series.push_back({"simulated + " + e->name(), after.t_s, after.torque_nm, false});
    }
    if (!mc.signals->torque_nm.empty()) {
      io::write_svg_plot(dir / "torque_first_case.svg", plot);
      md += ", `torque_first_case.svg` (measured and simulated torque of the first case)";
    }
  }
  md += ".\n";
  write_file_atomic(dir / "report.md", md);
}

}  // namespace auger::gap
