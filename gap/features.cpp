// Signal features of drilling records (see features.hpp).
#include "gap/features.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "gap/effects.hpp"

namespace auger::gap {

namespace {

int to_um(double m) { return static_cast<int>(std::lround(m * 1e6)); }

double median_step(const std::vector<double>& t) {
  if (t.size() < 2) return 0.0;
  std::vector<double> d(t.size() - 1);
  for (std::size_t i = 0; i + 1 < t.size(); ++i) d[i] = t[i + 1] - t[i];
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

/// Indices of the contact samples (depth >= 0).
std::vector<std::size_t> contact_samples(const Signals& s) {
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < s.depth_m.size(); ++i)
    if (s.depth_m[i] >= 0.0) idx.push_back(i);
  return idx;
}

/// Over the contact samples: their times, depths and x - trend (the moving median).
struct Detrended {
  std::vector<double> t, depth, residual;
};

Detrended detrended_contact(const Signals& s, Signal which, double window_s) {
  Detrended d;
  const std::vector<double>& v = signal_values(s, which);
  std::vector<double> x;
  for (std::size_t i : contact_samples(s)) {
    d.t.push_back(s.t_s[i]);
    d.depth.push_back(s.depth_m[i]);
    x.push_back(v[i]);
  }
  const std::vector<double> trend = moving_median(d.t, x, window_s);
  d.residual.resize(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) d.residual[k] = x[k] - trend[k];
  return d;
}

/// Time at which the record's depth crosses 0 (linear; extrapolated from the first two samples
/// when the record starts in the soil).
double contact_time(const Signals& s) {
  const auto& d = s.depth_m;
  const auto& t = s.t_s;
  for (std::size_t i = 1; i < d.size(); ++i)
    if (d[i] >= 0.0 && d[i - 1] < 0.0)
      return t[i - 1] + (0.0 - d[i - 1]) / (d[i] - d[i - 1]) * (t[i] - t[i - 1]);
  if (d.size() >= 2 && d[1] != d[0]) return t[0] - d[0] * (t[1] - t[0]) / (d[1] - d[0]);
  return t.empty() ? 0.0 : t[0];
}

double pearson(const double* a, const double* b, std::size_t n) {
  double ma = 0.0, mb = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= static_cast<double>(n);
  mb /= static_cast<double>(n);
  double sab = 0.0, saa = 0.0, sbb = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return saa > 0.0 && sbb > 0.0 ? sab / std::sqrt(saa * sbb) : 0.0;
}

}  // namespace

std::vector<double> moving_median(const std::vector<double>& t_s, const std::vector<double>& x,
                                  double window_s, bool symmetric) {
  std::vector<double> out(x.size());
  std::vector<double> buf;
  std::size_t lo = 0, hi = 0;  // window [lo, hi)
  const double half = 0.5 * window_s;
  if (x.empty()) return out;
  for (std::size_t i = 0; i < x.size(); ++i) {
    // Symmetric about t_i: near the ends the window shrinks to the room on the shorter side, so
    // a ramp's trend is the ramp itself there too (a one-sided median would lag it).
    const double h = symmetric ? std::min({half, t_s[i] - t_s.front(), t_s.back() - t_s[i]}) : half;
    while (lo < i && t_s[lo] < t_s[i] - h - 1e-12) ++lo;
    while (lo > 0 && t_s[lo - 1] >= t_s[i] - h - 1e-12) --lo;
    if (hi < i + 1) hi = i + 1;
    while (hi < x.size() && t_s[hi] <= t_s[i] + h + 1e-12) ++hi;
    while (hi > i + 1 && t_s[hi - 1] > t_s[i] + h + 1e-12) --hi;
    buf.assign(x.begin() + static_cast<std::ptrdiff_t>(lo),
               x.begin() + static_cast<std::ptrdiff_t>(hi));
    const auto mid = buf.begin() + static_cast<std::ptrdiff_t>(buf.size() / 2);
    std::nth_element(buf.begin(), mid, buf.end());
    out[i] = *mid;
  }
  return out;
}

SpikeScale spike_scale(const Signals& s, Signal which, double window_s, double robust_sds) {
  SpikeScale sc;
  if (signal_values(s, which).empty() || !(robust_sds > 0.0)) return sc;
  const Detrended d = detrended_contact(s, which, window_s);
  if (d.t.size() < 5) return sc;
  std::vector<double> a(d.residual.size());
  for (std::size_t k = 0; k < a.size(); ++k) a[k] = std::abs(d.residual[k]);
  // The local noise level: truncated (not shrunk) near the ends, where a symmetric window
  // would hold a single sample; at least 1 % of the record's largest load.
  const std::vector<double> mad = moving_median(d.t, a, kSpikeScaleWindows * window_s, false);
  double largest = 0.0;
  for (double x : signal_values(s, which)) largest = std::max(largest, std::abs(x));
  const double floor = std::max(kSpikeFloor * largest, 1e-300);
  // Sorted by depth (a measured depth may jitter), the threshold as a function of depth.
  std::vector<std::size_t> order(d.depth.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t i, std::size_t j) { return d.depth[i] < d.depth[j]; });
  for (std::size_t k : order) {
    if (!sc.depth_m.empty() && d.depth[k] <= sc.depth_m.back()) continue;
    sc.depth_m.push_back(d.depth[k]);
    sc.threshold.push_back(std::max(robust_sds * 1.4826 * mad[k], floor));
  }
  return sc;
}

