#include "gap/diagnosis.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <chrono>
#include <cmath>
#include <functional>
#include <numeric>
#include <optional>
#include <random>
#include <set>

#include "core/config.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "dem/soil.hpp"
#include "io/csv.hpp"
#include "meshes/auger.hpp"

namespace auger::gap {

// ---------------------------------------------------------------- options

GapOptions GapOptions::defaults() {
  GapOptions o;
  for (auto& e : standard_effects())
    o.effects.push_back(std::shared_ptr<const Effect>(std::move(e)));
  o.discrepancy = std::make_shared<ModelDiscrepancy>();
  return o;
}

FeatureOptions GapOptions::feature_options() const {
  FeatureOptions f;
  f.geometry = geometry;
  f.min_phase_samples = min_phase_samples;
  f.profile_bin_m = profile_bin_m;
  f.slope_band_m = slope_band_m;
  f.spike_window_s = spike_window_s;
  f.spike_threshold = spike_threshold;
  f.max_lag_s = max_lag_s;
  f.phase_statistics = phase_statistics;
  return f;
}

GapOptions GapOptions::from_config(const Config& cfg) {
  GapOptions o;
  // The auger's tip and pitch (the phase split) from the one [auger] reader.
  const meshes::AugerGeometry auger = meshes::read_auger(cfg);
  o.geometry.tip_length_m = auger.tip_length_m;
  o.geometry.pitch_m = auger.pitch_m;
  o.geometry.steady_after_turns = cfg.number("gap.steady_after_turns", 0.0, 20.0);
  o.min_phase_samples = static_cast<std::size_t>(cfg.integer("gap.min_phase_samples", 2, 1000000));
  o.relative_floor = cfg.number("gap.relative_floor", 1e-6, 1.0);
  o.folds = static_cast<int>(cfg.integer("gap.folds", 0, 1000000));
  if (o.folds == 1) cfg.fail("gap.folds", "0 (leave one case out) or at least 2 folds");
  o.significance = cfg.number("gap.significance", 1e-6, 0.5);
  o.confidence = cfg.number("gap.confidence", 0.5, 0.9999);
  o.max_realisation_scatter = cfg.number("gap.max_realisation_scatter", 0.0, 1e6);
  o.min_explained_shrink = cfg.number("gap.min_explained_shrink", 0.0, 1.0);
  o.profile_bin_m = cfg.number("gap.profile_bin_m", 0.0, 1.0);
  o.slope_band_m = cfg.number("gap.slope_band_m", 0.0, 10.0);
  o.spike_window_s = cfg.number("gap.spike_window_s", 1e-4, 100.0);
  o.spike_threshold = cfg.number("gap.spike_threshold", 0.0, 1000.0);
  o.max_lag_s = cfg.number("gap.max_lag_s", 0.0, 100.0);
  o.lag_scale_s = cfg.number("gap.lag_scale_s", 1e-6, 100.0);
  o.spike_rate_floor_per_m = cfg.number("gap.spike_rate_floor_per_m", 1e-6, 1e6);
  o.phase_statistics = cfg.boolean("gap.phase_statistics");
  o.selftest_trials = static_cast<int>(cfg.integer("gap.selftest.trials", 1, 1000));
  o.selftest_controls = static_cast<int>(cfg.integer("gap.selftest.controls", 0, 1000));
  o.selftest_missets = static_cast<int>(cfg.integer("gap.selftest.missets", 0, 1000));
  if (o.selftest_controls + o.selftest_missets > o.selftest_trials)
    cfg.fail("gap.selftest.trials",
             fmt::format("at least gap.selftest.controls + gap.selftest.missets = {} trials",
                         o.selftest_controls + o.selftest_missets));
  o.selftest_misset_friction = cfg.number("gap.selftest.misset_friction", 0.0, 0.9);
  o.selftest_noise_fraction = cfg.number("gap.selftest.noise_fraction", 0.0, 0.5);
  o.selftest_min_strength = cfg.number("gap.selftest.min_strength", 0.0, 0.95);

  for (auto& effect : standard_effects()) {
    const std::string section = "gap." + effect->name();
    if (!cfg.boolean(section + ".consider")) continue;
    for (EffectParameter& p : effect->parameters()) {
      const std::string key = section + "." + p.name;
      const std::vector<double> b = cfg.numbers(key, -1e12, 1e12);
      if (b.size() != 2 || !(b[0] < b[1]))
        cfg.fail(key, "two bounds [lower, upper] with lower < upper");
      p.lower = b[0];
      p.upper = b[1];
    }
    if (effect->name() == "layers") {
      // The layered bed is made in two lifts split at the layer top (gap/dem_simulator.cpp):
      // check now that every top within the bounds gives lifts the bed maker accepts, rather
      // than after the runs that come before the layer fit.
      const dem::SoilSpec soil = dem::read_soil(cfg);
      const double min_lift = soil.min_lift_thickness_m(), bed = soil.bed_depth_m;
      for (const EffectParameter& p : effect->parameters())
        if (p.config_key == "soil.layer.top_depth_m" &&
            !(p.lower > min_lift && bed - p.upper > min_lift))
          cfg.fail(section + "." + p.name,
                   fmt::format("bounds within ({:.4g}, {:.4g}) m: the lifts above and below the "
                               "layer top (soil.bed_depth_m = {:.4g} m) must be thicker than two "
                               "particle diameters ({:.4g} m)",
                               min_lift, bed - min_lift, bed, min_lift));
    }
    o.effects.push_back(std::shared_ptr<const Effect>(std::move(effect)));
  }
  if (cfg.boolean("gap.model.consider")) {
    auto read_bounds = [&](const std::string& key) {
      const std::vector<double> b = cfg.numbers(key, -1e12, 1e12);
      if (b.size() != 2 || !(b[0] < b[1]))
        cfg.fail(key, "two bounds [lower, upper] with lower < upper");
      return b;
    };
    const auto scale = read_bounds("gap.model.scale");
    const auto trend = read_bounds("gap.model.depth_trend");
    if (!(scale[0] > 0.0 && scale[0] <= 1.0 && scale[1] >= 1.0))
      cfg.fail("gap.model.scale",
               "bounds [lower, upper] with 0 < lower <= 1 <= upper (1 = the model as it is)");
    if (!(trend[0] <= 0.0 && trend[1] >= 0.0 && trend[1] < 1.0 && trend[0] > -1.0))
      cfg.fail("gap.model.depth_trend", "bounds [lower, upper] with -1 < lower <= 0 <= upper < 1");
    auto d = std::make_shared<ModelDiscrepancy>();
    auto& ps = d->parameters();
    ps[0].lower = scale[0];
    ps[0].upper = scale[1];
    ps[1].lower = trend[0];
    ps[1].upper = trend[1];
    o.discrepancy = d;
  }
  return o;
}

// ---------------------------------------------------------------- statistics

double t_interval_half_width(const std::vector<double>& x, double confidence) {
  const std::size_t n = x.size();
  if (n < 2) return NAN;
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(n);
  double ss = 0.0;
  for (double v : x) ss += (v - mean) * (v - mean);
  const double sd = std::sqrt(ss / static_cast<double>(n - 1));
  const boost::math::students_t dist(static_cast<double>(n - 1));
  const double t = boost::math::quantile(dist, 0.5 + 0.5 * confidence);
  return t * sd / std::sqrt(static_cast<double>(n));
}

double one_sided_p_greater(const std::vector<double>& d) {
  const std::size_t n = d.size();
  if (n < 2) return 1.0;
  const double mean = std::accumulate(d.begin(), d.end(), 0.0) / static_cast<double>(n);
  double ss = 0.0;
  for (double v : d) ss += (v - mean) * (v - mean);
  const double se = std::sqrt(ss / static_cast<double>(n - 1) / static_cast<double>(n));
  if (se <= 0.0) return mean > 0.0 ? 0.0 : 1.0;
  const boost::math::students_t dist(static_cast<double>(n - 1));
  return boost::math::cdf(boost::math::complement(dist, mean / se));
}

double aicc(double sse, std::size_t n, std::size_t k) {
  // Hurvich & Tsai (1989): AIC + 2k(k+1)/(n-k-1), AIC = n ln(SSE/n) + 2k for Gaussian errors.
  const double nn = static_cast<double>(n), kk = static_cast<double>(k);
  if (n <= k + 1) return INFINITY;
  return nn * std::log(std::max(sse, 1e-300) / nn) + 2.0 * kk +
         2.0 * kk * (kk + 1.0) / (nn - kk - 1.0);
}

// ---------------------------------------------------------------- regimes in words

std::string Regime::sentence() const {
  const std::string cond = condition_words.empty() ? std::string() : " " + condition_words;
  const std::string interval =
      std::isfinite(ci_pct) ? fmt::format("{:.1f} ± {:.1f} %", std::abs(gap_pct), ci_pct)
                            : fmt::format("{:.1f} % (one case, no interval)", std::abs(gap_pct));
  const std::string high_low = gap_pct < 0.0 ? " too low" : " too high";
  const std::string sig = signal_words(feature.signal);
  switch (feature.statistic) {
    case Statistic::lag: {
      // gap = -lag / scale: a positive lag (the measurement late) is a negative gap.
      const double unit = std::isfinite(value_scale) ? value_scale : 1.0;
      const double lag_ms = -gap_pct / 100.0 * unit * 1000.0;
      const std::string ci =
          std::isfinite(ci_pct) ? fmt::format(" ± {:.1f}", ci_pct / 100.0 * unit * 1000.0) : "";
      return fmt::format("measured {} {} the model by {:.1f}{} ms{}", sig,
                         lag_ms >= 0.0 ? "lags" : "leads", std::abs(lag_ms), ci, cond);
    }
    case Statistic::profile:
      return fmt::format("{}{}{} at {:g}-{:g} mm depth, by {}", sig, high_low, cond,
                         feature.depth_lo_um / 1000.0, feature.depth_hi_um / 1000.0, interval);
    case Statistic::slope:
      return fmt::format("rise of {} over {:g}-{:g} mm depth{}{}, by {}", sig,
                         feature.depth_lo_um / 1000.0, feature.depth_hi_um / 1000.0, high_low, cond,
                         interval);
    case Statistic::spike_rate:
      return fmt::format("spikes of {} {} in the model{}, by {}", sig,
                         gap_pct < 0.0 ? "too rare" : "too frequent", cond, interval);
    case Statistic::spike_height:
      return fmt::format("spikes of {}{} in the model{}, by {}", sig,
                         gap_pct < 0.0 ? " too small" : " too high", cond, interval);
    default:
      break;
  }
  const std::string stat = feature.statistic == Statistic::mean   ? "mean "
                           : feature.statistic == Statistic::peak ? "peak "
                                                                  : "fluctuation of ";
  return stat + sig + high_low + cond + ", " + phase_words(feature.phase) + ", by " + interval;
}

namespace {

// ---------------------------------------------------------------- comparison of one data set

/// The simulated record restricted to the measured depth range (a simulator may drill deeper).
Signals crop_to_depth(const Signals& s, double min_depth_m, double max_depth_m) {
  Signals out;
  for (std::size_t i = 0; i < s.t_s.size(); ++i) {
    if (s.depth_m[i] < min_depth_m || s.depth_m[i] > max_depth_m) continue;
    out.t_s.push_back(s.t_s[i]);
    out.depth_m.push_back(s.depth_m[i]);
    for (Signal sig : kAllSignals)
      if (!signal_values(s, sig).empty())
        signal_values(out, sig).push_back(signal_values(s, sig)[i]);
  }
  return out;
}

/// Before contact the model has no load source but the rig: only the mean (the level) is
/// compared there. The peak and the fluctuation of a record in air measure sensor noise and rig
/// vibration, which no candidate effect models and which would otherwise dominate the gap.
bool compared(const FeatureKey& k) {
  return k.phase != Phase::before_contact || k.statistic == Statistic::mean;
}

/// Quantities measured in other units than the signal: no part of its typical magnitude.
bool own_units(const FeatureKey& k) {
  return k.statistic != Statistic::lag && k.statistic != Statistic::spike_rate;
}

std::string settings_key(const EffectSettings& s) {
  std::string key = fmt::format("r{}", s.realisation);
  for (const auto& [k, v] : s.values) key += fmt::format(" {}={:.17g}", k, v);
  return key;
}

class GapEvaluator {
 public:
  GapEvaluator(const MeasuredData& data, CaseSimulator& sim, const GapOptions& o)
      : data_(data), sim_(sim), o_(o), fo_(o.feature_options()), scalar_mode_(!data.time_series()) {
    const std::size_t n = data.cases.size();
    measured_.resize(n);
    thresholds_.resize(n);
    cache_.resize(n);
    for (std::size_t c = 0; c < n; ++c) {
      const MeasuredCase& mc = data.cases[c];
      if (scalar_mode_) {
        if (mc.scalars.empty())
          throw InputError(fmt::format("{}: case '{}' has neither a time series nor scalars",
                                       data.source.string(), mc.conditions.name));
        measured_[c] = mc.scalars;
      } else {
        // The spike threshold of each signal is fixed by the measured record and used for the
        // model's records too, so that both are counted alike.
        if (o.spike_threshold > 0.0)
          for (Signal sig : kAllSignals) {
            SpikeScale sc = spike_scale(*mc.signals, sig, o.spike_window_s, o.spike_threshold);
            if (!sc.empty()) thresholds_[c][sig] = std::move(sc);
          }
        measured_[c] = record_features(*mc.signals, profile_options(c), thresholds_[c]);
        if (o.max_lag_s > 0.0)
          for (Signal sig : kAllSignals)
            if (!signal_values(*mc.signals, sig).empty())
              measured_[c][{sig, Phase::all, Statistic::lag}] = 0.0;
      }
    }
    // Typical magnitude of each signal: RMS over cases of its largest |feature| in its own units.
    std::map<Signal, std::pair<double, int>> acc;
    for (const auto& m : measured_) {
      std::map<Signal, double> largest;
      for (const auto& [k, v] : m)
        if (own_units(k)) largest[k.signal] = std::max(largest[k.signal], std::abs(v));
      for (const auto& [sig, v] : largest) {
        acc[sig].first += v * v;
        acc[sig].second += 1;
      }
    }
    for (const auto& [sig, a] : acc) reference_[sig] = std::sqrt(a.first / std::max(a.second, 1));
    // Baseline simulations; the compared keys are those both sides have.
    baseline_.resize(n);
    keys_.resize(n);
    for (std::size_t c = 0; c < n; ++c) {
      baseline_[c] = prepare(c, sim_.simulate(data.cases[c].conditions, EffectSettings{}));
      ++simulations_;
      const auto f = features_of(c, baseline_[c]);
      for (const auto& [k, v] : measured_[c])
        if (f.count(k) && compared(k)) keys_[c].push_back(k);
      if (keys_[c].empty())
        throw RunError(
            fmt::format("case '{}': the simulation and the measurement share no compared quantity "
                        "(signals, phases)",
                        data.cases[c].conditions.name));
    }
    if (o.max_realisation_scatter > 0.0) drop_irreproducible();
    make_weights();
  }

