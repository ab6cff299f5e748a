// Design-Expert layout of the ANOVA and the summary JSON (report.hpp).
#include "calibrate/report.hpp"

#include <fmt/format.h>

#include <cmath>

namespace auger::calibrate {

namespace {

constexpr double kSignificance = 0.05;  // the 5 % level Design-Expert marks as "significant"

nlohmann::json opt(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

nlohmann::json line_json(const AnovaLine& l) {
  return {{"ss", l.ss}, {"df", l.df}, {"ms", l.ms}, {"f", opt(l.f)}, {"p", opt(l.p)}};
}

std::string p_text(const std::optional<double>& p) {
  if (!p) return "";
  return *p < 1e-4 ? "< 0.0001" : fmt::format("{:.4f}", *p);
}

std::string ss_type_name(SumOfSquares t) {
  switch (t) {
    case SumOfSquares::partial_type3:
      return "Type III - partial";
    case SumOfSquares::hierarchical_type2:
      return "Type II - hierarchical";
    case SumOfSquares::sequential_type1:
      return "Type I - sequential";
  }
  return "?";
}

std::string row(const std::string& source, const AnovaLine& l, const std::string& note = "",
                bool show_f = true) {
  return fmt::format("{:<22}{:>14.4g}{:>5}{:>14.4g}{:>11}{:>10}  {}\n", source, l.ss, l.df, l.ms,
                     show_f && l.f ? fmt::format("{:#.4g}", *l.f) : "", show_f ? p_text(l.p) : "",
                     note);
}

}  // namespace

nlohmann::json analysis_json(const Analysis& a) {
  nlohmann::json terms = nlohmann::json::array();
  for (const auto& t : a.terms) {
    nlohmann::json j{{"name", t.name},
                     {"df", t.df},
                     {"ss", t.anova.ss},
                     {"ms", t.anova.ms},
                     {"f", opt(t.anova.f)},
                     {"p", opt(t.anova.p)},
                     {"coef_actual", opt(t.coef_actual)},
                     {"vif", opt(t.vif)}};
    if (t.df == 1) {
      j["coef_coded"] = t.coef_coded(0);
      j["std_error"] = t.std_error(0);
      j["ci95_low"] = t.coef_coded(0) - a.t_crit_95 * t.std_error(0);
      j["ci95_high"] = t.coef_coded(0) + a.t_crit_95 * t.std_error(0);
      j["t"] = t.std_error(0) > 0 ? nlohmann::json(t.coef_coded(0) / t.std_error(0))
                                  : nlohmann::json(nullptr);
    } else {
      j["coef_coded"] = std::vector<double>(t.coef_coded.data(), t.coef_coded.data() + t.df);
      j["std_error"] = std::vector<double>(t.std_error.data(), t.std_error.data() + t.df);
    }
    terms.push_back(j);
  }
  nlohmann::json factors = nlohmann::json::array();
  for (std::size_t j = 0; j < a.factors.size(); ++j) {
    if (a.kind == ModelKind::two_way)
      factors.push_back({{"name", a.factors[j].name}, {"levels", a.levels[j]}});
    else
      factors.push_back(
          {{"name", a.factors[j].name}, {"low", a.factors[j].low}, {"high", a.factors[j].high}});
  }
  nlohmann::json j{
      {"response", a.response},
      {"model_kind", to_string(a.kind)},
      {"ss_type", ss_type_name(a.ss_type)},
      {"runs", a.runs},
      {"factors", factors},
      {"intercept",
       {{"coef_coded", a.intercept_coded},
        {"coef_actual", a.kind == ModelKind::two_way ? nlohmann::json(nullptr)
                                                     : nlohmann::json(a.intercept_actual)},
        {"std_error", a.intercept_se}}},
      {"terms", terms},
      {"model", line_json(a.model)},
      {"residual", line_json(a.residual)},
      {"lack_of_fit", a.lack_of_fit ? line_json(*a.lack_of_fit) : nlohmann::json(nullptr)},
      {"pure_error", a.pure_error ? line_json(*a.pure_error) : nlohmann::json(nullptr)},
      {"cor_total", line_json(a.total)},
      {"r2", a.r2},
      {"r2_adj", a.r2_adj},
      {"r2_pred", opt(a.r2_pred)},
      {"press", opt(a.press)},
      {"std_dev", a.std_dev},
      {"mean", a.mean},
      {"cv_pct", a.cv_pct},
      {"adeq_precision", opt(a.adeq_precision)},
      {"t_value_limit", a.t_crit_95},
      {"bonferroni_limit", a.bonferroni_t_95}};
  if (a.kind == ModelKind::two_way) {
    nlohmann::json cells = nlohmann::json::array();
    for (const auto& c : a.cells)
      cells.push_back({{"levels", c.levels}, {"mean", c.mean}, {"count", c.count}});
    j["cells"] = cells;
  } else {
    j["equation_coded"] = a.equation(true);
    j["equation_actual"] = a.equation(false);
  }
  return j;
}

std::string analysis_text(const Analysis& a) {
  std::string s = fmt::format("Response: {}\nANOVA for {} model ({} sum of squares)\n\n",
                              a.response, to_string(a.kind), ss_type_name(a.ss_type));
  s += fmt::format("{:<22}{:>14}{:>5}{:>14}{:>11}{:>10}\n", "Source", "Sum of Squares", "df",
                   "Mean Square", "F-value", "p-value");
  s += row("Model", a.model,
           a.model.p ? (*a.model.p < kSignificance ? "significant" : "not significant") : "");
  for (const auto& t : a.terms) s += row(t.name, t.anova);
  const bool residual_is_pure_error = a.pure_error && !a.lack_of_fit;
  s += row(residual_is_pure_error ? "Pure Error" : "Residual", a.residual, "", false);
  if (a.lack_of_fit)
    s += row("  Lack of Fit", *a.lack_of_fit,
             a.lack_of_fit->p
                 ? (*a.lack_of_fit->p < kSignificance ? "significant" : "not significant")
                 : "");
  if (a.pure_error && a.lack_of_fit) s += row("  Pure Error", *a.pure_error, "", false);
  s += row("Cor Total", a.total, "", false);
  auto o = [](const std::optional<double>& v, const char* f) {
    return v ? fmt::format(fmt::runtime(f), *v) : std::string("N/A");
  };
  s += fmt::format("\n{:<12}{:>10.4g}    {:<16}{:>10.4f}\n", "Std. Dev.", a.std_dev, "R²", a.r2);
  s += fmt::format("{:<12}{:>10.4g}    {:<16}{:>10.4f}\n", "Mean", a.mean, "Adjusted R²", a.r2_adj);
  s += fmt::format("{:<12}{:>10.2f}    {:<16}{:>10}\n", "C.V. %", a.cv_pct, "Predicted R²",
                   o(a.r2_pred, "{:.4f}"));
  s += fmt::format("{:<12}{:>10}    {:<16}{:>10}\n", "PRESS", o(a.press, "{:.4g}"),
                   "Adeq Precision", o(a.adeq_precision, "{:.4f}"));
  s += fmt::format("\n{:<22}{:>14}{:>5}{:>12}{:>12}{:>12}{:>8}\n", "Factor", "Coefficient", "df",
                   "Std. Error", "95% CI Low", "95% CI High", "VIF");
  s += fmt::format("{:<22}{:>14.6g}{:>5}{:>12.4g}{:>12.6g}{:>12.6g}\n", "Intercept",
                   a.intercept_coded, 1, a.intercept_se,
                   a.intercept_coded - a.t_crit_95 * a.intercept_se,
                   a.intercept_coded + a.t_crit_95 * a.intercept_se);
  for (const auto& t : a.terms)
    for (int c = 0; c < t.df; ++c) {
      const std::string name = t.df == 1 ? t.name : fmt::format("{}[{}]", t.name, c + 1);
      s += fmt::format("{:<22}{:>14.6g}{:>5}{:>12.4g}{:>12.6g}{:>12.6g}{:>8}\n", name,
                       t.coef_coded(c), 1, t.std_error(c),
                       t.coef_coded(c) - a.t_crit_95 * t.std_error(c),
                       t.coef_coded(c) + a.t_crit_95 * t.std_error(c), o(t.vif, "{:.3g}"));
    }
  if (a.kind == ModelKind::two_way) {
    s += "\n(effect coding: level l of a factor is the coefficient [l]; the last level is minus "
         "their sum)\n";
    s += fmt::format("\n{:<14}{:<14}{:>12}{:>7}\n", a.factors[0].name, a.factors[1].name, "Mean",
                     "Runs");
    for (const auto& c : a.cells)
      s += fmt::format("{:<14.6g}{:<14.6g}{:>12.6g}{:>7}\n", c.levels[0], c.levels[1], c.mean,
                       c.count);
  } else {
    s += fmt::format("\nFinal equation in terms of coded factors:\n  {}\n", a.equation(true));
    s += fmt::format("Final equation in terms of actual factors:\n  {}\n", a.equation(false));
    s += "Coded factors: ";
    for (std::size_t j = 0; j < a.factors.size(); ++j)
      s += fmt::format("{}{} = ({} - {:.6g})/{:.6g}", j ? ", " : "", a.factors[j].name,
                       a.factors[j].name, a.factors[j].centre(), a.factors[j].half_range());
    s += "\n";
  }
  return s;
}

nlohmann::json solutions_json(const Analysis& a, const std::vector<TargetSolution>& solutions) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& s : solutions) {
    nlohmann::json actual, coded;
    for (std::size_t j = 0; j < a.factors.size(); ++j) {
      actual[a.factors[j].name] = s.actual(static_cast<Eigen::Index>(j));
      coded[a.factors[j].name] = s.coded(static_cast<Eigen::Index>(j));
    }
    list.push_back({{"factors", actual},
                    {"coded", coded},
                    {"predicted", s.predicted},
                    {"desirability", s.desirability}});
  }
  return list;
}

