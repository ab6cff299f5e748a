#pragma once
// Sim-to-real gap diagnosis: where the model misses the measurement (residuals by operating
// condition, drilling phase, signal and statistic, with t-intervals over cases), which
// candidate effect explains the miss (each fitted by bounded least squares on the training
// cases, scored on held-out cases, judged by a paired test against the baseline and a
// one-standard-error rule that prefers fewer parameters), and how far the chosen effect closes
// the gap on training and held-out cases. `selftest` checks the whole chain blind on data the
// simulator generates with a hidden effect.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "gap/effects.hpp"
#include "gap/features.hpp"
#include "gap/least_squares.hpp"
#include "gap/measured.hpp"
#include "gap/signals.hpp"

namespace auger {
class Config;
}

namespace auger::gap {

struct GapOptions {
  PhaseGeometry geometry;              // auger.tip_length_m, auger.pitch_m, gap.steady_after_turns
  std::size_t min_phase_samples = 20;  // gap.min_phase_samples
  double relative_floor = 0.05;        // gap.relative_floor
  int folds = 0;                       // gap.folds (0 = leave one case out)
  double significance = 0.05;          // gap.significance
  double confidence = 0.95;            // gap.confidence
  /// gap.max_realisation_scatter: quantities whose baseline scatters between two soil
  /// realisations by more than this (scaled, one realisation's sd) are not compared; 0 = no check
  /// (one extra baseline run per case otherwise).
  double max_realisation_scatter = 0.0;
  /// gap.min_explained_shrink: the best significant candidate "explains" the gap only when it
  /// closes at least this fraction of the held-out gap.
  double min_explained_shrink = 0.1;
  // Signal features (features.hpp): gap.profile_bin_m, gap.slope_band_m, gap.spike_window_s,
  // gap.spike_threshold, gap.max_lag_s, gap.phase_statistics; and the scales of the lag
  // (gap.lag_scale_s: a lag this long weighs like a 100 % miss) and of the spike rate
  // (gap.spike_rate_floor_per_m, the least rate a rate gap is measured against).
  double profile_bin_m = 0.005;
  double slope_band_m = 0.02;
  double spike_window_s = 0.2;
  double spike_threshold = 4.0;
  double max_lag_s = 0.15;
  double lag_scale_s = 0.2;
  double spike_rate_floor_per_m = 30.0;
  bool phase_statistics = true;
  std::vector<std::shared_ptr<const Effect>> effects;  // candidates (gap.<effect>.consider)
  /// Model-form error (gap.model.consider): fitted before the effects and jointly with each;
  /// null = effects are compared with the model as it is.
  std::shared_ptr<const ModelDiscrepancy> discrepancy;
  LeastSquaresOptions fit;
  // Self-test (gap.selftest.*)
  int selftest_trials = 10;
  int selftest_controls = 2;  // trials with no hidden effect
  int selftest_missets = 2;   // trials with no effect and a mis-set model soil
  double selftest_misset_friction =
      0.2;  // soil friction of the "measured" soil off by this fraction (+, -, ...)
  double selftest_noise_fraction = 0.01;
  double selftest_min_strength = 0.3;

  FeatureOptions feature_options() const;
  /// Where report.md, where.csv and the SVG plots go; empty = no files.
  std::filesystem::path report_dir;

  /// The six standard candidates with default bounds, all considered.
  static GapOptions defaults();
  /// From the [gap] and [auger] sections; InputError for bad values.
  static GapOptions from_config(const Config& cfg);
};

/// One regime of the `where` breakdown: a statistic of a signal over a phase, in a group of cases.
struct Regime {
  std::string condition = "all";  // "all", "speed_rpm=400", "feed_m_s=0.03", ...
  std::string condition_words;    // "", "at high speed (400 rpm)", ...
  FeatureKey feature{};
  double value_scale = NAN;  // the lag: seconds per unit of the scaled gap (gap.lag_scale_s)
  double gap_pct = 0.0;      // mean of 100 (sim - meas) / scale over the cases
  double ci_pct = NAN;       // half width of the t-interval (NaN for one case)
  std::size_t cases = 0;
  bool significant() const { return cases >= 2 && std::abs(gap_pct) > ci_pct; }
  std::string sentence()
      const;  // "mean torque too low at high speed, in steady cutting, by 6 ± 1 %"
};

/// Half width of the two-sided t-interval of the mean of `x` at `confidence` (NaN below 2 values).
double t_interval_half_width(const std::vector<double>& x, double confidence);
/// One-sided p-value of the paired t-test that mean(d) > 0.
double one_sided_p_greater(const std::vector<double>& d);
/// AICc of a least-squares fit with n residuals, k parameters and sum of squares sse.
double aicc(double sse, std::size_t n, std::size_t k);

/// Full diagnosis (where, which, how far) of `data` against `sim`; writes the report files
/// into options.report_dir when it is set. Returns the summary object of CLI.md.
nlohmann::json diagnose(const MeasuredData& data, CaseSimulator& sim, const GapOptions& options);

/// Blind self-test: options.selftest_trials trials in a random order: selftest_controls with no
/// hidden effect, selftest_missets with no effect but "measured" data from a mis-set model soil
/// (settings key model.friction_scale = 1 +- selftest_misset_friction, alternating), and the
/// rest each hiding one candidate effect (a random permutation of the candidates, cycled) with
/// random parameters in the stronger part of its bounds (all but the weakest min_strength
/// share); white measurement noise on every record; n_cases generated cases per trial.
/// A control or mis-set trial is named right when the verdict is "none" (no unmodelled effect),
/// an effect trial when the hidden effect is named.
/// Returns `cases`, `trials`, `identified`, `identification_rate`, `effect_trials`,
/// `effects_identified`, `control_verdicts`, `mean_shrink_pct` (held-out gap reduction over the
/// effect trials), `mean_train_shrink_pct`, `cost` and the trials in detail.
nlohmann::json selftest(CaseSimulator& sim, int n_cases, std::uint64_t seed,
                        const GapOptions& options);

/// Operating points of the seed paper's Table 11 grid (100-400 rpm x 0.03-0.07 m/s) in a
/// random order, cycled (with new names) when more are wanted.
std::vector<CaseConditions> selftest_conditions(int n_cases, std::uint64_t seed);

/// Write report.md, where.csv and the SVG plots for a diagnosis result (used by diagnose).
void write_report(const std::filesystem::path& dir, const nlohmann::json& result,
                  const MeasuredData& data, CaseSimulator& sim, const GapOptions& options);

}  // namespace auger::gap