double SpikeScale::median() const {
  if (threshold.empty()) return 0.0;
  std::vector<double> v = threshold;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

Spikes find_spikes(const Signals& s, Signal which, double window_s, const SpikeScale& scale) {
  Spikes out;
  if (signal_values(s, which).empty() || scale.empty()) return out;
  const Detrended dt = detrended_contact(s, which, window_s);
  if (dt.t.size() < 2) return out;
  const std::vector<double> thr = resample(scale.depth_m, scale.threshold, dt.depth);
  const auto [dmin, dmax] = std::minmax_element(dt.depth.begin(), dt.depth.end());
  out.drilled_m = std::max(*dmax - *dmin, 1e-9);
  std::vector<double> heights;
  bool in_spike = false;
  double h = 0.0;
  for (std::size_t k = 0; k < dt.residual.size(); ++k) {
    const double v = dt.residual[k];
    if (!in_spike && v > thr[k]) {
      in_spike = true;
      h = v;
    } else if (in_spike) {
      h = std::max(h, v);
      if (v < 0.5 * thr[k]) {
        heights.push_back(h);
        in_spike = false;
      }
    }
  }
  if (in_spike) heights.push_back(h);
  out.count = heights.size();
  out.rate_per_m = static_cast<double>(out.count) / out.drilled_m;
  if (!heights.empty()) {
    out.mean_height =
        std::accumulate(heights.begin(), heights.end(), 0.0) / static_cast<double>(heights.size());
    std::sort(heights.begin(), heights.end());
    out.p90_height = heights[std::min(
        heights.size() - 1, static_cast<std::size_t>(0.9 * static_cast<double>(heights.size())))];
  }
  return out;
}

double record_lag_s(const Signals& early, const Signals& late, Signal which, double max_lag_s) {
  const auto& xa = signal_values(early, which);
  const auto& xb = signal_values(late, which);
  if (xa.size() < 4 || xb.size() < 4 || !(max_lag_s > 0.0)) return NAN;
  const double t0a = contact_time(early), t0b = contact_time(late);
  const double lo = std::max(early.t_s.front() - t0a, late.t_s.front() - t0b);
  const double hi = std::min(early.t_s.back() - t0a, late.t_s.back() - t0b);
  if (hi - lo < 4.0 * max_lag_s) return NAN;
  const double h = std::max({median_step(early.t_s), median_step(late.t_s), 0.005});
  const std::size_t n = static_cast<std::size_t>(std::floor((hi - lo) / h)) + 1;
  std::vector<double> ta(n), tb(n);
  for (std::size_t k = 0; k < n; ++k) {
    ta[k] = lo + static_cast<double>(k) * h + t0a;
    tb[k] = lo + static_cast<double>(k) * h + t0b;
  }
  const std::vector<double> a = resample(early.t_s, xa, ta), b = resample(late.t_s, xb, tb);
  const int m_max = static_cast<int>(std::ceil(max_lag_s / h));
  std::vector<double> c(static_cast<std::size_t>(2 * m_max + 1));
  for (int m = -m_max; m <= m_max; ++m) {
    // corr(a[k], b[k + m]) over the overlap.
    const std::size_t shift = static_cast<std::size_t>(std::abs(m));
    const std::size_t len = n - shift;
    c[static_cast<std::size_t>(m + m_max)] = m >= 0 ? pearson(a.data(), b.data() + shift, len)
                                                    : pearson(a.data() + shift, b.data(), len);
  }
  const std::size_t best =
      static_cast<std::size_t>(std::max_element(c.begin(), c.end()) - c.begin());
  double frac = 0.0;
  if (best > 0 && best + 1 < c.size()) {
    const double cm = c[best - 1], c0 = c[best], cp = c[best + 1];
    const double den = cm - 2.0 * c0 + cp;
    if (den < 0.0) frac = std::clamp(0.5 * (cm - cp) / den, -0.5, 0.5);
  }
  return (static_cast<double>(best) - m_max + frac) * h;
}

std::map<FeatureKey, double> record_features(const Signals& s, const FeatureOptions& o,
                                             const std::map<Signal, SpikeScale>& spike_scales) {
  std::map<FeatureKey, double> out;
  if (o.phase_statistics) {
    for (const auto& [k, v] : time_series_features(s, o.geometry, o.min_phase_samples, false))
      if (k.phase != Phase::before_contact) out[k] = v;
  }
  const double bin = o.profile_bin_m, band = o.slope_band_m;
  for (Signal sig : kAllSignals) {
    const std::vector<double>& v = signal_values(s, sig);
    if (v.empty() || v.size() != s.depth_m.size()) continue;
    // Level before contact.
    double air_sum = 0.0;
    std::size_t air_n = 0;
    // Profile bins and slope bands: sums per index (depth >= 0 only).
    double dmax = 0.0;
    for (double d : s.depth_m) dmax = std::max(dmax, d);
    const std::size_t n_bins = bin > 0.0 ? static_cast<std::size_t>(std::floor(dmax / bin)) + 2 : 0;
    std::vector<std::pair<double, std::size_t>> bins(n_bins, {0.0, 0});
    struct Fit {
      double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, dmin = INFINITY, dmax = -INFINITY;
    };
    std::map<long, Fit> bands;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const double d = s.depth_m[i];
      if (d < 0.0) {
        air_sum += v[i];
        ++air_n;
        continue;
      }
      if (bin > 0.0) {
        // Every bin whose averaging window [centre - w/2, centre + w/2) holds d.
        const double w = std::max(o.profile_window_m, bin);
        const long first = static_cast<long>(std::floor((d - 0.5 * w + 0.5 * bin) / bin + 1e-9));
        const long last = static_cast<long>(std::floor((d + 0.5 * w - 0.5 * bin) / bin - 1e-9));
        for (long k = std::max(first, 0L); k <= last && k < static_cast<long>(n_bins); ++k) {
          auto& b = bins[static_cast<std::size_t>(k)];
          b.first += v[i];
          b.second += 1;
        }
      }
      if (band > 0.0) {
        Fit& f = bands[static_cast<long>(std::floor(d / band))];
        f.n += 1;
        f.sx += d;
        f.sy += v[i];
        f.sxx += d * d;
        f.sxy += d * v[i];
        f.dmin = std::min(f.dmin, d);
        f.dmax = std::max(f.dmax, d);
      }
    }
    if (air_n >= 3)
      out[{sig, Phase::before_contact, Statistic::mean}] = air_sum / static_cast<double>(air_n);
    for (std::size_t i = 0; i < n_bins; ++i) {
      const auto& b = bins[i];
      if (b.second < o.min_bin_samples) continue;
      const double lo = static_cast<double>(i) * bin, hi = lo + bin;
      out[{sig, phase_at(0.5 * (lo + hi), o.geometry), Statistic::profile, to_um(lo), to_um(hi)}] =
          b.first / static_cast<double>(b.second);
    }
    for (const auto& [i, f] : bands) {
      // A band is fitted when it has enough samples spread over at least half its width.
      if (f.n < static_cast<double>(std::max<std::size_t>(o.min_bin_samples, 4)) ||
          f.dmax - f.dmin < 0.5 * band)
        continue;
      const double den = f.n * f.sxx - f.sx * f.sx;
      if (!(den > 0.0)) continue;
      const double slope = (f.n * f.sxy - f.sx * f.sy) / den;
      const double lo = static_cast<double>(i) * band, hi = lo + band;
      out[{sig, phase_at(0.5 * (lo + hi), o.geometry), Statistic::slope, to_um(lo), to_um(hi)}] =
          slope * band;
    }
    const auto thr = spike_scales.find(sig);
    if (thr != spike_scales.end() && !thr->second.empty()) {
      const Spikes sp = find_spikes(s, sig, o.spike_window_s, thr->second);
      out[{sig, Phase::all, Statistic::spike_rate}] = sp.rate_per_m;
      out[{sig, Phase::all, Statistic::spike_height}] = sp.mean_height;
    }
  }
  return out;
}

const char* feature_kind(const FeatureKey& k) {
  switch (k.statistic) {
    case Statistic::mean:
      return k.phase == Phase::before_contact ? "level" : "phase";
    case Statistic::peak:
    case Statistic::fluctuation:
      return "phase";
    case Statistic::profile:
      return "profile";
    case Statistic::slope:
      return "slope";
    case Statistic::spike_rate:
    case Statistic::spike_height:
      return "spikes";
    case Statistic::lag:
      return "lag";
  }
  return "phase";
}

}  // namespace auger::gap
