#pragma once
// Measured drilling data in the CSV forms of CLI.md:
//   DIR/conditions.csv  case,speed_rpm,feed_m_s[,further condition columns]
//   DIR/<case>.csv      t_s,depth_m[,torque_nm][,fx_n][,fy_n][,fz_n]   (one per case), or
//   DIR/scalars.csv     case,speed_rpm,feed_m_s,max_torque_nm,...       (one row per case)
// The seed paper's Table 11 (run,speed_rpm,feed_m_s,max_torque_nm) reads as scalars: `run`
// is accepted as the case column.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "gap/signals.hpp"

namespace auger::gap {

struct MeasuredCase {
  CaseConditions conditions;
  /// The time series, when the case has one.
  std::optional<Signals> signals;
  /// Scalar responses (scalars.csv), keyed as features (torque/all/peak for max_torque_nm).
  std::map<FeatureKey, double> scalars;
};

struct MeasuredData {
  std::filesystem::path source;
  std::vector<MeasuredCase> cases;
  /// True when every case has a time series, false when every case has scalars only.
  bool time_series() const;
};

/// Scalars table: the case column is `case` or `run`; speed_rpm and feed_m_s required;
/// columns named max_/mean_/std_ + torque_nm|fx_n|fy_n|fz_n are responses, any other numeric
/// column is a further condition. InputError naming the file, column and row otherwise.
MeasuredData read_scalars_csv(const std::filesystem::path& file);

/// A measured folder: conditions.csv with one <case>.csv per case, or scalars.csv.
MeasuredData read_measured(const std::filesystem::path& dir);

/// Conditions table (conditions.csv), same column rules as read_scalars_csv without responses.
std::vector<CaseConditions> read_conditions_csv(const std::filesystem::path& file);

/// One time series file <case>.csv.
Signals read_signals_csv(const std::filesystem::path& file);

}  // namespace auger::gap
