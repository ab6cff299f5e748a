#include "gap/measured.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <set>

#include "core/error.hpp"
#include "io/csv.hpp"

namespace auger::gap {

bool MeasuredData::time_series() const {
  return !cases.empty() && std::all_of(cases.begin(), cases.end(),
                                       [](const MeasuredCase& c) { return c.signals.has_value(); });
}

namespace {

std::string case_column(const io::CsvTable& t) {
  if (t.has_column("case")) return "case";
  if (t.has_column("run")) return "run";
  throw InputError(
      fmt::format("{}: no column 'case' (or 'run'): expected the case names in a column 'case'",
                  t.source.string()));
}

bool is_reserved(const std::string& column) {
  return column == "case" || column == "run" || column == "speed_rpm" || column == "feed_m_s";
}

/// Conditions of every row; response columns (max_torque_nm, ...) are returned in `responses`.
std::vector<CaseConditions> conditions_of(
    const io::CsvTable& t, std::vector<std::pair<FeatureKey, std::vector<double>>>* responses) {
  const std::string case_col = case_column(t);
  const std::vector<std::string> names = t.strings(case_col);
  const std::vector<double> speed = t.numbers("speed_rpm");
  const std::vector<double> feed = t.numbers("feed_m_s");
  std::vector<CaseConditions> out(names.size());
  std::set<std::string> seen;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i].empty())
      throw InputError(fmt::format("{}: row {}: column '{}' is empty: expected a case name",
                                   t.source.string(), i + 1, case_col));
    // The name names the file <case>.csv in the folder (and the case's result files).
    if (names[i].find_first_of(std::string("/\\\0", 3)) != std::string::npos || names[i] == "." ||
        names[i] == "..")
      throw InputError(fmt::format(
          "{}: row {}: column '{}' = '{}': expected a case name without '/', '\\' or NUL "
          "(it names the file <case>.csv in the folder)",
          t.source.string(), i + 1, case_col, names[i]));
    if (!seen.insert(names[i]).second)
      throw InputError(
          fmt::format("{}: column '{}' = '{}' appears twice: expected unique case names",
                      t.source.string(), case_col, names[i]));
    if (!(speed[i] > 0.0))
      throw InputError(
          fmt::format("{}: case '{}': column 'speed_rpm' = {}: expected a positive speed in rpm",
                      t.source.string(), names[i], speed[i]));
    if (!(feed[i] > 0.0))
      throw InputError(
          fmt::format("{}: case '{}': column 'feed_m_s' = {}: expected a positive feed in m/s",
                      t.source.string(), names[i], feed[i]));
    out[i].name = case_col == "run" ? "run" + names[i] : names[i];
    out[i].speed_rpm = speed[i];
    out[i].feed_m_s = feed[i];
  }
  for (const std::string& col : t.columns) {
    if (is_reserved(col)) continue;
    const std::vector<double> v = t.numbers(col);
    if (auto key = feature_of_scalar_column(col)) {
      if (responses == nullptr)
        throw InputError(fmt::format(
            "{}: column '{}' is a response: expected only conditions here (responses go into "
            "<case>.csv or scalars.csv)",
            t.source.string(), col));
      responses->emplace_back(*key, v);
      continue;
    }
    for (std::size_t i = 0; i < v.size(); ++i) out[i].extra[col] = v[i];
  }
  return out;
}

}  // namespace

std::vector<CaseConditions> read_conditions_csv(const std::filesystem::path& file) {
  return conditions_of(io::read_csv(file), nullptr);
}

MeasuredData read_scalars_csv(const std::filesystem::path& file) {
  const io::CsvTable t = io::read_csv(file);
  std::vector<std::pair<FeatureKey, std::vector<double>>> responses;
  std::vector<CaseConditions> conds = conditions_of(t, &responses);
  if (responses.empty())
    throw InputError(fmt::format(
        "{}: no response column: expected at least one of max_torque_nm, mean_torque_nm, "
        "max_fx_n, ... (columns: {})",
        file.string(), fmt::join(t.columns, ",")));
  MeasuredData data;
  data.source = file;
  for (std::size_t i = 0; i < conds.size(); ++i) {
    MeasuredCase mc;
    mc.conditions = std::move(conds[i]);
    for (const auto& [key, values] : responses) mc.scalars[key] = values[i];
    data.cases.push_back(std::move(mc));
  }
  return data;
}

Signals read_signals_csv(const std::filesystem::path& file) {
  const io::CsvTable t = io::read_csv(file);
  Signals s;
  s.t_s = t.numbers("t_s");
  s.depth_m = t.numbers("depth_m");
  for (Signal sig : kAllSignals)
    if (t.has_column(signal_column(sig))) signal_values(s, sig) = t.numbers(signal_column(sig));
  validate_signals(s, file.string());
  return s;
}

MeasuredData read_measured(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir))
    throw InputError(fmt::format(
        "{}: not a folder: expected a measured-data folder with conditions.csv or scalars.csv",
        dir.string()));
  const auto conditions_file = dir / "conditions.csv";
  const auto scalars_file = dir / "scalars.csv";
  if (std::filesystem::exists(conditions_file)) {
    std::vector<CaseConditions> conds = read_conditions_csv(conditions_file);
    const bool all_series = std::all_of(conds.begin(), conds.end(), [&](const CaseConditions& c) {
      return std::filesystem::exists(dir / (c.name + ".csv"));
    });
    // Scalars instead of per-case files (CLI.md): scalars.csv carries its own conditions.
    if (!all_series && std::filesystem::exists(scalars_file)) return read_scalars_csv(scalars_file);
    MeasuredData data;
    data.source = dir;
    for (CaseConditions& c : conds) {
      const auto series = dir / (c.name + ".csv");
      if (!std::filesystem::exists(series))
        throw InputError(fmt::format("{}: case '{}' has no time series: expected the file {}",
                                     conditions_file.string(), c.name, series.string()));
      MeasuredCase mc;
      mc.signals = read_signals_csv(series);
      mc.conditions = std::move(c);
      data.cases.push_back(std::move(mc));
    }
    return data;
  }
  if (std::filesystem::exists(scalars_file)) return read_scalars_csv(scalars_file);
  throw InputError(fmt::format(
      "{}: neither conditions.csv nor scalars.csv: expected the measured-data layout of CLI.md",
      dir.string()));
}

}  // namespace auger::gap