  /// Scatter of each compared quantity between two soil realisations of the baseline (RMS over
  /// cases of the scaled difference / sqrt 2: one realisation's standard deviation), and whether
  /// it was compared (scatter <= gap.max_realisation_scatter).
  const std::map<FeatureKey, std::pair<double, bool>>& scatter() const { return scatter_; }

  std::size_t cases() const { return data_.cases.size(); }
  bool scalar_mode() const { return scalar_mode_; }
  const std::vector<FeatureKey>& keys(std::size_t c) const { return keys_[c]; }
  double measured(std::size_t c, const FeatureKey& k) const { return measured_[c].at(k); }
  const Signals& baseline(std::size_t c) const { return baseline_[c]; }
  /// Sum of the squared weights of case c (the number of feature kinds it has).
  double weight_sum(std::size_t c) const { return weight_sum_[c]; }
  std::size_t simulations() const { return simulations_; }

  double scale(std::size_t c, const FeatureKey& k) const {
    if (k.statistic == Statistic::lag) return o_.lag_scale_s;
    if (k.statistic == Statistic::spike_rate)
      return std::max(std::abs(measured_[c].at(k)), o_.spike_rate_floor_per_m);
    const auto it = reference_.find(k.signal);
    // A band's rise and a spike's height are measured against a fifth of the signal's typical
    // magnitude at least: a flat band or a record without spikes would make any rise infinite.
    const double share = k.statistic == Statistic::slope || k.statistic == Statistic::spike_height
                             ? std::max(o_.relative_floor, kShapeFloor)
                             : o_.relative_floor;
    const double floor = share * (it == reference_.end() ? 1.0 : it->second);
    return std::max(std::abs(measured_[c].at(k)), std::max(floor, 1e-300));
  }

  /// Features of a simulated record of case c: those of the record and its lag behind or ahead
  /// of the measured one.
  std::map<FeatureKey, double> features_of(std::size_t c, const Signals& s) const {
    // Scalars (scalars.csv) are whole-record statistics such as the seed paper's peak torque.
    if (scalar_mode_) return whole_record_features(s);
    std::map<FeatureKey, double> f = record_features(s, profile_options(c), thresholds_[c]);
    if (o_.max_lag_s > 0.0)
      for (Signal sig : kAllSignals) {
        const double lag = record_lag_s(s, *data_.cases[c].signals, sig, o_.max_lag_s);
        if (std::isfinite(lag))
          f[{sig, Phase::all, Statistic::lag}] = -lag;  // the model leads by `lag`
      }
    return f;
  }

