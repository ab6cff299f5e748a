#include "gap/signals.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace auger::gap {

const char* signal_name(Signal s) {
  switch (s) {
    case Signal::torque:
      return "torque";
    case Signal::fx:
      return "fx";
    case Signal::fy:
      return "fy";
    case Signal::fz:
      return "fz";
  }
  return "?";
}

const char* signal_words(Signal s) {
  switch (s) {
    case Signal::torque:
      return "torque";
    case Signal::fx:
      return "horizontal resistance Fx";
    case Signal::fy:
      return "vertical resistance Fy";
    case Signal::fz:
      return "lateral resistance Fz";
  }
  return "?";
}

const char* signal_column(Signal s) {
  switch (s) {
    case Signal::torque:
      return "torque_nm";
    case Signal::fx:
      return "fx_n";
    case Signal::fy:
      return "fy_n";
    case Signal::fz:
      return "fz_n";
  }
  return "?";
}

std::vector<double>& signal_values(Signals& s, Signal which) {
  switch (which) {
    case Signal::torque:
      return s.torque_nm;
    case Signal::fx:
      return s.fx_n;
    case Signal::fy:
      return s.fy_n;
    case Signal::fz:
      return s.fz_n;
  }
  return s.torque_nm;
}

const std::vector<double>& signal_values(const Signals& s, Signal which) {
  return signal_values(const_cast<Signals&>(s), which);
}

const char* phase_name(Phase p) {
  switch (p) {
    case Phase::before_contact:
      return "before_contact";
    case Phase::tip_entry:
      return "tip_entry";
    case Phase::flight_engagement:
      return "flight_engagement";
    case Phase::steady_cutting:
      return "steady_cutting";
    case Phase::all:
      return "all";
  }
  return "?";
}

const char* phase_words(Phase p) {
  switch (p) {
    case Phase::before_contact:
      return "before contact";
    case Phase::tip_entry:
      return "in tip entry";
    case Phase::flight_engagement:
      return "in flight engagement";
    case Phase::steady_cutting:
      return "in steady cutting";
    case Phase::all:
      return "over the whole run";
  }
  return "?";
}

const char* statistic_name(Statistic s) {
  switch (s) {
    case Statistic::mean:
      return "mean";
    case Statistic::peak:
      return "peak";
    case Statistic::fluctuation:
      return "fluctuation";
    case Statistic::profile:
      return "profile";
    case Statistic::slope:
      return "slope";
    case Statistic::spike_rate:
      return "spike_rate";
    case Statistic::spike_height:
      return "spike_height";
    case Statistic::lag:
      return "lag";
  }
  return "?";
}

std::string feature_name(const FeatureKey& k) {
  if (k.statistic == Statistic::profile || k.statistic == Statistic::slope)
    return fmt::format("{}.{}.{:g}-{:g}mm", signal_name(k.signal), statistic_name(k.statistic),
                       k.depth_lo_um / 1000.0, k.depth_hi_um / 1000.0);
  if (k.statistic == Statistic::spike_rate || k.statistic == Statistic::spike_height ||
      k.statistic == Statistic::lag)
    return fmt::format("{}.{}", signal_name(k.signal), statistic_name(k.statistic));
  return fmt::format("{}.{}.{}", signal_name(k.signal), phase_name(k.phase),
                     statistic_name(k.statistic));
}

Phase phase_at(double depth_m, const PhaseGeometry& g) {
  if (depth_m < 0.0) return Phase::before_contact;
  if (depth_m < g.tip_length_m) return Phase::tip_entry;
  if (depth_m < g.steady_depth_m()) return Phase::flight_engagement;
  return Phase::steady_cutting;
}

std::vector<Phase> classify_phases(const Signals& s, const PhaseGeometry& g) {
  std::vector<Phase> phases(s.depth_m.size());
  std::transform(s.depth_m.begin(), s.depth_m.end(), phases.begin(),
                 [&](double d) { return phase_at(d, g); });
  return phases;
}

namespace {

struct Moments {
  std::size_t n = 0;
  double sum = 0.0, sum_sq = 0.0, peak = -INFINITY;
  void add(double x) {
    ++n;
    sum += x;
    sum_sq += x * x;
    peak = std::max(peak, x);
  }
  double mean() const { return sum / static_cast<double>(n); }
  /// Sample standard deviation (n - 1 in the denominator).
  double std_dev() const {
    if (n < 2) return 0.0;
    const double m = mean();
    const double var = (sum_sq - static_cast<double>(n) * m * m) / static_cast<double>(n - 1);
    return std::sqrt(std::max(var, 0.0));
  }
};

}  // namespace

