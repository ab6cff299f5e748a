#pragma once
// Drilling records as the gap diagnosis sees them: operating conditions, the time series of
// CLI.md (t_s, depth_m, torque_nm, fx_n, fy_n, fz_n), the drilling phases defined from the
// auger geometry, and the statistics (mean, peak, fluctuation) compared between simulation and
// measurement.
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace auger::gap {

/// One drilling case: operating point and any further condition columns of conditions.csv.
struct CaseConditions {
  std::string name;
  double speed_rpm = 0.0;
  double feed_m_s = 0.0;
  std::map<std::string, double> extra;
};

/// Time series in the columns of CLI.md; a missing signal is an empty vector.
/// depth_m is the tip's depth below the soil surface (negative above it); signs of the loads
/// as in PHYSICS.md (Fx opposes rotation, Fy opposes feed, Fz radial inward).
struct Signals {
  std::vector<double> t_s, depth_m, torque_nm, fx_n, fy_n, fz_n;
};

/// The four measured loads, in the order of CLI.md.
enum class Signal { torque, fx, fy, fz };
inline constexpr std::array<Signal, 4> kAllSignals = {Signal::torque, Signal::fx, Signal::fy,
                                                      Signal::fz};
/// "torque", "fx", "fy", "fz"
const char* signal_name(Signal s);
/// Words for reports: "torque", "horizontal resistance Fx", ...
const char* signal_words(Signal s);
/// CSV column: "torque_nm", "fx_n", ...
const char* signal_column(Signal s);
std::vector<double>& signal_values(Signals& s, Signal which);
const std::vector<double>& signal_values(const Signals& s, Signal which);

/// Drilling phases from the tip depth d and the auger geometry (tip length L_t, pitch p):
///   before_contact    d < 0: the rig turns the auger in air (drivetrain losses only);
///   tip_entry         0 <= d < L_t: only the point below the flight is in the soil;
///   flight_engagement L_t <= d < L_t + k p: the flight's first turn(s) enter; the cut face
///                     and the flight area in contact grow with depth, soil is not yet
///                     confined above the first turn, so conveying has not started;
///   steady_cutting    d >= L_t + k p: at least k full turns (k = gap.steady_after_turns,
///                     default 1) buried; the flight cuts a full chip every revolution and
///                     conveys it, loads grow only slowly with depth.
/// `all` is the whole record (the seed paper's peak torque is taken over it).
enum class Phase { before_contact, tip_entry, flight_engagement, steady_cutting, all };
inline constexpr std::array<Phase, 4> kDrillingPhases = {
    Phase::before_contact, Phase::tip_entry, Phase::flight_engagement, Phase::steady_cutting};
const char* phase_name(Phase p);   // "before_contact", ...
const char* phase_words(Phase p);  // "before contact", "in tip entry", ...

struct PhaseGeometry {
  double tip_length_m = 0.030;      // auger.tip_length_m
  double pitch_m = 0.060;           // auger.pitch_m
  double steady_after_turns = 1.0;  // gap.steady_after_turns
  /// Depth at which steady cutting starts: L_t + k p.
  double steady_depth_m() const { return tip_length_m + steady_after_turns * pitch_m; }
};

/// Phase of one sample from the tip depth.
Phase phase_at(double depth_m, const PhaseGeometry& g);
/// Phase of every sample of `s` (s.depth_m must be present).
std::vector<Phase> classify_phases(const Signals& s, const PhaseGeometry& g);

/// Statistics compared between simulation and measurement (features.hpp says what each sees):
///   mean, peak, fluctuation  over a drilling phase (the mean before contact is the level of the
///                            rig alone: drivetrain losses);
///   profile                  mean over one depth bin of the common grid (gap.profile_bin_m);
///   slope                    change of the signal across one depth band (least-squares slope x
///                            band width, gap.slope_band_m): a layer top is a change of slope;
///   spike_rate, spike_height peaks above the local trend (moving median): count per metre
///                            drilled and mean height above the trend;
///   lag                      time by which the measured record lags the simulated one
///                            (cross-correlation with sub-sample refinement); the simulated
///                            value is minus that lag, the measured one 0.
enum class Statistic { mean, peak, fluctuation, profile, slope, spike_rate, spike_height, lag };
inline constexpr std::array<Statistic, 3> kAllStatistics = {Statistic::mean, Statistic::peak,
                                                            Statistic::fluctuation};
inline constexpr std::array<Statistic, 8> kEveryStatistic = {
    Statistic::mean,  Statistic::peak,       Statistic::fluctuation,  Statistic::profile,
    Statistic::slope, Statistic::spike_rate, Statistic::spike_height, Statistic::lag};
const char* statistic_name(Statistic s);  // "mean", "peak", "fluctuation", "profile", ...

/// One compared quantity: a statistic of a signal over a phase, or over a depth range
/// [depth_lo_um, depth_hi_um) (micrometres, so keys compare exactly) for profile and slope.
struct FeatureKey {
  Signal signal;
  Phase phase;
  Statistic statistic;
  int depth_lo_um = 0;
  int depth_hi_um = 0;
  auto operator<=>(const FeatureKey&) const = default;
};
/// "torque.steady_cutting.mean", "torque.profile.35-40mm", "torque.lag"
std::string feature_name(const FeatureKey& k);

/// Features of one record: the mean, the peak (largest value) and the fluctuation (sample
/// standard deviation) of each present signal over each phase with at least `min_samples`
/// samples. With `whole_record_peak`, the peak of each signal over the whole record as well.
std::map<FeatureKey, double> time_series_features(const Signals& s, const PhaseGeometry& g,
                                                  std::size_t min_samples, bool whole_record_peak);

/// Mean, peak and fluctuation of each present signal over the whole record (Phase::all): the
/// quantities of a scalars.csv row.
std::map<FeatureKey, double> whole_record_features(const Signals& s);

/// Scalar summary columns (scalars.csv, `auger run` drill summary) and their feature:
/// max_torque_nm -> torque/all/peak, mean_fx_n -> fx/all/mean, std_fz_n -> fz/all/fluctuation.
std::optional<FeatureKey> feature_of_scalar_column(const std::string& column);
std::string scalar_column_of(const FeatureKey& k);

/// Check that a record is usable: equal lengths, increasing time, finite values.
/// Throws InputError naming `origin` and the column.
void validate_signals(const Signals& s, const std::string& origin);

}  // namespace auger::gap
