#pragma once
// Features of drilling records that read the signals, not only per-phase statistics:
//
//  - profile: each load on a common depth grid (gap.profile_bin_m, 5 mm), each point the mean
//    over profile_window_m about the bin centre (one revolution's feed in the diagnosis):
//    where in depth the model is too high or too low ("torque too high below 40 mm");
//  - slope: the change of each load across depth bands (gap.slope_band_m), from a least-squares
//    line in the band: a layer top is a change of slope, a depth trend of the model's error a
//    slope that is off in every band;
//  - level before contact: the mean load while the auger turns in air, the rig's own torque
//    (drivetrain losses); the model has none;
//  - spikes: peaks of a load above its local trend (a centred moving median over
//    gap.spike_window_s) higher than gap.spike_threshold robust standard deviations of the
//    MEASURED record's residual about that trend, taken locally (the moving median of |x - trend|
//    over 5 windows, as a function of depth: loads fluctuate more where they are larger) and
//    used for the model's records too, so both are counted alike: their rate per metre drilled
//    and their mean height above the trend. Stones give isolated spikes, not only a higher mean;
//  - lag: the time by which the measured load lags the simulated one, from the cross-correlation
//    of the two records on a common time axis that starts at soil contact (depth 0), with a
//    parabolic refinement of the peak below one step (sensor delay and filtering);
//  - the phase statistics of signals.hpp (mean, peak, fluctuation per drilling phase) where they
//    help: the fluctuation sees a wider size distribution, the peak sees sensor filtering.
#include <map>
#include <vector>

#include "gap/signals.hpp"

namespace auger::gap {

struct FeatureOptions {
  PhaseGeometry geometry;
  std::size_t min_phase_samples = 20;  // gap.min_phase_samples
  double profile_bin_m = 0.005;        // gap.profile_bin_m
  /// Depth over which each profile point is averaged, centred on its bin (<= the bin: the bin);
  /// the diagnosis sets one revolution's feed, at most 4 bins, so the flight cycle averages out.
  double profile_window_m = 0.0;
  std::size_t min_bin_samples = 2;  // a depth bin or band needs this many samples
  double slope_band_m = 0.02;       // gap.slope_band_m
  double spike_window_s = 0.2;      // gap.spike_window_s
  double spike_threshold = 4.0;     // gap.spike_threshold (robust standard deviations)
  double max_lag_s = 0.15;          // gap.max_lag_s
  bool phase_statistics = true;     // mean / peak / fluctuation per phase
};

/// Spikes of one load: excursions of x - trend above the threshold at their depth, each ended
/// by a return below half of it (one spike per stone, not one per noise wiggle on it); the
/// height of a spike is the largest x - trend in it.
struct Spikes {
  std::size_t count = 0;
  double drilled_m = 0.0;    // depth range of the contact samples
  double rate_per_m = 0.0;   // count / drilled_m
  double mean_height = 0.0;  // mean height above the trend (0 without spikes)
  double p90_height = 0.0;   // 90th percentile of the heights
};

/// The spike threshold of one signal as a function of depth, fixed by a (measured) record.
struct SpikeScale {
  std::vector<double> depth_m, threshold;  // increasing depths
  bool empty() const { return depth_m.empty(); }
  double median() const;
};

/// Windows of the moving median of |x - trend| that sets the local noise level, and the least
/// threshold as a share of the record's largest |load|.
inline constexpr double kSpikeScaleWindows = 5.0;
inline constexpr double kSpikeFloor = 0.01;

/// Centred moving median of x over a window of `window_s` (by time), the local trend; near the
/// ends the window shrinks so that it stays symmetric (a ramp's trend is the ramp), or with
/// symmetric = false is truncated there.
std::vector<double> moving_median(const std::vector<double>& t_s, const std::vector<double>& x,
                                  double window_s, bool symmetric = true);
/// robust_sds x 1.4826 x the local median absolute deviation of x - trend over the contact
/// samples (depth >= 0), by depth. Empty without the signal or with robust_sds = 0.
SpikeScale spike_scale(const Signals& s, Signal which, double window_s, double robust_sds);
/// Spikes of one signal over the contact samples at the thresholds of `scale`.
Spikes find_spikes(const Signals& s, Signal which, double window_s, const SpikeScale& scale);

/// Time by which `late` lags `early` (s; negative when it leads), each record on its own time
/// axis shifted so that t = 0 at its first contact sample (depth crosses 0), over the contact
/// part both cover, searched within +-max_lag_s on a step max(the coarser sampling, 5 ms):
/// argmax of the normalised cross-correlation of the mean-free records, refined by a parabola
/// through the peak and its neighbours. NaN when the records share less than 4 max_lag_s.
double record_lag_s(const Signals& early, const Signals& late, Signal which, double max_lag_s);

/// Features of one record (all but the lag, which compares two): profile, slope, the level
/// before contact, spikes at the given scales (signals without one get none), and
/// with o.phase_statistics the per-phase mean, peak and fluctuation (signals.hpp).
std::map<FeatureKey, double> record_features(const Signals& s, const FeatureOptions& o,
                                             const std::map<Signal, SpikeScale>& spike_scales);

/// The kind of a feature for the weighting of the comparison (every kind weighs the same in a
/// case, however many quantities it has): "level", "phase", "profile", "slope", "spikes", "lag".
const char* feature_kind(const FeatureKey& k);

}  // namespace auger::gap