  /// Signals of case c with an effect (nullptr: baseline), cropped like the baseline. Soil
  /// settings are simulated once per value (a small cache per case), so a joint fit's
  /// discrepancy steps and the post-processing effects cost no new simulation.
  Signals signals(std::size_t c, const Effect* e, std::span<const double> p) {
    if (e == nullptr) return baseline_[c];
    EffectSettings settings;
    e->configure(p, settings);
    Signals s = settings.values.empty() ? baseline_[c] : simulated(c, settings);
    e->apply(data_.cases[c].conditions, p, s);
    return s;
  }

  /// Scaled residuals (sim - meas) / scale of case c, one per compared key; `weighted`: each
  /// multiplied by 1 / sqrt(number of keys of its kind in the case), so that every kind of
  /// feature (level, phase statistics, profile, slope, spikes, lag) weighs the same.
  std::vector<double> case_residuals(std::size_t c, const Effect* e, std::span<const double> p,
                                     bool weighted = true) {
    const auto f = features_of(c, signals(c, e, p));
    std::vector<double> r;
    r.reserve(keys_[c].size());
    for (std::size_t j = 0; j < keys_[c].size(); ++j) {
      const FeatureKey& k = keys_[c][j];
      const auto it = f.find(k);
      const double v = it == f.end() ? 0.0 : (it->second - measured_[c].at(k)) / scale(c, k);
      r.push_back(weighted ? weights_[c][j] * v : v);
    }
    return r;
  }

  std::vector<double> residuals(const std::vector<std::size_t>& cs, const Effect* e,
                                std::span<const double> p) {
    std::vector<double> all;
    for (std::size_t c : cs) {
      const auto r = case_residuals(c, e, p);
      all.insert(all.end(), r.begin(), r.end());
    }
    return all;
  }

 private:
  /// The feature options of case c: the profile averaged over one revolution's depth (the
  /// flight cycle would otherwise set each 5 mm bin's mean), at most 4 bins.
  FeatureOptions profile_options(std::size_t c) const {
    FeatureOptions f = fo_;
    const CaseConditions& cc = data_.cases[c].conditions;
    if (cc.speed_rpm > 0.0 && cc.feed_m_s > 0.0)
      f.profile_window_m = std::min(cc.feed_m_s * 60.0 / cc.speed_rpm, 4.0 * fo_.profile_bin_m);
    return f;
  }

  Signals simulated(std::size_t c, const EffectSettings& settings) {
    const std::string key = settings_key(settings);
    auto& cache = cache_[c];
    for (const auto& [k, s] : cache)
      if (k == key) return s;
    ++simulations_;
    Signals s = prepare(c, sim_.simulate(data_.cases[c].conditions, settings));
    constexpr std::size_t kCached = 6;
    if (cache.size() >= kCached) cache.erase(cache.begin());
    cache.emplace_back(key, s);
    return s;
  }

  void make_weights() {
    weights_.resize(keys_.size());
    weight_sum_.resize(keys_.size());
    for (std::size_t c = 0; c < keys_.size(); ++c) {
      std::map<std::string, std::size_t> count;
      for (const FeatureKey& k : keys_[c]) ++count[feature_kind(k)];
      weights_[c].clear();
      for (const FeatureKey& k : keys_[c])
        weights_[c].push_back(1.0 / std::sqrt(static_cast<double>(count[feature_kind(k)])));
      weight_sum_[c] = static_cast<double>(count.size());
    }
  }

  /// A quantity whose value changes more between two random soil realisations of the model than
  /// the allowed scatter is not reproducible by the model: no effect fit can match it, and its
  /// realisation noise would outweigh the effects' signatures. It is left out of the comparison.
  void drop_irreproducible() {
    std::map<FeatureKey, std::pair<double, int>> acc;
    for (std::size_t c = 0; c < data_.cases.size(); ++c) {
      EffectSettings other;
      other.realisation = kScatterRealisation;
      const auto f0 = features_of(c, baseline_[c]);
      const auto f1 = features_of(c, prepare(c, sim_.simulate(data_.cases[c].conditions, other)));
      ++simulations_;
      for (const FeatureKey& k : keys_[c]) {
        const auto it = f1.find(k);
        if (it == f1.end()) continue;
        const double d = (f0.at(k) - it->second) / scale(c, k);
        acc[k].first += 0.5 * d * d;
        acc[k].second += 1;
      }
    }
    for (const auto& [k, a] : acc) {
      const double sd = std::sqrt(a.first / a.second);
      scatter_[k] = {sd, sd <= o_.max_realisation_scatter};
    }
    for (std::size_t c = 0; c < data_.cases.size(); ++c) {
      std::erase_if(keys_[c], [&](const FeatureKey& k) {
        const auto it = scatter_.find(k);
        return it != scatter_.end() && !it->second.second;
      });
      if (keys_[c].empty())
        throw RunError(fmt::format(
            "case '{}': every compared quantity scatters between soil realisations by more "
            "than gap.max_realisation_scatter = {}",
            data_.cases[c].conditions.name, o_.max_realisation_scatter));
    }
  }

  static constexpr double kShapeFloor = 0.2;
  /// The realisation the scatter check draws (the self-test's "measured" data use 1, 2, ...).
  static constexpr std::uint64_t kScatterRealisation = 1000003;

  Signals prepare(std::size_t c, Signals s) const {
    const MeasuredCase& mc = data_.cases[c];
    if (!mc.signals) return s;
    const auto [lo, hi] =
        std::minmax_element(mc.signals->depth_m.begin(), mc.signals->depth_m.end());
    return crop_to_depth(s, *lo, *hi);
  }