std::string solutions_text(const Analysis& a, const std::vector<TargetSolution>& solutions) {
  std::string s = fmt::format("\nSolutions ({} distinct, nearest the design centre first)\n{:>4}",
                              solutions.size(), "#");
  for (const auto& f : a.factors) s += fmt::format("{:>12}", f.name);
  s += fmt::format("  {:>16}{:>14}\n", a.response.substr(0, 16), "Desirability");
  for (std::size_t i = 0; i < solutions.size(); ++i) {
    s += fmt::format("{:>4}", i + 1);
    for (Eigen::Index j = 0; j < solutions[i].actual.size(); ++j)
      s += fmt::format("{:>12.4g}", solutions[i].actual(j));
    s += fmt::format("  {:>16.6g}{:>14.4f}\n", solutions[i].predicted, solutions[i].desirability);
  }
  return s;
}

std::string design_csv(const Design& d) {
  std::string s = "run,std_order";
  for (const auto& f : d.factors) s += "," + f.name;
  for (const auto& f : d.factors) s += "," + f.name + "_coded";
  s += "\n";
  const Eigen::MatrixXd actual = d.actual();
  for (std::size_t i = 0; i < d.runs(); ++i) {
    s += fmt::format("{},{}", i + 1, d.standard_order[i]);
    for (Eigen::Index j = 0; j < actual.cols(); ++j)
      s += fmt::format(",{}", actual(static_cast<Eigen::Index>(i), j));
    for (Eigen::Index j = 0; j < actual.cols(); ++j)
      s += fmt::format(",{}", d.coded(static_cast<Eigen::Index>(i), j));
    s += "\n";
  }
  return s;
}

}  // namespace auger::calibrate
