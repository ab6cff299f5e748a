#include "gap/diagnosis.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>

#include <boost/math/distributions/students_t.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "core/config.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "io/csv.hpp"

namespace auger::gap {

// ---------------------------------------------------------------- options

GapOptions GapOptions::defaults() {
  GapOptions o;
  for (auto& e : standard_effects()) o.effects.push_back(std::shared_ptr<const Effect>(std::move(e)));
  return o;
}

GapOptions GapOptions::from_config(const Config& cfg) {
  GapOptions o;
  o.geometry.tip_length_m = cfg.number("auger.tip_length_m", 0.0, 1.0);
  o.geometry.pitch_m = cfg.positive("auger.pitch_m");
  o.geometry.steady_after_turns = cfg.number("gap.steady_after_turns", 0.0, 20.0);
  o.min_phase_samples = static_cast<std::size_t>(cfg.integer("gap.min_phase_samples", 2, 1000000));
  o.relative_floor = cfg.number("gap.relative_floor", 1e-6, 1.0);
  o.folds = static_cast<int>(cfg.integer("gap.folds", 0, 1000000));
  if (o.folds == 1) cfg.fail("gap.folds", "0 (leave one case out) or at least 2 folds");
  o.significance = cfg.number("gap.significance", 1e-6, 0.5);
  o.confidence = cfg.number("gap.confidence", 0.5, 0.9999);
  o.max_realisation_scatter = cfg.number("gap.max_realisation_scatter", 0.0, 1e6);
  o.min_explained_shrink = cfg.number("gap.min_explained_shrink", 0.0, 1.0);
  o.selftest_trials = static_cast<int>(cfg.integer("gap.selftest.trials", 1, 1000));
  o.selftest_noise_fraction = cfg.number("gap.selftest.noise_fraction", 0.0, 0.5);
  o.selftest_min_strength = cfg.number("gap.selftest.min_strength", 0.0, 0.95);

  for (auto& effect : standard_effects()) {
    const std::string section = "gap." + effect->name();
    if (!cfg.boolean(section + ".consider")) continue;
    for (EffectParameter& p : effect->parameters()) {
      const std::string key = section + "." + p.name;
      const std::vector<double> b = cfg.numbers(key, -1e12, 1e12);
      if (b.size() != 2 || !(b[0] < b[1])) cfg.fail(key, "two bounds [lower, upper] with lower < upper");
      p.lower = b[0];
      p.upper = b[1];
    }
    o.effects.push_back(std::shared_ptr<const Effect>(std::move(effect)));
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
  return nn * std::log(std::max(sse, 1e-300) / nn) + 2.0 * kk + 2.0 * kk * (kk + 1.0) / (nn - kk - 1.0);
}

// ---------------------------------------------------------------- regimes in words

std::string Regime::sentence() const {
  const std::string stat = feature.statistic == Statistic::mean   ? "mean "
                           : feature.statistic == Statistic::peak ? "peak "
                                                                  : "fluctuation of ";
  std::string s = stat + signal_words(feature.signal) + (gap_pct < 0.0 ? " too low" : " too high");
  if (!condition_words.empty()) s += " " + condition_words;
  s += std::string(", ") + phase_words(feature.phase);
  if (std::isfinite(ci_pct))
    s += fmt::format(", by {:.1f} ± {:.1f} %", std::abs(gap_pct), ci_pct);
  else
    s += fmt::format(", by {:.1f} % (one case, no interval)", std::abs(gap_pct));
  return s;
}

namespace {

// ---------------------------------------------------------------- comparison of one data set

/// Simulated features of the kind the measurement has.
std::map<FeatureKey, double> features_of(const Signals& s, bool scalar_mode, const GapOptions& o) {
  // Scalars (scalars.csv) are whole-record statistics such as the seed paper's peak torque.
  if (scalar_mode) return whole_record_features(s);
  return time_series_features(s, o.geometry, o.min_phase_samples, false);
}

/// The simulated record restricted to the measured depth range (a simulator may drill deeper).
Signals crop_to_depth(const Signals& s, double min_depth_m, double max_depth_m) {
  Signals out;
  for (std::size_t i = 0; i < s.t_s.size(); ++i) {
    if (s.depth_m[i] < min_depth_m || s.depth_m[i] > max_depth_m) continue;
    out.t_s.push_back(s.t_s[i]);
    out.depth_m.push_back(s.depth_m[i]);
    for (Signal sig : kAllSignals)
      if (!signal_values(s, sig).empty()) signal_values(out, sig).push_back(signal_values(s, sig)[i]);
  }
  return out;
}

/// Before contact the model has no load source but the rig: only the mean is compared there.
/// The peak and the fluctuation of a record in air measure sensor noise and rig vibration,
/// which no candidate effect models and which would otherwise dominate the gap.
bool compared(const FeatureKey& k) { return k.phase != Phase::before_contact || k.statistic == Statistic::mean; }

class GapEvaluator {
 public:
  GapEvaluator(const MeasuredData& data, CaseSimulator& sim, const GapOptions& o)
      : data_(data), sim_(sim), o_(o), scalar_mode_(!data.time_series()) {
    const std::size_t n = data.cases.size();
    measured_.resize(n);
    for (std::size_t c = 0; c < n; ++c) {
      const MeasuredCase& mc = data.cases[c];
      if (scalar_mode_) {
        if (mc.scalars.empty())
          throw InputError(fmt::format("{}: case '{}' has neither a time series nor scalars", data.source.string(),
                                       mc.conditions.name));
        measured_[c] = mc.scalars;
      } else {
        measured_[c] = time_series_features(*mc.signals, o.geometry, o.min_phase_samples, false);
      }
    }
    // Typical magnitude of each signal: RMS over cases of its largest |feature|.
    std::map<Signal, std::pair<double, int>> acc;
    for (const auto& m : measured_) {
      std::map<Signal, double> largest;
      for (const auto& [k, v] : m) largest[k.signal] = std::max(largest[k.signal], std::abs(v));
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
      const auto f = features_of(baseline_[c], scalar_mode_, o_);
      for (const auto& [k, v] : measured_[c])
        if (f.count(k) && compared(k)) keys_[c].push_back(k);
      if (keys_[c].empty())
        throw RunError(fmt::format("case '{}': the simulation and the measurement share no compared quantity "
                                   "(signals, phases)",
                                   data.cases[c].conditions.name));
    }
    if (o.max_realisation_scatter > 0.0) drop_irreproducible();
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

  double scale(std::size_t c, const FeatureKey& k) const {
    const auto it = reference_.find(k.signal);
    const double floor = o_.relative_floor * (it == reference_.end() ? 1.0 : it->second);
    return std::max(std::abs(measured_[c].at(k)), std::max(floor, 1e-300));
  }

  /// Signals of case c with an effect (nullptr: baseline), cropped like the baseline.
  Signals signals(std::size_t c, const Effect* e, std::span<const double> p) {
    if (e == nullptr) return baseline_[c];
    if (e->post_processing()) {
      Signals s = baseline_[c];
      e->apply(data_.cases[c].conditions, p, s);
      return s;
    }
    return prepare(c, simulate_with(sim_, data_.cases[c].conditions, e, p));
  }

  /// Scaled residuals (sim - meas) / scale of case c, one per compared key.
  std::vector<double> case_residuals(std::size_t c, const Effect* e, std::span<const double> p) {
    const auto f = features_of(signals(c, e, p), scalar_mode_, o_);
    std::vector<double> r;
    r.reserve(keys_[c].size());
    for (const FeatureKey& k : keys_[c]) {
      const auto it = f.find(k);
      r.push_back(it == f.end() ? 0.0 : (it->second - measured_[c].at(k)) / scale(c, k));
    }
    return r;
  }

  std::vector<double> residuals(const std::vector<std::size_t>& cs, const Effect* e, std::span<const double> p) {
    std::vector<double> all;
    for (std::size_t c : cs) {
      const auto r = case_residuals(c, e, p);
      all.insert(all.end(), r.begin(), r.end());
    }
    return all;
  }

 private:
  /// A quantity whose value changes more between two random soil realisations of the model than
  /// the allowed scatter is not reproducible by the model: no effect fit can match it, and its
  /// realisation noise would outweigh the effects' signatures. It is left out of the comparison.
  void drop_irreproducible() {
    std::map<FeatureKey, std::pair<double, int>> acc;
    for (std::size_t c = 0; c < data_.cases.size(); ++c) {
      EffectSettings other;
      other.realisation = kScatterRealisation;
      const auto f0 = features_of(baseline_[c], scalar_mode_, o_);
      const auto f1 = features_of(prepare(c, sim_.simulate(data_.cases[c].conditions, other)), scalar_mode_, o_);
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
        throw RunError(fmt::format("case '{}': every compared quantity scatters between soil realisations by more "
                                   "than gap.max_realisation_scatter = {}",
                                   data_.cases[c].conditions.name, o_.max_realisation_scatter));
    }
  }

  /// The realisation the scatter check draws (the self-test's "measured" data use 1, 2, ...).
  static constexpr std::uint64_t kScatterRealisation = 1000003;

  Signals prepare(std::size_t c, Signals s) const {
    const MeasuredCase& mc = data_.cases[c];
    if (!mc.signals) return s;
    const auto [lo, hi] = std::minmax_element(mc.signals->depth_m.begin(), mc.signals->depth_m.end());
    return crop_to_depth(s, *lo, *hi);
  }

  const MeasuredData& data_;
  CaseSimulator& sim_;
  const GapOptions& o_;
  bool scalar_mode_;
  std::vector<std::map<FeatureKey, double>> measured_;
  std::map<Signal, double> reference_;
  std::vector<Signals> baseline_;
  std::vector<std::vector<FeatureKey>> keys_;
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
std::vector<CaseGroup> level_groups(const MeasuredData& data, const std::string& var, const std::string& noun,
                                    const std::string& unit) {
  const std::size_t n = data.cases.size();
  std::vector<double> x(n);
  for (std::size_t c = 0; c < n; ++c)
    x[c] = var == "speed_rpm" ? data.cases[c].conditions.speed_rpm : data.cases[c].conditions.feed_m_s;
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
      g.words = fmt::format("at {} {} ({} {})", rank_word(i, levels.size()), noun, format_value(levels[i]), unit);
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
    g.words = fmt::format("at {} {} ({}-{} {})", rank_word(third, 3), noun, format_value(a), format_value(b), unit);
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
  const double mean = std::accumulate(per_case.begin(), per_case.end(), 0.0) / static_cast<double>(per_case.size());
  const double ci = t_interval_half_width(per_case, confidence);
  return {{"gap_pct", 100.0 * mean},
          {"ci_pct", std::isfinite(ci) ? nlohmann::json(100.0 * ci) : nlohmann::json(nullptr)},
          {"rms_pct", 100.0 * std::sqrt(ss / static_cast<double>(count))},
          {"cases", per_case.size()}};
}

nlohmann::json where_analysis(GapEvaluator& ev, const MeasuredData& data, const GapOptions& o,
                              std::vector<Regime>& regimes) {
  const std::size_t n = ev.cases();
  std::vector<std::vector<double>> r(n);
  for (std::size_t c = 0; c < n; ++c) r[c] = ev.case_residuals(c, nullptr, {});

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
      reg.cases = x.size();
      reg.gap_pct = 100.0 * std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
      reg.ci_pct = 100.0 * t_interval_half_width(x, o.confidence);
      regimes.push_back(reg);
    }
  }
  // Most telling first: significant regimes by the lower end of their interval, |gap| - ci,
  // so that among the many regimes compared (multiple comparisons: about 5 % come out
  // "significant" by chance) a large but poorly determined gap does not lead; then the rest.
  auto lower_end = [](const Regime& r) { return std::abs(r.gap_pct) - (std::isfinite(r.ci_pct) ? r.ci_pct : 0.0); };
  std::stable_sort(regimes.begin(), regimes.end(), [&](const Regime& a, const Regime& b) {
    if (a.significant() != b.significant()) return a.significant();
    if (a.significant()) return lower_end(a) > lower_end(b);
    return std::abs(a.gap_pct) > std::abs(b.gap_pct);
  });

  nlohmann::json out;
  nlohmann::json list = nlohmann::json::array();
  constexpr std::size_t kWhereListed = 20;  // the summary lists the leading regimes; where.csv has all
  for (std::size_t i = 0; i < regimes.size() && i < kWhereListed; ++i) list.push_back(regime_json(regimes[i]));
  out["where"] = list;
  out["where_sentence"] =
      regimes.empty() ? std::string("nothing to compare")
      : regimes.front().significant() ? regimes.front().sentence()
                                      : "no regime differs significantly from the measurement";
  nlohmann::json by_signal, by_phase, by_statistic, by_condition = nlohmann::json::array();
  for (Signal s : kAllSignals) {
    auto m = marginal(r, ev, [&](const FeatureKey& k) { return k.signal == s; }, o.confidence);
    if (!m.is_null()) by_signal[signal_name(s)] = m;
  }
  for (Phase p : {Phase::before_contact, Phase::tip_entry, Phase::flight_engagement, Phase::steady_cutting, Phase::all}) {
    auto m = marginal(r, ev, [&](const FeatureKey& k) { return k.phase == p; }, o.confidence);
    if (!m.is_null()) by_phase[phase_name(p)] = m;
  }
  for (Statistic s : kAllStatistics) {
    auto m = marginal(r, ev, [&](const FeatureKey& k) { return k.statistic == s; }, o.confidence);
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
    by_condition.push_back({{"condition", g.condition},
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
  std::shared_ptr<const Effect> effect;  // null: baseline
  std::vector<double> params;            // fitted on all cases
  double train_sse = 0.0;
  std::size_t train_n = 0;
  std::vector<double> held_sse;          // per case, from the fold that held it out
  std::vector<std::size_t> held_n;
  double p_value = 1.0;
  double aicc_value = 0.0;
  bool significant = false;
  std::size_t k() const { return effect ? effect->parameters().size() : 0; }
  double train_gap_pct() const { return 100.0 * std::sqrt(train_sse / static_cast<double>(train_n)); }
  double held_out_gap_pct() const {
    const double s = std::accumulate(held_sse.begin(), held_sse.end(), 0.0);
    const double n = static_cast<double>(std::accumulate(held_n.begin(), held_n.end(), std::size_t{0}));
    return 100.0 * std::sqrt(s / n);
  }
  std::vector<double> held_mse() const {
    std::vector<double> m(held_sse.size());
    for (std::size_t c = 0; c < m.size(); ++c) m[c] = held_sse[c] / static_cast<double>(held_n[c]);
    return m;
  }
  std::string name() const { return effect ? effect->name() : "baseline"; }
};

std::vector<std::vector<std::size_t>> make_folds(std::size_t n, int folds) {
  const std::size_t k = (folds <= 0 || static_cast<std::size_t>(folds) >= n) ? n : static_cast<std::size_t>(folds);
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
      [&](const std::vector<double>& x) { return ev.residuals(train, &e, x); }, lower_bounds(e), upper_bounds(e),
      start, lso);
}

CandidateResult evaluate_candidate(GapEvaluator& ev, std::shared_ptr<const Effect> effect,
                                   const std::vector<std::vector<std::size_t>>& folds, const GapOptions& o) {
  CandidateResult res;
  res.effect = effect;
  const std::size_t n = ev.cases();
  std::vector<std::size_t> all(n);
  std::iota(all.begin(), all.end(), 0);
  res.held_sse.assign(n, 0.0);
  res.held_n.assign(n, 0);
  if (!effect) {
    const auto r = ev.residuals(all, nullptr, {});
    res.train_sse = sum_sq(r);
    res.train_n = r.size();
    for (std::size_t c = 0; c < n; ++c) {
      const auto rc = ev.case_residuals(c, nullptr, {});
      res.held_sse[c] = sum_sq(rc);
      res.held_n[c] = rc.size();
    }
    return res;
  }
  const BoundedFit full = fit_effect(ev, *effect, all, {}, o.fit);
  res.params = full.x;
  const auto r = ev.residuals(all, effect.get(), full.x);
  res.train_sse = sum_sq(r);
  res.train_n = r.size();
  // Folds start from the full fit (a start only: each fold is fitted on its own training cases).
  LeastSquaresOptions fold_options = o.fit;
  fold_options.grid_points_per_axis = 1;
  fold_options.starts = 1;
  for (const auto& test : folds) {
    std::vector<std::size_t> train;
    for (std::size_t c = 0; c < n; ++c)
      if (std::find(test.begin(), test.end(), c) == test.end()) train.push_back(c);
    const BoundedFit f = fit_effect(ev, *effect, train, full.x, fold_options);
    for (std::size_t c : test) {
      const auto rc = ev.case_residuals(c, effect.get(), f.x);
      res.held_sse[c] = sum_sq(rc);
      res.held_n[c] = rc.size();
    }
  }
  return res;
}

nlohmann::json parameters_json(const CandidateResult& c) {
  nlohmann::json p = nlohmann::json::object();
  if (!c.effect) return p;
  for (std::size_t i = 0; i < c.params.size(); ++i) p[c.effect->parameters()[i].name] = c.params[i];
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

}  // namespace

// ---------------------------------------------------------------- diagnose

nlohmann::json diagnose(const MeasuredData& data, CaseSimulator& sim, const GapOptions& o) {
  if (data.cases.size() < 3)
    throw InputError(fmt::format("{}: {} cases: expected at least 3 (the effects are fitted and scored on held-out "
                                 "cases)",
                                 data.source.string(), data.cases.size()));
  GapEvaluator ev(data, sim, o);
  nlohmann::json out;
  out["cases"] = ev.cases();
  out["data"] = ev.scalar_mode() ? "scalars" : "time_series";
  std::size_t features = 0;
  for (std::size_t c = 0; c < ev.cases(); ++c) features += ev.keys(c).size();
  out["compared_quantities"] = features;
  if (!ev.scatter().empty()) {
    nlohmann::json sc = nlohmann::json::array();
    std::size_t dropped = 0;
    for (const auto& [k, v] : ev.scatter()) {
      sc.push_back({{"quantity", feature_name(k)}, {"scatter_pct", 100.0 * v.first}, {"compared", v.second}});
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
    table.columns = {"condition", "signal", "phase", "statistic", "gap_pct", "ci_pct", "cases", "significant"};
    for (const Regime& g : regimes)
      table.rows.push_back({g.condition, signal_name(g.feature.signal), phase_name(g.feature.phase),
                            statistic_name(g.feature.statistic), fmt::format("{:.6g}", g.gap_pct),
                            std::isfinite(g.ci_pct) ? fmt::format("{:.6g}", g.ci_pct) : "", std::to_string(g.cases),
                            g.significant() ? "1" : "0"});
    io::write_csv(o.report_dir / "where.csv", table);
  }

  // Which.
  const auto folds = make_folds(ev.cases(), o.folds);
  const CandidateResult baseline = evaluate_candidate(ev, nullptr, folds, o);
  std::vector<CandidateResult> cands;
  for (const auto& e : o.effects) {
    spdlog::info("gap: fitting effect '{}' ({} parameters, {} folds)", e->name(), e->parameters().size(), folds.size());
    cands.push_back(evaluate_candidate(ev, e, folds, o));
  }
  const std::vector<double> base_mse = baseline.held_mse();
  const double base_aicc = aicc(baseline.train_sse, baseline.train_n, 0);
  for (CandidateResult& c : cands) {
    const std::vector<double> mse = c.held_mse();
    std::vector<double> d(mse.size());
    for (std::size_t i = 0; i < d.size(); ++i) d[i] = base_mse[i] - mse[i];
    c.p_value = one_sided_p_greater(d);
    c.aicc_value = aicc(c.train_sse, c.train_n, c.k());
    c.significant = c.p_value < o.significance && c.held_out_gap_pct() < baseline.held_out_gap_pct();
  }
  std::sort(cands.begin(), cands.end(),
            [](const CandidateResult& a, const CandidateResult& b) { return a.held_out_gap_pct() < b.held_out_gap_pct(); });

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
      const double mean = std::accumulate(diff.begin(), diff.end(), 0.0) / static_cast<double>(diff.size());
      double ss = 0.0;
      for (double v : diff) ss += (v - mean) * (v - mean);
      const double se = std::sqrt(ss / static_cast<double>(diff.size() - 1) / static_cast<double>(diff.size()));
      if (mean <= se) chosen = &c;
    }
  }

  nlohmann::json ranking = nlohmann::json::object();
  nlohmann::json cand_list = nlohmann::json::array();
  for (const CandidateResult& c : cands) {
    ranking[c.name()] = c.held_out_gap_pct();
    cand_list.push_back({{"effect", c.name()},
                         {"meaning", c.effect->meaning()},
                         {"parameters", parameters_json(c)},
                         {"parameter_count", c.k()},
                         {"at_bounds", parameters_at_bounds(c)},
                         {"gap_pct", c.train_gap_pct()},
                         {"held_out_gap_pct", c.held_out_gap_pct()},
                         {"p_value", c.p_value},
                         {"significant", c.significant},
                         {"aicc", c.aicc_value},
                         {"delta_aicc", c.aicc_value - base_aicc}});
  }
  out["ranking"] = ranking;
  out["ranking_order"] = nlohmann::json::array();
  for (const CandidateResult& c : cands) out["ranking_order"].push_back(c.name());
  out["candidates"] = cand_list;
  out["baseline"] = {{"gap_pct", baseline.train_gap_pct()},
                     {"held_out_gap_pct", baseline.held_out_gap_pct()},
                     {"aicc", base_aicc}};
  out["folds"] = folds.size();

  // How far.
  out["gap_before_pct"] = baseline.train_gap_pct();
  out["held_out_gap_before_pct"] = baseline.held_out_gap_pct();
  const double before = baseline.held_out_gap_pct();
  if (chosen != nullptr) {
    // Significant is not enough: a candidate that beats the model on every held-out case but
    // closes only a sliver of the gap (the seed paper's Table 11 against our soil: 100.0 % ->
    // 99.9 %) does not explain it. It is still named as the best candidate.
    const double after = chosen->held_out_gap_pct();
    const double shrink = before > 0.0 ? (before - after) / before : 0.0;
    const bool enough = shrink >= o.min_explained_shrink;
    const auto bounds = parameters_at_bounds(*chosen);
    out["effect"] = chosen->name();
    out["explained"] = enough;
    out["held_out_shrink_pct"] = 100.0 * shrink;
    out["fitted"] = parameters_json(*chosen);
    out["fitted_at_bounds"] = bounds;
    out["gap_after_pct"] = chosen->train_gap_pct();
    out["held_out_gap_after_pct"] = after;
    const std::string at_bounds =
        bounds.empty() ? std::string()
                       : fmt::format("; fitted at the bound of {} (the data want more of it than its range allows)",
                                     fmt::join(bounds, ", "));
    if (enough)
      out["conclusion"] = fmt::format(
          "{} explains the gap best: held-out gap {:.1f} % -> {:.1f} % (p = {:.2g}, {} parameter{}){}",
          chosen->name(), before, after, chosen->p_value, chosen->k(), chosen->k() == 1 ? "" : "s", at_bounds);
    else
      out["conclusion"] = fmt::format(
          "no candidate explains the gap: the best, {}, beats the model significantly (p = {:.2g}) but closes only "
          "{:.1f} % of the held-out gap ({:.1f} % -> {:.1f} %; gap.min_explained_shrink = {:g} %){}",
          chosen->name(), chosen->p_value, 100.0 * shrink, before, after, 100.0 * o.min_explained_shrink, at_bounds);
  } else {
    out["effect"] = "none";
    out["explained"] = false;
    out["held_out_shrink_pct"] = 0.0;
    out["fitted"] = nlohmann::json::object();
    out["fitted_at_bounds"] = nlohmann::json::array();
    out["gap_after_pct"] = baseline.train_gap_pct();
    out["held_out_gap_after_pct"] = before;
    out["conclusion"] = "no candidate explains the gap: none beats the baseline significantly on held-out cases";
  }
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

nlohmann::json selftest(CaseSimulator& sim, int n_cases, std::uint64_t seed, const GapOptions& options) {
  if (n_cases < 3) throw InputError(fmt::format("gap selftest: --cases = {}: expected at least 3", n_cases));
  if (options.effects.empty()) throw InputError("gap selftest: no candidate effect: expected gap.<effect>.consider = true for at least one");
  std::mt19937_64 rng(seed);
  std::vector<std::size_t> order(options.effects.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  const std::vector<CaseConditions> conds = selftest_conditions(n_cases, seed);

  GapOptions blind = options;
  blind.report_dir.clear();
  nlohmann::json trials = nlohmann::json::array();
  int identified = 0;
  double shrink_sum = 0.0, train_shrink_sum = 0.0;
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int t = 0; t < options.selftest_trials; ++t) {
    const Effect& hidden = *options.effects[order[static_cast<std::size_t>(t) % order.size()]];
    std::vector<double> params;
    nlohmann::json pj = nlohmann::json::object();
    for (const auto& p : hidden.parameters()) {
      const double cut = options.selftest_min_strength * (p.upper - p.lower);
      std::uniform_real_distribution<double> u(p.larger_is_stronger ? p.lower + cut : p.lower,
                                               p.larger_is_stronger ? p.upper : p.upper - cut);
      params.push_back(u(rng));
      pj[p.name] = params.back();
    }
    MeasuredData data;
    data.source = fmt::format("selftest trial {}", t + 1);
    for (const CaseConditions& c : conds) {
      // Another soil realisation than the diagnosis simulates with, as in a real test.
      Signals s = simulate_with(sim, c, &hidden, params, 1 + static_cast<std::uint64_t>(t));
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
    const bool ok = d["effect"] == hidden.name();
    identified += ok ? 1 : 0;
    const double before = d["held_out_gap_before_pct"], after = d["held_out_gap_after_pct"];
    const double shrink = before > 0.0 ? 100.0 * (before - after) / before : 0.0;
    shrink_sum += shrink;
    const double train_before = d["gap_before_pct"], train_after = d["gap_after_pct"];
    const double train_shrink = train_before > 0.0 ? 100.0 * (train_before - train_after) / train_before : 0.0;
    train_shrink_sum += train_shrink;
    spdlog::info("gap selftest trial {}: hidden {} found {} (held-out gap {:.1f} % -> {:.1f} %)", t + 1, hidden.name(),
                 d["effect"].get<std::string>(), before, after);
    trials.push_back({{"hidden", hidden.name()},
                      {"parameters", pj},
                      {"found", d["effect"]},
                      {"fitted", d["fitted"]},
                      {"identified", ok},
                      {"ranking_order", d["ranking_order"]},
                      {"held_out_gap_before_pct", before},
                      {"held_out_gap_after_pct", after},
                      {"shrink_pct", shrink},
                      {"gap_before_pct", train_before},
                      {"gap_after_pct", train_after},
                      {"train_shrink_pct", train_shrink},
                      {"where_sentence", d["where_sentence"]}});
  }
  nlohmann::json out;
  out["cases"] = n_cases;
  out["trials"] = options.selftest_trials;
  out["identified"] = identified;
  out["identification_rate"] = static_cast<double>(identified) / options.selftest_trials;
  out["mean_shrink_pct"] = shrink_sum / options.selftest_trials;
  out["mean_train_shrink_pct"] = train_shrink_sum / options.selftest_trials;
  out["seed"] = seed;
  out["trial_results"] = trials;
  return out;
}

}  // namespace auger::gap