  const MeasuredData& data_;
  CaseSimulator& sim_;
  const GapOptions& o_;
  FeatureOptions fo_;
  bool scalar_mode_;
  std::vector<std::map<FeatureKey, double>> measured_;
  std::vector<std::map<Signal, SpikeScale>> thresholds_;
  std::map<Signal, double> reference_;
  std::vector<Signals> baseline_;
  std::vector<std::vector<FeatureKey>> keys_;
  std::vector<std::vector<double>> weights_;
  std::vector<double> weight_sum_;
  std::vector<std::vector<std::pair<std::string, Signals>>> cache_;
  std::size_t simulations_ = 0;
  std::map<FeatureKey, std::pair<double, bool>> scatter_;
};

double sum_sq(const std::vector<double>& r) {
  double s = 0.0;
  for (double v : r) s += v * v;
  return s;
}

// ---------------------------------------------------------------- where

struct CaseGroup {
  std::string condition, words;
  std::vector<std::size_t> members;
};

std::string format_value(double v) { return fmt::format("{:g}", v); }

/// Groups of cases by one operating variable: each distinct level (up to four levels), or
/// low / medium / high thirds of the cases when there are more.
std::vector<CaseGroup> level_groups(const MeasuredData& data, const std::string& var,
                                    const std::string& noun, const std::string& unit) {
  const std::size_t n = data.cases.size();
  std::vector<double> x(n);
  for (std::size_t c = 0; c < n; ++c)
    x[c] =
        var == "speed_rpm" ? data.cases[c].conditions.speed_rpm : data.cases[c].conditions.feed_m_s;
  std::vector<double> levels = x;
  std::sort(levels.begin(), levels.end());
  levels.erase(std::unique(levels.begin(), levels.end()), levels.end());
  std::vector<CaseGroup> groups;
  if (levels.size() < 2) return groups;
  auto rank_word = [&](std::size_t i, std::size_t count) {
    return i == 0 ? "low" : i + 1 == count ? "high" : "medium";
  };
  if (levels.size() <= 4) {
    for (std::size_t i = 0; i < levels.size(); ++i) {
      CaseGroup g;
      g.condition = var + "=" + format_value(levels[i]);
      g.words = fmt::format("at {} {} ({} {})", rank_word(i, levels.size()), noun,
                            format_value(levels[i]), unit);
      for (std::size_t c = 0; c < n; ++c)
        if (x[c] == levels[i]) g.members.push_back(c);
      groups.push_back(std::move(g));
    }
    return groups;
  }
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  for (std::size_t third = 0; third < 3; ++third) {
    CaseGroup g;
    const std::size_t lo = third * n / 3, hi = (third + 1) * n / 3;
    for (std::size_t i = lo; i < hi; ++i) g.members.push_back(order[i]);
    if (g.members.empty()) continue;
    const double a = x[g.members.front()], b = x[g.members.back()];
    g.condition = fmt::format("{}={}..{}", var, format_value(a), format_value(b));
    g.words = fmt::format("at {} {} ({}-{} {})", rank_word(third, 3), noun, format_value(a),
                          format_value(b), unit);
    groups.push_back(std::move(g));
  }
  return groups;
}

std::vector<CaseGroup> condition_groups(const MeasuredData& data) {
  std::vector<CaseGroup> groups;
  CaseGroup all;
  all.condition = "all";
  all.members.resize(data.cases.size());
  std::iota(all.members.begin(), all.members.end(), 0);
  groups.push_back(std::move(all));
  for (auto& g : level_groups(data, "speed_rpm", "speed", "rpm")) groups.push_back(std::move(g));
  for (auto& g : level_groups(data, "feed_m_s", "feed", "m/s")) groups.push_back(std::move(g));
  return groups;
}

nlohmann::json regime_json(const Regime& r) {
  return {{"condition", r.condition},
          {"signal", signal_name(r.feature.signal)},
          {"phase", phase_name(r.feature.phase)},
          {"statistic", statistic_name(r.feature.statistic)},
          {"gap_pct", r.gap_pct},
          {"ci_pct", std::isfinite(r.ci_pct) ? nlohmann::json(r.ci_pct) : nlohmann::json(nullptr)},
          {"cases", r.cases},
          {"significant", r.significant()},
          {"sentence", r.sentence()}};
}

/// Mean scaled residual of a subset of features per case, with its t-interval over cases.
nlohmann::json marginal(const std::vector<std::vector<double>>& r, GapEvaluator& ev,
                        const std::function<bool(const FeatureKey&)>& in, double confidence) {
  std::vector<double> per_case;
  double ss = 0.0;
  std::size_t count = 0;
  for (std::size_t c = 0; c < r.size(); ++c) {
    double s = 0.0;
    std::size_t m = 0;
    for (std::size_t j = 0; j < r[c].size(); ++j)
      if (in(ev.keys(c)[j])) {
        s += r[c][j];
        ss += r[c][j] * r[c][j];
        ++m;
      }
    count += m;
    if (m > 0) per_case.push_back(s / static_cast<double>(m));
  }
  if (per_case.empty()) return nullptr;
  const double mean =
      std::accumulate(per_case.begin(), per_case.end(), 0.0) / static_cast<double>(per_case.size());
  const double ci = t_interval_half_width(per_case, confidence);
  return {{"gap_pct", 100.0 * mean},
          {"ci_pct", std::isfinite(ci) ? nlohmann::json(100.0 * ci) : nlohmann::json(nullptr)},
          {"rms_pct", 100.0 * std::sqrt(ss / static_cast<double>(count))},
          {"cases", per_case.size()}};
}

/// A statement of the "where" in words, over the signal features.
struct Finding {
  double strength = 0.0;  // lower end of |gap| (scaled, per unit), for the order
  std::string kind;       // "profile", "lag", "spikes", "level", "regime"
  std::string sentence;
};

double mean_of(const std::vector<double>& x) {
  return x.empty() ? 0.0 : std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
}

std::string depth_mm(int um) { return fmt::format("{:g} mm", um / 1000.0); }

/// Words over the depth profile of one signal: a split into the part above and below a depth
/// (the two-segment least-squares fit of the mean profile gap over cases) when that explains
/// most of the profile's variation and the two parts differ by 10 points or more; otherwise
/// the level over the whole depth.
std::optional<Finding> profile_finding(Signal sig, const std::vector<std::vector<double>>& r,
                                       GapEvaluator& ev, double confidence) {
  // Per depth bin: the residual of each case that has it.
  std::map<int, std::pair<int, std::vector<std::pair<std::size_t, double>>>>
      bins;  // lo -> (hi, (case, r))
  for (std::size_t c = 0; c < r.size(); ++c)
    for (std::size_t j = 0; j < r[c].size(); ++j) {
      const FeatureKey& k = ev.keys(c)[j];
      if (k.signal != sig || k.statistic != Statistic::profile) continue;
      auto& b = bins[k.depth_lo_um];
      b.first = k.depth_hi_um;
      b.second.emplace_back(c, r[c][j]);
    }
  if (bins.size() < 2) return std::nullopt;
  std::vector<int> lo;
  std::vector<double> m;
  for (const auto& [l, b] : bins) {
    lo.push_back(l);
    double s = 0.0;
    for (const auto& cr : b.second) s += cr.second;
    m.push_back(s / static_cast<double>(b.second.size()));
  }
  const std::size_t nb = m.size();
  const double all_mean = mean_of(m);
  double sse0 = 0.0;
  for (double v : m) sse0 += (v - all_mean) * (v - all_mean);
  std::size_t best_k = 0;
  double best_sse = INFINITY, mean_above = 0.0, mean_below = 0.0;
  for (std::size_t k = 1; k < nb; ++k) {
    const std::vector<double> a(m.begin(), m.begin() + static_cast<std::ptrdiff_t>(k)),
        b(m.begin() + static_cast<std::ptrdiff_t>(k), m.end());
    const double ma = mean_of(a), mb = mean_of(b);
    double sse = 0.0;
    for (double v : a) sse += (v - ma) * (v - ma);
    for (double v : b) sse += (v - mb) * (v - mb);
    if (sse < best_sse) {
      best_sse = sse;
      best_k = k;
      mean_above = ma;
      mean_below = mb;
    }
  }
  // Per-case mean over a set of bins, and its interval over cases.
  auto interval = [&](std::size_t from, std::size_t to) {
    std::vector<double> sum(r.size(), 0.0), cnt(r.size(), 0.0);
    std::size_t i = 0;
    for (const auto& [l, b] : bins) {
      if (i >= from && i < to)
        for (const auto& cr : b.second) {
          sum[cr.first] += cr.second;
          cnt[cr.first] += 1.0;
        }
      ++i;
    }
    std::vector<double> per_case;
    for (std::size_t c = 0; c < r.size(); ++c)
      if (cnt[c] > 0.0) per_case.push_back(sum[c] / cnt[c]);
    return t_interval_half_width(per_case, confidence);
  };
  Finding f;
  f.kind = "profile";
  const std::string words = signal_words(sig);
  auto high_low = [](double v) { return v < 0.0 ? "too low" : "too high"; };
  const bool split =
      best_k > 0 && best_sse < 0.5 * sse0 && std::abs(mean_below - mean_above) >= 0.1;
  if (split) {
    const bool below_leads = std::abs(mean_below) >= std::abs(mean_above);
    const double lead = below_leads ? mean_below : mean_above,
                 other = below_leads ? mean_above : mean_below;
    const double ci = below_leads ? interval(best_k, nb) : interval(0, best_k);
    const double ci_v = std::isfinite(ci) ? ci : 0.0;
    if (std::abs(lead) <= ci_v) return std::nullopt;
    const std::string rest =
        std::abs(other) < 0.1
            ? fmt::format("within {:.0f} %", std::max(1.0, 100.0 * std::abs(other)))
            : fmt::format("{} by {:.0f} %", high_low(other), 100.0 * std::abs(other));
    f.sentence =
        fmt::format("{} {} {} {} by {:.0f} ± {:.0f} %, {} it {}", words, high_low(lead),
                    below_leads ? "below" : "above", depth_mm(lo[best_k]), 100.0 * std::abs(lead),
                    100.0 * ci_v, below_leads ? "above" : "below", rest);
    f.strength = std::abs(lead) - ci_v;
    return f;
  }
  const double ci = interval(0, nb);
  const double ci_v = std::isfinite(ci) ? ci : 0.0;
  if (std::abs(all_mean) < 0.05 || std::abs(all_mean) <= ci_v) return std::nullopt;
  f.sentence = fmt::format("{} {} over the whole depth by {:.0f} ± {:.0f} %", words,
                           high_low(all_mean), 100.0 * std::abs(all_mean), 100.0 * ci_v);
  f.strength = std::abs(all_mean) - ci_v;
  return f;
}

/// Spikes in words: how much more (or less) frequent and high the measured spikes are than the
/// model's, when the rate gap is significant.
std::optional<Finding> spike_finding(Signal sig, const std::vector<std::vector<double>>& r,
                                     GapEvaluator& ev, double confidence) {
  std::vector<double> meas_rate, sim_rate, meas_h, sim_h, scaled;
  for (std::size_t c = 0; c < r.size(); ++c)
    for (std::size_t j = 0; j < r[c].size(); ++j) {
      const FeatureKey& k = ev.keys(c)[j];
      if (k.signal != sig) continue;
      const double meas = ev.measured(c, k), sim = meas + r[c][j] * ev.scale(c, k);
      if (k.statistic == Statistic::spike_rate) {
        meas_rate.push_back(meas);
        sim_rate.push_back(sim);
        scaled.push_back(r[c][j]);
      } else if (k.statistic == Statistic::spike_height) {
        meas_h.push_back(meas);
        sim_h.push_back(sim);
      }
    }
  if (scaled.size() < 2) return std::nullopt;
  const double g = mean_of(scaled), ci = t_interval_half_width(scaled, confidence);
  if (!(std::abs(g) > ci)) return std::nullopt;
  const double rm = mean_of(meas_rate), rs = mean_of(sim_rate);
  Finding f;
  f.kind = "spikes";
  f.strength = std::abs(g) - ci;
  const std::string ratio = rs > 0.0 ? fmt::format("{:.1f}×", rm / rs) : std::string("infinitely");
  f.sentence = fmt::format(
      "{} spikes {} as frequent in the measurement as in the model ({:.0f} vs {:.0f} per metre "
      "drilled)",
      signal_words(sig), ratio, rm, rs);
  const double hm = mean_of(meas_h), hs = mean_of(sim_h);
  if (hs > 0.0 && hm > 0.0) f.sentence += fmt::format(", {:.1f}× as high", hm / hs);
  return f;
}

/// The level before contact in the signal's units: the rig alone (drivetrain losses).
std::optional<Finding> level_finding(Signal sig, const std::vector<std::vector<double>>& r,
                                     GapEvaluator& ev, double confidence) {
  std::vector<double> diff, scaled;
  for (std::size_t c = 0; c < r.size(); ++c)
    for (std::size_t j = 0; j < r[c].size(); ++j) {
      const FeatureKey& k = ev.keys(c)[j];
      if (k.signal != sig || k.statistic != Statistic::mean || k.phase != Phase::before_contact)
        continue;
      diff.push_back(r[c][j] * ev.scale(c, k));
      scaled.push_back(r[c][j]);
    }
  if (scaled.size() < 2) return std::nullopt;
  const double g = mean_of(scaled), ci = t_interval_half_width(scaled, confidence);
  if (!(std::abs(g) > ci)) return std::nullopt;
  const double d = mean_of(diff), dci = t_interval_half_width(diff, confidence);
  Finding f;
  f.kind = "level";
  f.strength = std::abs(g) - ci;
  f.sentence = fmt::format("{} before contact (the rig alone) {} by {:.3g} ± {:.2g} {}",
                           signal_words(sig), d < 0.0 ? "too low" : "too high", std::abs(d), dci,
                           sig == Signal::torque ? "N m" : "N");
  return f;
}

nlohmann::json where_analysis(GapEvaluator& ev, const MeasuredData& data, const GapOptions& o,
                              std::vector<Regime>& regimes) {
  const std::size_t n = ev.cases();
  std::vector<std::vector<double>> r(n);
  for (std::size_t c = 0; c < n; ++c) r[c] = ev.case_residuals(c, nullptr, {}, false);

  std::set<FeatureKey> all_keys;
  for (std::size_t c = 0; c < n; ++c) all_keys.insert(ev.keys(c).begin(), ev.keys(c).end());
  for (const CaseGroup& g : condition_groups(data)) {
    for (const FeatureKey& k : all_keys) {
      std::vector<double> x;
      for (std::size_t c : g.members) {
        const auto& ks = ev.keys(c);
        const auto it = std::find(ks.begin(), ks.end(), k);
        if (it != ks.end()) x.push_back(r[c][std::size_t(it - ks.begin())]);
      }
      if (x.empty()) continue;
      Regime reg;
      reg.condition = g.condition;
      reg.condition_words = g.words;
      reg.feature = k;
      if (k.statistic == Statistic::lag) reg.value_scale = o.lag_scale_s;
      reg.cases = x.size();
      reg.gap_pct =
          100.0 * std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
      reg.ci_pct = 100.0 * t_interval_half_width(x, o.confidence);
      regimes.push_back(reg);
    }
  }
  // Most telling first: significant regimes by the lower end of their interval, |gap| - ci,
  // so that among the many regimes compared (multiple comparisons: about 5 % come out
  // "significant" by chance) a large but poorly determined gap does not lead; then the rest.
  auto lower_end = [](const Regime& r) {
    return std::abs(r.gap_pct) - (std::isfinite(r.ci_pct) ? r.ci_pct : 0.0);
  };
  std::stable_sort(regimes.begin(), regimes.end(), [&](const Regime& a, const Regime& b) {
    if (a.significant() != b.significant()) return a.significant();
    if (a.significant()) return lower_end(a) > lower_end(b);
    return std::abs(a.gap_pct) > std::abs(b.gap_pct);
  });

  nlohmann::json out;
  nlohmann::json list = nlohmann::json::array();
  constexpr std::size_t kWhereListed =
      20;  // the summary lists the leading regimes; where.csv has all
  for (std::size_t i = 0; i < regimes.size() && i < kWhereListed; ++i)
    list.push_back(regime_json(regimes[i]));
  out["where"] = list;
  // In words over the signal features: the depth profile, the lag, the spikes, the level in air,
  // and the leading regime; the strongest first (lower end of the interval of the scaled gap).
  std::vector<Finding> findings;
  if (!ev.scalar_mode())
    for (Signal s : kAllSignals) {
      for (auto f : {profile_finding(s, r, ev, o.confidence), spike_finding(s, r, ev, o.confidence),
                     level_finding(s, r, ev, o.confidence)})
        if (f) findings.push_back(*f);
      for (const Regime& g : regimes)
        if (g.condition == "all" && g.feature.signal == s &&
            g.feature.statistic == Statistic::lag && g.significant())
          findings.push_back({std::abs(g.gap_pct) / 100.0 - g.ci_pct / 100.0, "lag", g.sentence()});
    }
  if (!regimes.empty() && regimes.front().significant()) {
    const Regime& g = regimes.front();
    findings.push_back({(std::abs(g.gap_pct) - (std::isfinite(g.ci_pct) ? g.ci_pct : 0.0)) / 100.0,
                        "regime", g.sentence()});
  }
  std::stable_sort(findings.begin(), findings.end(),
                   [](const Finding& a, const Finding& b) { return a.strength > b.strength; });
  nlohmann::json words = nlohmann::json::array();
  std::string sentence;
  for (std::size_t i = 0; i < findings.size(); ++i) {
    words.push_back({{"kind", findings[i].kind},
                     {"sentence", findings[i].sentence},
                     {"strength", findings[i].strength}});
    if (i < 3) sentence += (i == 0 ? "" : "; ") + findings[i].sentence;
  }
  out["where_words"] = words;
  out["where_sentence"] = regimes.empty() ? std::string("nothing to compare")
                          : !sentence.empty()
                              ? sentence
                              : "no regime differs significantly from the measurement";
  nlohmann::json by_signal, by_phase, by_statistic, by_condition = nlohmann::json::array();
  for (Signal s : kAllSignals) {
    auto m = marginal(
        r, ev, [&](const FeatureKey& k) { return k.signal == s; }, o.confidence);
    if (!m.is_null()) by_signal[signal_name(s)] = m;
  }
  for (Phase p : {Phase::before_contact, Phase::tip_entry, Phase::flight_engagement,
                  Phase::steady_cutting, Phase::all}) {
    auto m = marginal(
        r, ev, [&](const FeatureKey& k) { return k.phase == p; }, o.confidence);
    if (!m.is_null()) by_phase[phase_name(p)] = m;
  }
  for (Statistic s : kEveryStatistic) {
    auto m = marginal(
        r, ev, [&](const FeatureKey& k) { return k.statistic == s; }, o.confidence);
    if (!m.is_null()) by_statistic[statistic_name(s)] = m;
  }
  for (const CaseGroup& g : condition_groups(data)) {
    double sum = 0.0, ss = 0.0;
    std::size_t count = 0;
    std::vector<double> per_case;
    for (std::size_t c : g.members) {
      const double s = std::accumulate(r[c].begin(), r[c].end(), 0.0);
      sum += s;
      ss += sum_sq(r[c]);
      count += r[c].size();
      per_case.push_back(s / static_cast<double>(r[c].size()));
    }
    const double ci = t_interval_half_width(per_case, o.confidence);
    by_condition.push_back(
        {{"condition", g.condition},
         {"gap_pct", 100.0 * sum / static_cast<double>(count)},
         {"ci_pct", std::isfinite(ci) ? nlohmann::json(100.0 * ci) : nlohmann::json(nullptr)},
         {"rms_pct", 100.0 * std::sqrt(ss / static_cast<double>(count))},
         {"cases", g.members.size()}});
  }
  out["by_signal"] = by_signal;
  out["by_phase"] = by_phase;
  out["by_statistic"] = by_statistic;
  out["by_condition"] = by_condition;
  return out;
}

// ---------------------------------------------------------------- which and how far

struct CandidateResult {
  std::shared_ptr<const Effect> effect;  // null: baseline; a WithDiscrepancy for joint fits
  std::vector<double> params;            // fitted on all cases
  double train_sse = 0.0;                // weighted
  double train_w = 0.0;                  // sum of the squared weights
  std::size_t train_count = 0;           // residuals (for AICc)
  std::vector<double> held_sse;          // per case, from the fold that held it out
  std::vector<double> held_w;
  double p_value = 1.0;
  double aicc_value = 0.0;
  double shrink = 0.0;  // of the reference's held-out gap
  bool significant = false;
  std::size_t k() const { return effect ? effect->parameters().size() : 0; }
  double train_gap_pct() const { return 100.0 * std::sqrt(train_sse / train_w); }
  double held_out_gap_pct() const {
    const double s = std::accumulate(held_sse.begin(), held_sse.end(), 0.0);
    const double n = std::accumulate(held_w.begin(), held_w.end(), 0.0);
    return 100.0 * std::sqrt(s / n);
  }
  std::vector<double> held_mse() const {
    std::vector<double> m(held_sse.size());
    for (std::size_t c = 0; c < m.size(); ++c) m[c] = held_sse[c] / held_w[c];
    return m;
  }
  std::string name() const { return effect ? effect->name() : "baseline"; }
  /// The effect's own parameters (without the discrepancy's of a joint fit).
  const Effect* own_effect() const {
    if (const auto* j = dynamic_cast<const WithDiscrepancy*>(effect.get())) return &j->effect();
    return effect.get();
  }
  std::size_t own_k() const { return own_effect() ? own_effect()->parameters().size() : 0; }
};

std::vector<std::vector<std::size_t>> make_folds(std::size_t n, int folds) {
  const std::size_t k =
      (folds <= 0 || static_cast<std::size_t>(folds) >= n) ? n : static_cast<std::size_t>(folds);
  std::vector<std::vector<std::size_t>> f(k);
  for (std::size_t c = 0; c < n; ++c) f[c % k].push_back(c);
  return f;
}

std::vector<double> lower_bounds(const Effect& e) {
  std::vector<double> v;
  for (const auto& p : e.parameters()) v.push_back(p.lower);
  return v;
}
std::vector<double> upper_bounds(const Effect& e) {
  std::vector<double> v;
  for (const auto& p : e.parameters()) v.push_back(p.upper);
  return v;
}

BoundedFit fit_effect(GapEvaluator& ev, const Effect& e, const std::vector<std::size_t>& train,
                      const std::vector<double>& start, const LeastSquaresOptions& lso) {
  return bounded_least_squares(
      [&](const std::vector<double>& x) { return ev.residuals(train, &e, x); }, lower_bounds(e),
      upper_bounds(e), start, lso);
}

/// A fold's fit starts at the full fit, a few steps away from its own optimum.
constexpr int kFoldIterations = 8;

/// Fit on all cases and on each fold's training cases; score on the held-out cases. `start`
/// (optional): where the full fit starts besides its grid; `grid_dims`: the leading parameters
/// the grid spans (a joint fit grids its effect and starts the discrepancy at the model fit).
CandidateResult evaluate_candidate(GapEvaluator& ev, std::shared_ptr<const Effect> effect,
                                   const std::vector<std::vector<std::size_t>>& folds,
                                   const GapOptions& o, const std::vector<double>& start = {},
                                   int grid_dims = -1) {
  CandidateResult res;
  res.effect = effect;
  const std::size_t n = ev.cases();
  std::vector<std::size_t> all(n);
  std::iota(all.begin(), all.end(), 0);
  res.held_sse.assign(n, 0.0);
  res.held_w.assign(n, 0.0);
  for (std::size_t c = 0; c < n; ++c) res.train_w += ev.weight_sum(c);
  if (!effect) {
    const auto r = ev.residuals(all, nullptr, {});
    res.train_sse = sum_sq(r);
    res.train_count = r.size();
    for (std::size_t c = 0; c < n; ++c) {
      res.held_sse[c] = sum_sq(ev.case_residuals(c, nullptr, {}));
      res.held_w[c] = ev.weight_sum(c);
    }
    return res;
  }
  LeastSquaresOptions full_options = o.fit;
  full_options.grid_dims = grid_dims;
  const BoundedFit full = fit_effect(ev, *effect, all, start, full_options);
  res.params = full.x;
  const auto r = ev.residuals(all, effect.get(), full.x);
  res.train_sse = sum_sq(r);
  res.train_count = r.size();
  // Folds start from the full fit (a start only: each fold is fitted on its own training cases).
  LeastSquaresOptions fold_options = o.fit;
  fold_options.grid_points_per_axis = 1;
  fold_options.starts = 1;
  fold_options.grid_dims = 0;
  fold_options.max_iterations = std::min(o.fit.max_iterations, kFoldIterations);
  for (const auto& test : folds) {
    std::vector<std::size_t> train;
    for (std::size_t c = 0; c < n; ++c)
      if (std::find(test.begin(), test.end(), c) == test.end()) train.push_back(c);
    const BoundedFit f = fit_effect(ev, *effect, train, full.x, fold_options);
    for (std::size_t c : test) {
      res.held_sse[c] = sum_sq(ev.case_residuals(c, effect.get(), f.x));
      res.held_w[c] = ev.weight_sum(c);
    }
  }
  return res;
}

nlohmann::json parameters_json(const CandidateResult& c) {
  nlohmann::json p = nlohmann::json::object();
  const Effect* e = c.own_effect();
  if (e == nullptr) return p;
  for (std::size_t i = 0; i < e->parameters().size() && i < c.params.size(); ++i)
    p[e->parameters()[i].name] = c.params[i];
  return p;
}

/// The discrepancy's part of a fit (a joint fit's trailing parameters, or the discrepancy's own).
nlohmann::json model_json(const CandidateResult& c) {
  nlohmann::json p = nlohmann::json::object();
  if (!c.effect) return p;
  const std::size_t own = dynamic_cast<const ModelDiscrepancy*>(c.effect.get()) ? 0 : c.own_k();
  if (own == c.params.size()) return p;
  for (std::size_t i = own; i < c.params.size(); ++i)
    p[c.effect->parameters()[i].name] = c.params[i];
  return p;
}

/// Names of the parameters fitted at (within 1e-6 of the range from) one of their bounds: the
/// data push the effect to the edge of its physical range and would take more of it.
std::vector<std::string> parameters_at_bounds(const CandidateResult& c) {
  std::vector<std::string> names;
  if (!c.effect) return names;
  for (std::size_t i = 0; i < c.params.size(); ++i) {
    const EffectParameter& p = c.effect->parameters()[i];
    const double tol = 1e-6 * (p.upper - p.lower);
    if (c.params[i] <= p.lower + tol || c.params[i] >= p.upper - tol) names.push_back(p.name);
  }
  return names;
}

/// Paired comparison of a candidate with a reference on the held-out cases: one-sided p-value
/// that it beats the reference, and the share of the reference's held-out gap it closes.
void judge(CandidateResult& c, const CandidateResult& reference, const GapOptions& o) {
  const std::vector<double> mse = c.held_mse(), ref = reference.held_mse();
  std::vector<double> d(mse.size());
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = ref[i] - mse[i];
  c.p_value = one_sided_p_greater(d);
  c.aicc_value = aicc(c.train_sse, c.train_count, c.k());
  const double before = reference.held_out_gap_pct(), after = c.held_out_gap_pct();
  c.shrink = before > 0.0 ? (before - after) / before : 0.0;
  c.significant =
      c.p_value < o.significance && after < before && c.shrink >= o.min_explained_shrink;
}

/// "the model is off by +23 % (measured / model = 1.23), rising to +31 % at the bottom"
std::string model_words(const nlohmann::json& m) {
  const double s = m.value("scale", 1.0), g = m.value("depth_trend", 0.0);
  std::string w = fmt::format("the model is off by {:+.0f} % (measured / model soil loads = {:.2f}",
                              100.0 * (s - 1.0), s);
  if (std::abs(g) >= 0.02)
    w += fmt::format(", {:+.0f} % at the surface and {:+.0f} % at the bottom",
                     100.0 * (s * (1.0 - g) - 1.0), 100.0 * (s * (1.0 + g) - 1.0));
  return w + ")";
}

}  // namespace

// ---------------------------------------------------------------- diagnose

nlohmann::json diagnose(const MeasuredData& data, CaseSimulator& sim, const GapOptions& o) {
  if (data.cases.size() < 3)
    throw InputError(fmt::format(
        "{}: {} cases: expected at least 3 (the effects are fitted and scored on held-out "
        "cases)",
        data.source.string(), data.cases.size()));
  const auto t_start = std::chrono::steady_clock::now();
  GapEvaluator ev(data, sim, o);
  nlohmann::json out;
  out["cases"] = ev.cases();
  out["data"] = ev.scalar_mode() ? "scalars" : "time_series";
  std::size_t features = 0;
  std::map<std::string, std::size_t> kinds;
  for (std::size_t c = 0; c < ev.cases(); ++c) {
    features += ev.keys(c).size();
    for (const FeatureKey& k : ev.keys(c)) ++kinds[feature_kind(k)];
  }
  out["compared_quantities"] = features;
  out["compared_by_kind"] = kinds;
  if (!ev.scatter().empty()) {
    nlohmann::json sc = nlohmann::json::array();
    std::size_t dropped = 0;
    for (const auto& [k, v] : ev.scatter()) {
      sc.push_back({{"quantity", feature_name(k)},
                    {"scatter_pct", 100.0 * v.first},
                    {"compared", v.second}});
      dropped += v.second ? 0 : 1;
    }
    out["realisation_scatter"] = sc;
    out["irreproducible_quantities"] = dropped;
  }

  // Where.
  std::vector<Regime> regimes;
  out.update(where_analysis(ev, data, o, regimes));
  if (!o.report_dir.empty()) {
    ensure_directory(o.report_dir);
    io::CsvTable table;
    table.columns = {"condition",  "signal",  "phase",  "statistic", "depth_lo_m",
                     "depth_hi_m", "gap_pct", "ci_pct", "cases",     "significant"};
    for (const Regime& g : regimes)
      table.rows.push_back(
          {g.condition, signal_name(g.feature.signal), phase_name(g.feature.phase),
           statistic_name(g.feature.statistic), fmt::format("{:g}", g.feature.depth_lo_um * 1e-6),
           fmt::format("{:g}", g.feature.depth_hi_um * 1e-6), fmt::format("{:.6g}", g.gap_pct),
           std::isfinite(g.ci_pct) ? fmt::format("{:.6g}", g.ci_pct) : "", std::to_string(g.cases),
           g.significant() ? "1" : "0"});
    io::write_csv(o.report_dir / "where.csv", table);
  }

  // Which: the model-form error first (it needs no simulation), then each effect jointly with
  // it; an effect is named only when it beats the discrepancy alone on the held-out cases.
  const auto folds = make_folds(ev.cases(), o.folds);
  const CandidateResult baseline = evaluate_candidate(ev, nullptr, folds, o);
  const double base_aicc = aicc(baseline.train_sse, baseline.train_count, 0);
  std::optional<CandidateResult> model;
  if (o.discrepancy) {
    spdlog::info("gap: fitting the model discrepancy ({} folds)", folds.size());
    model = evaluate_candidate(ev, o.discrepancy, folds, o, o.discrepancy->identity());
    judge(*model, baseline, o);
  }
  const CandidateResult& reference = model ? *model : baseline;
  std::vector<CandidateResult> cands;
  for (const auto& e : o.effects) {
    spdlog::info("gap: fitting effect '{}' ({} parameters{}, {} folds)", e->name(),
                 e->parameters().size(), model ? " + the model discrepancy" : "", folds.size());
    if (model) {
      auto joint = std::make_shared<const WithDiscrepancy>(e, o.discrepancy);
      std::vector<double> start;
      for (const auto& p : e->parameters()) start.push_back(0.5 * (p.lower + p.upper));
      start.insert(start.end(), model->params.begin(), model->params.end());
      cands.push_back(
          evaluate_candidate(ev, joint, folds, o, start, static_cast<int>(e->parameters().size())));
    } else {
      cands.push_back(evaluate_candidate(ev, e, folds, o));
    }
    judge(cands.back(), reference, o);
  }
  std::sort(cands.begin(), cands.end(), [](const CandidateResult& a, const CandidateResult& b) {
    return a.held_out_gap_pct() < b.held_out_gap_pct();
  });

  // Choice: the best significant candidate by held-out gap, replaced by one with fewer
  // parameters whose held-out error is within one standard error of it (the one-SE rule of
  // Hastie, Tibshirani & Friedman, Elements of Statistical Learning, 7.10, with the standard
  // error of the paired per-case differences, since the cases differ much more among
  // themselves than the candidates do on one case).
  const CandidateResult* chosen = nullptr;
  for (const CandidateResult& c : cands)
    if (c.significant) {
      chosen = &c;
      break;
    }
  if (chosen != nullptr) {
    const CandidateResult* best = chosen;
    const std::vector<double> mb = best->held_mse();
    for (const CandidateResult& c : cands) {
      if (!c.significant || c.k() >= chosen->k()) continue;
      const std::vector<double> mc = c.held_mse();
      std::vector<double> diff(mc.size());
      for (std::size_t i = 0; i < diff.size(); ++i) diff[i] = mc[i] - mb[i];
      const double mean =
          std::accumulate(diff.begin(), diff.end(), 0.0) / static_cast<double>(diff.size());
      double ss = 0.0;
      for (double v : diff) ss += (v - mean) * (v - mean);
      const double se =
          std::sqrt(ss / static_cast<double>(diff.size() - 1) / static_cast<double>(diff.size()));
      if (mean <= se) chosen = &c;
    }
  }

  auto candidate_json = [&](const CandidateResult& c) {
    return nlohmann::json{{"effect", c.name()},
                          {"meaning", c.effect->meaning()},
                          {"parameters", parameters_json(c)},
                          {"model", model_json(c)},
                          {"parameter_count", c.k()},
                          {"at_bounds", parameters_at_bounds(c)},
                          {"gap_pct", c.train_gap_pct()},
                          {"held_out_gap_pct", c.held_out_gap_pct()},
                          {"p_value", c.p_value},
                          {"shrink_pct", 100.0 * c.shrink},
                          {"significant", c.significant},
                          {"aicc", c.aicc_value},
                          {"delta_aicc", c.aicc_value - base_aicc}};
  };
  nlohmann::json ranking = nlohmann::json::object();
  nlohmann::json cand_list = nlohmann::json::array();
  for (const CandidateResult& c : cands) {
    ranking[c.name()] = c.held_out_gap_pct();
    cand_list.push_back(candidate_json(c));
  }
  out["ranking"] = ranking;
  out["ranking_order"] = nlohmann::json::array();
  for (const CandidateResult& c : cands) out["ranking_order"].push_back(c.name());
  out["candidates"] = cand_list;
  out["baseline"] = {{"gap_pct", baseline.train_gap_pct()},
                     {"held_out_gap_pct", baseline.held_out_gap_pct()},
                     {"aicc", base_aicc}};
  out["folds"] = folds.size();
  out["selection"] = fmt::format(
      "held-out cross-validation ({}), one-sided paired t-test over cases at p < {:g}, at least "
      "{:g} % of the "
      "reference's held-out gap closed, one-SE rule for fewer parameters; the reference of the "
      "effects is {}",
      o.folds <= 0 ? std::string("leave one case out") : fmt::format("{} folds", folds.size()),
      o.significance, 100.0 * o.min_explained_shrink,
      model ? "the model discrepancy alone" : "the model as it is");
  if (model) {
    nlohmann::json m = candidate_json(*model);
    m["parameters"] = model_json(*model);
    m["words"] = model_words(m["parameters"]);
    out["model_error"] = m;
  }

  // How far.
  out["gap_before_pct"] = baseline.train_gap_pct();
  out["held_out_gap_before_pct"] = baseline.held_out_gap_pct();
  const double before = baseline.held_out_gap_pct();
  const bool model_off = model && model->significant;
  const CandidateResult* best_any = cands.empty() ? nullptr : &cands.front();
  if (chosen != nullptr) {
    const double after = chosen->held_out_gap_pct();
    const auto bounds = parameters_at_bounds(*chosen);
    out["effect"] = chosen->name();
    out["verdict"] = "effect";
    out["explained"] = true;
    out["held_out_shrink_pct"] = before > 0.0 ? 100.0 * (before - after) / before : 0.0;
    out["effect_shrink_pct"] = 100.0 * chosen->shrink;
    out["fitted"] = parameters_json(*chosen);
    out["fitted_model"] = model_json(*chosen);
    out["fitted_at_bounds"] = bounds;
    out["gap_after_pct"] = chosen->train_gap_pct();
    out["held_out_gap_after_pct"] = after;
    const std::string at_bounds =
        bounds.empty()
            ? std::string()
            : fmt::format(
                  "; fitted at the bound of {} (the data want more of it than its range allows)",
                  fmt::join(bounds, ", "));
    std::string ref =
        model ? fmt::format(" (the model discrepancy alone: {:.1f} %; with it {})",
                            reference.held_out_gap_pct(), model_words(model_json(*chosen)))
              : std::string();
    out["conclusion"] = fmt::format(
        "{} explains the gap{}: held-out gap {:.1f} % -> {:.1f} %{} (p = {:.2g}, {} parameter{}){}",
        chosen->name(), model ? " beyond the model's own error" : std::string(" best"), before,
        after, ref, chosen->p_value, chosen->own_k(), chosen->own_k() == 1 ? "" : "s", at_bounds);
  } else {
    out["effect"] = "none";
    out["explained"] = false;
    out["fitted"] = nlohmann::json::object();
    out["fitted_at_bounds"] = nlohmann::json::array();
    std::string best_words;
    if (best_any != nullptr)
      best_words = fmt::format(
          " (best candidate {}: held-out gap {:.1f} % -> {:.1f} %, p = {:.2g}, {:.1f} % of the gap "
          "closed; gap.min_explained_shrink = {:g} %)",
          best_any->name(), reference.held_out_gap_pct(), best_any->held_out_gap_pct(),
          best_any->p_value, 100.0 * best_any->shrink, 100.0 * o.min_explained_shrink);
    if (model_off) {
      const double after = model->held_out_gap_pct();
      out["verdict"] = "model_error";
      out["held_out_shrink_pct"] = before > 0.0 ? 100.0 * (before - after) / before : 0.0;
      out["fitted_model"] = model_json(*model);
      out["gap_after_pct"] = model->train_gap_pct();
      out["held_out_gap_after_pct"] = after;
      out["conclusion"] = fmt::format(
          "{}; no unmodelled effect is indicated: held-out gap {:.1f} % -> {:.1f} % with "
          "the model's own error (p = {:.2g}){}",
          model_words(model_json(*model)), before, after, model->p_value, best_words);
    } else {
      out["verdict"] = "none";
      out["held_out_shrink_pct"] = 0.0;
      out["fitted_model"] = nlohmann::json::object();
      out["gap_after_pct"] = baseline.train_gap_pct();
      out["held_out_gap_after_pct"] = before;
      out["conclusion"] = "no candidate explains the gap: none beats the " +
                          std::string(model ? "model (nor a model-form error of it)" : "baseline") +
                          " significantly on held-out cases" + best_words;
    }
  }
  out["cost"] = {
      {"simulations", ev.simulations()},
      {"wall_s",
       std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count()}};
  if (!o.report_dir.empty()) write_report(o.report_dir, out, data, sim, o);
  return out;
}

// ---------------------------------------------------------------- self-test

std::vector<CaseConditions> selftest_conditions(int n_cases, std::uint64_t seed) {
  // Seed paper Table 11 levels.
  constexpr std::array<double, 4> kSpeedsRpm = {100.0, 200.0, 300.0, 400.0};
  constexpr std::array<double, 3> kFeedsMS = {0.03, 0.05, 0.07};
  std::vector<CaseConditions> grid;
  for (double n : kSpeedsRpm)
    for (double v : kFeedsMS) grid.push_back({"", n, v, {}});
  std::mt19937_64 rng(seed);
  std::shuffle(grid.begin(), grid.end(), rng);
  std::vector<CaseConditions> out;
  for (int i = 0; i < n_cases; ++i) {
    CaseConditions c = grid[static_cast<std::size_t>(i) % grid.size()];
    c.name = fmt::format("case{:02d}", i + 1);
    out.push_back(c);
  }
  return out;
}

nlohmann::json selftest(CaseSimulator& sim, int n_cases, std::uint64_t seed,
                        const GapOptions& options) {
  if (n_cases < 3)
    throw InputError(fmt::format("gap selftest: --cases = {}: expected at least 3", n_cases));
  const int effect_trials =
      options.selftest_trials - options.selftest_controls - options.selftest_missets;
  if (effect_trials > 0 && options.effects.empty())
    throw InputError(
        "gap selftest: no candidate effect: expected gap.<effect>.consider = true for at least "
        "one");
  if (effect_trials < 0)
    throw InputError(fmt::format(
        "gap selftest: gap.selftest.trials = {}: expected at least gap.selftest.controls + "
        "gap.selftest.missets = {}",
        options.selftest_trials, options.selftest_controls + options.selftest_missets));
  const auto t_start = std::chrono::steady_clock::now();
  std::mt19937_64 rng(seed);
  std::vector<std::size_t> order(options.effects.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  const std::vector<CaseConditions> conds = selftest_conditions(n_cases, seed);
  // Trial plan: -1 control, -2 mis-set model soil, k >= 0 the k-th effect of the permutation.
  std::vector<int> plan;
  for (int i = 0; i < options.selftest_controls; ++i) plan.push_back(-1);
  for (int i = 0; i < options.selftest_missets; ++i) plan.push_back(-2);
  for (int i = 0; i < effect_trials; ++i) plan.push_back(i);
  std::shuffle(plan.begin(), plan.end(), rng);

  GapOptions blind = options;
  blind.report_dir.clear();
  nlohmann::json trials = nlohmann::json::array();
  nlohmann::json control_verdicts = nlohmann::json::array();
  int identified = 0, effects_identified = 0, missets_seen = 0;
  double shrink_sum = 0.0, train_shrink_sum = 0.0;
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (std::size_t t = 0; t < plan.size(); ++t) {
    const int kind = plan[t];
    const Effect* hidden =
        kind >= 0 ? options.effects[order[static_cast<std::size_t>(kind) % order.size()]].get()
                  : nullptr;
    std::vector<double> params;
    nlohmann::json pj = nlohmann::json::object();
    if (hidden != nullptr)
      for (const auto& p : hidden->parameters()) {
        const double cut = options.selftest_min_strength * (p.upper - p.lower);
        std::uniform_real_distribution<double> u(p.larger_is_stronger ? p.lower + cut : p.lower,
                                                 p.larger_is_stronger ? p.upper : p.upper - cut);
        params.push_back(u(rng));
        pj[p.name] = params.back();
      }
    double friction_scale = 1.0;
    if (kind == -2) {
      friction_scale =
          1.0 + (missets_seen % 2 == 0 ? 1.0 : -1.0) * options.selftest_misset_friction;
      ++missets_seen;
      pj["model.friction_scale"] = friction_scale;
    }
    MeasuredData data;
    data.source = fmt::format("selftest trial {}", t + 1);
    for (const CaseConditions& c : conds) {
      // Another soil realisation than the diagnosis simulates with, as in a real test.
      EffectSettings settings;
      settings.realisation = 1 + static_cast<std::uint64_t>(t);
      if (hidden != nullptr) hidden->configure(params, settings);
      if (kind == -2) settings.values["model.friction_scale"] = friction_scale;
      Signals s = sim.simulate(c, settings);
      if (hidden != nullptr) hidden->apply(c, params, s);
      for (Signal sig : kAllSignals) {
        auto& v = signal_values(s, sig);
        if (v.empty()) continue;
        double peak = 0.0;
        for (double x : v) peak = std::max(peak, std::abs(x));
        const double sigma = options.selftest_noise_fraction * peak;
        for (double& x : v) x += sigma * gauss(rng);
      }
      MeasuredCase mc;
      mc.conditions = c;
      mc.signals = std::move(s);
      data.cases.push_back(std::move(mc));
    }
    const nlohmann::json d = diagnose(data, sim, blind);
    const std::string truth = hidden != nullptr ? hidden->name() : "none";
    const bool ok = d["effect"] == truth;
    identified += ok ? 1 : 0;
    const double before = d["held_out_gap_before_pct"], after = d["held_out_gap_after_pct"];
    const double shrink = before > 0.0 ? 100.0 * (before - after) / before : 0.0;
    const double train_before = d["gap_before_pct"], train_after = d["gap_after_pct"];
    const double train_shrink =
        train_before > 0.0 ? 100.0 * (train_before - train_after) / train_before : 0.0;
    const std::string label = kind == -1 ? "control" : kind == -2 ? "mis-set soil" : "effect";
    if (hidden != nullptr) {
      effects_identified += ok ? 1 : 0;
      shrink_sum += shrink;
      train_shrink_sum += train_shrink;
    } else {
      control_verdicts.push_back({{"trial", t + 1},
                                  {"kind", label},
                                  {"verdict", d["verdict"]},
                                  {"effect", d["effect"]},
                                  {"conclusion", d["conclusion"]}});
    }
    spdlog::info(
        "gap selftest trial {} ({}): hidden {} found {} (held-out gap {:.1f} % -> {:.1f} %)", t + 1,
        label, truth, d["effect"].get<std::string>(), before, after);
    trials.push_back({{"kind", label},
                      {"hidden", truth},
                      {"parameters", pj},
                      {"found", d["effect"]},
                      {"verdict", d["verdict"]},
                      {"fitted", d["fitted"]},
                      {"fitted_model", d["fitted_model"]},
                      {"identified", ok},
                      {"ranking_order", d["ranking_order"]},
                      {"held_out_gap_before_pct", before},
                      {"held_out_gap_after_pct", after},
                      {"shrink_pct", shrink},
                      {"gap_before_pct", train_before},
                      {"gap_after_pct", train_after},
                      {"train_shrink_pct", train_shrink},
                      {"where_sentence", d["where_sentence"]},
                      {"conclusion", d["conclusion"]},
                      {"cost", d["cost"]}});
  }
  nlohmann::json out;
  out["cases"] = n_cases;
  out["trials"] = static_cast<int>(plan.size());
  out["identified"] = identified;
  out["identification_rate"] =
      plan.empty() ? 0.0 : static_cast<double>(identified) / static_cast<double>(plan.size());
  out["effect_trials"] = effect_trials;
  out["effects_identified"] = effects_identified;
  out["control_trials"] = options.selftest_controls + options.selftest_missets;
  out["controls_right"] = identified - effects_identified;
  out["control_verdicts"] = control_verdicts;
  out["mean_shrink_pct"] = effect_trials > 0 ? shrink_sum / effect_trials : 0.0;
  out["mean_train_shrink_pct"] = effect_trials > 0 ? train_shrink_sum / effect_trials : 0.0;
  out["seed"] = seed;
  out["cost"] = {
      {"wall_s",
       std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count()}};
  out["trial_results"] = trials;
  return out;
}

}  // namespace auger::gap