std::map<FeatureKey, double> time_series_features(const Signals& s, const PhaseGeometry& g,
                                                  std::size_t min_samples, bool whole_record_peak) {
  std::map<FeatureKey, double> out;
  const std::vector<Phase> phases = classify_phases(s, g);
  for (Signal sig : kAllSignals) {
    const std::vector<double>& v = signal_values(s, sig);
    if (v.empty() || v.size() != phases.size()) continue;
    std::array<Moments, 4> by_phase{};
    Moments whole;
    for (std::size_t i = 0; i < v.size(); ++i) {
      by_phase[static_cast<std::size_t>(phases[i])].add(v[i]);
      whole.add(v[i]);
    }
    for (Phase p : kDrillingPhases) {
      const Moments& m = by_phase[static_cast<std::size_t>(p)];
      if (m.n < std::max<std::size_t>(min_samples, 2)) continue;
      out[{sig, p, Statistic::mean}] = m.mean();
      out[{sig, p, Statistic::peak}] = m.peak;
      out[{sig, p, Statistic::fluctuation}] = m.std_dev();
    }
    if (whole_record_peak && whole.n > 0) out[{sig, Phase::all, Statistic::peak}] = whole.peak;
  }
  return out;
}

std::map<FeatureKey, double> whole_record_features(const Signals& s) {
  std::map<FeatureKey, double> out;
  for (Signal sig : kAllSignals) {
    const std::vector<double>& v = signal_values(s, sig);
    if (v.empty()) continue;
    Moments m;
    for (double x : v) m.add(x);
    out[{sig, Phase::all, Statistic::mean}] = m.mean();
    out[{sig, Phase::all, Statistic::peak}] = m.peak;
    out[{sig, Phase::all, Statistic::fluctuation}] = m.std_dev();
  }
  return out;
}

std::optional<FeatureKey> feature_of_scalar_column(const std::string& column) {
  static const std::array<std::pair<const char*, Statistic>, 3> prefixes = {
      {{"max_", Statistic::peak}, {"mean_", Statistic::mean}, {"std_", Statistic::fluctuation}}};
  for (const auto& [prefix, stat] : prefixes) {
    const std::string p = prefix;
    if (column.rfind(p, 0) != 0) continue;
    const std::string rest = column.substr(p.size());
    for (Signal sig : kAllSignals)
      if (rest == signal_column(sig)) return FeatureKey{sig, Phase::all, stat};
  }
  return std::nullopt;
}

std::string scalar_column_of(const FeatureKey& k) {
  const char* prefix = k.statistic == Statistic::peak   ? "max_"
                       : k.statistic == Statistic::mean ? "mean_"
                                                        : "std_";
  return std::string(prefix) + signal_column(k.signal);
}

void validate_signals(const Signals& s, const std::string& origin) {
  if (s.t_s.size() < 2)
    throw InputError(
        fmt::format("{}: column 't_s' has {} rows: expected a time series of at least 2 samples",
                    origin, s.t_s.size()));
  if (s.depth_m.size() != s.t_s.size())
    throw InputError(
        fmt::format("{}: column 'depth_m' has {} rows: expected one per time sample ({})", origin,
                    s.depth_m.size(), s.t_s.size()));
  for (std::size_t i = 1; i < s.t_s.size(); ++i)
    if (!(s.t_s[i] > s.t_s[i - 1]))
      throw InputError(
          fmt::format("{}: column 't_s' = {} after {} (row {}): expected increasing time", origin,
                      s.t_s[i], s.t_s[i - 1], i + 1));
  bool any = false;
  for (Signal sig : kAllSignals) {
    const auto& v = signal_values(s, sig);
    if (v.empty()) continue;
    any = true;
    if (v.size() != s.t_s.size())
      throw InputError(fmt::format("{}: column '{}' has {} rows: expected {}", origin,
                                   signal_column(sig), v.size(), s.t_s.size()));
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]))
        throw InputError(fmt::format("{}: column '{}' = {} (row {}): expected a finite number",
                                     origin, signal_column(sig), v[i], i + 1));
  }
  if (!any)
    throw InputError(fmt::format(
        "{}: no signal column: expected at least one of torque_nm, fx_n, fy_n, fz_n", origin));
}

}  // namespace auger::gap
