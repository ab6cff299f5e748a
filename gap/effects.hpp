#pragma once
// Candidate effects that may explain a sim-to-real gap, and the abstract simulator they act on.
//
// Two kinds:
//  - post-processing effects act on the simulated signals the way the test rig acts on the
//    real ones (drivetrain losses, sensor dynamics); they need no new simulation;
//  - soil effects (stones, compaction layer, particle size distribution, soil-steel adhesion)
//    change the simulated soil: their parameters travel to the simulator as config keys
//    (EffectSettings), which the DEM drilling scenario reads (soil.stones.volume_fraction, ...).
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "gap/signals.hpp"

namespace auger::gap {

/// Soil-effect parameters handed to the simulator: config key -> value. Only switched-on
/// effects appear; a simulator treats a missing key as "effect off".
struct EffectSettings {
  std::map<std::string, double> values;
  /// Random realisation of the soil (stone positions, packing): 0 = the simulator's own.
  /// The self-test draws "measured" data from another realisation than the one it fits with.
  std::uint64_t realisation = 0;

  bool has(const std::string& key) const { return values.count(key) != 0; }
  double value(const std::string& key, double when_off) const {
    auto it = values.find(key);
    return it == values.end() ? when_off : it->second;
  }
};

/// The model being diagnosed: one drilling case in, its signals out (a DEM run, a surrogate
/// of it, or the analytic test double). Must be deterministic for equal arguments.
class CaseSimulator {
 public:
  virtual ~CaseSimulator() = default;
  virtual Signals simulate(const CaseConditions& conditions, const EffectSettings& settings) = 0;
};

/// One fitted parameter of an effect.
struct EffectParameter {
  std::string name;        // "c0_nm"
  std::string config_key;  // where the simulator reads it ("soil.stones.volume_fraction"); "" for
                           // post-processing
  double lower = 0.0, upper = 1.0;  // bounds of the fit (gap.<effect>.<name> in the config)
  std::string meaning;              // physical meaning, with unit
  bool larger_is_stronger =
      true;  // false where a smaller value makes the effect larger (a shallower layer)
};

class Effect {
 public:
  virtual ~Effect() = default;
  virtual std::string name() const = 0;
  /// One sentence: what physical mechanism the effect stands for.
  virtual std::string meaning() const = 0;
  const std::vector<EffectParameter>& parameters() const { return parameters_; }
  std::vector<EffectParameter>& parameters() { return parameters_; }
  /// True when the effect acts on finished signals only (no new simulation needed).
  virtual bool post_processing() const = 0;
  /// Soil effects: put the parameter values into the simulator settings.
  virtual void configure(std::span<const double> params, EffectSettings& settings) const;
  /// Post-processing effects: change the signals of one case in place.
  virtual void apply(const CaseConditions& conditions, std::span<const double> params,
                     Signals& s) const;

 protected:
  std::vector<EffectParameter> parameters_;
};

/// Drivetrain losses (rig): bearing, seal and gearbox friction add M_loss = c0 + c1 n to the
/// measured torque whenever the auger turns, before soil contact as well. c0 [N m] is the
/// Coulomb (speed-independent) part, c1 [N m/rpm] the viscous part. Forces are unchanged.
class DrivetrainLosses final : public Effect {
 public:
  DrivetrainLosses(double c0_max_nm = 5.0, double c1_max_nm_per_rpm = 0.02);
  std::string name() const override { return "drivetrain"; }
  std::string meaning() const override;
  bool post_processing() const override { return true; }
  void apply(const CaseConditions& c, std::span<const double> params, Signals& s) const override;
};

/// Sensor dynamics (torque sensor and load cells): a first-order low-pass with time constant
/// tau, tau dy/dt = x(t - t_d) - y, after a pure transport delay t_d (filtering, telemetry).
/// The mean of a long record is kept; peaks are lowered and delayed; fluctuations shrink by
/// 1/sqrt(1 + (omega tau)^2) at angular frequency omega.
class SensorDynamics final : public Effect {
 public:
  SensorDynamics(double tau_max_s = 0.05, double delay_max_s = 0.05);
  std::string name() const override { return "sensor"; }
  std::string meaning() const override;
  bool post_processing() const override { return true; }
  void apply(const CaseConditions& c, std::span<const double> params, Signals& s) const override;
};

/// Exact first-order low-pass for a piecewise-linear input (first-order-hold exponential
/// integrator, exact for any time step): y(t0) = x(t0).
std::vector<double> first_order_lowpass(const std::vector<double>& t_s,
                                        const std::vector<double>& x, double tau_s);
/// x(t) of a record sampled at t_from, at the times t_to (linear; the end values hold outside).
std::vector<double> resample(const std::vector<double>& t_from, const std::vector<double>& x,
                             const std::vector<double>& t_to);
/// x(t - delay) by linear interpolation; before the first sample the first value holds.
std::vector<double> delayed(const std::vector<double>& t_s, const std::vector<double>& x,
                            double delay_s);

/// Model-form error: the model itself is off, not missing an effect. Real soil parameters are
/// never exactly right (our torque is ~1.3x another DEM code's on an identical case), so the
/// diagnosis fits this first and names an effect only when it explains what this cannot. It
/// stands for a soil-strength error: every soil load (depth >= 0; the rig in air is not the
/// soil) is multiplied by  s (1 + g (2 d / d_end - 1)),  s = scale (measured / model),
/// g = depth_trend (a smooth linear drift of that ratio over the drilled depth d_end; a
/// friction or density error changes the conveying part, which grows with depth, more than the
/// cutting part). It adds no spikes, no lag, no level in air and no new dependence on speed.
class ModelDiscrepancy final : public Effect {
 public:
  ModelDiscrepancy(double scale_min = 0.5, double scale_max = 2.0, double trend_max = 0.5);
  std::string name() const override { return "model"; }
  std::string meaning() const override;
  bool post_processing() const override { return true; }
  void apply(const CaseConditions& c, std::span<const double> params, Signals& s) const override;
  /// The identity (the model as it is): scale 1, no trend.
  std::vector<double> identity() const { return {1.0, 0.0}; }
};

/// An effect fitted jointly with the model discrepancy: its parameters first, then the
/// discrepancy's; the simulator sees the effect's soil keys only; the discrepancy scales the
/// simulated soil loads before the effect's post-processing (drivetrain, sensor) acts.
class WithDiscrepancy final : public Effect {
 public:
  WithDiscrepancy(std::shared_ptr<const Effect> effect,
                  std::shared_ptr<const ModelDiscrepancy> discrepancy);
  std::string name() const override { return effect_->name(); }
  std::string meaning() const override { return effect_->meaning(); }
  bool post_processing() const override { return effect_->post_processing(); }
  void configure(std::span<const double> params, EffectSettings& settings) const override;
  void apply(const CaseConditions& c, std::span<const double> params, Signals& s) const override;
  const Effect& effect() const { return *effect_; }
  std::size_t effect_parameters() const { return effect_->parameters().size(); }

 private:
  std::shared_ptr<const Effect> effect_;
  std::shared_ptr<const ModelDiscrepancy> discrepancy_;
};

/// A soil effect: parameters go to the simulator under their config keys.
class SoilEffect final : public Effect {
 public:
  SoilEffect(std::string name, std::string meaning, std::vector<EffectParameter> params);
  std::string name() const override { return name_; }
  std::string meaning() const override { return meaning_; }
  bool post_processing() const override { return false; }

 private:
  std::string name_, meaning_;
};

/// Stones in the soil: soil.stones.volume_fraction (-), soil.stones.diameter_m (m) and
/// soil.stones.shear_modulus_pa (Pa; a Hertzian impact's peak force grows as E*^(2/5), its
/// duration shrinks so). Signature: isolated spikes above the local trend (rate ~ fraction /
/// diameter^3 per metre drilled, height ~ diameter^2 and stiffness^(2/5)) and a small mean rise.
std::unique_ptr<Effect> make_stones(double fraction_max = 0.15, double d_min_m = 0.010,
                                    double d_max_m = 0.030, double g_min_pa = 2.0e7,
                                    double g_max_pa = 1.0e8);
/// A compacted layer (plough pan; the seed paper's Table 1 cone index rises with depth): the
/// soil below soil.layer.top_depth_m (m) is denser, made so by compaction under
/// soil.layer.compaction_pressure_pa (Pa, a piston on the lower lift of the bed: the DEM
/// simulator turns it into [soil.lifts]), and more cohesive, soil.layer.surface_energy_ratio
/// (-, JKR surface energy of its contacts / the soil's). Signature: a change of slope of the
/// torque and axial-force profiles at the layer top, nothing above it.
std::unique_ptr<Effect> make_compaction_layer(double top_min_m = 0.02, double top_max_m = 0.10,
                                              double pressure_max_pa = 5.0e4,
                                              double energy_ratio_max = 3.0);
/// Particle size distribution: soil.psd.log_sd (-), the standard deviation of ln(radius) of a
/// log-normal distribution around the calibrated radius (0 = the seed paper's single size).
std::unique_ptr<Effect> make_size_distribution(double log_sd_max = 0.5);
/// Soil-steel adhesion: soil.adhesion.surface_energy_j_m2 (J/m^2), a JKR surface energy on the
/// soil-steel pair (the seed paper uses Hertz-Mindlin without cohesion there).
std::unique_ptr<Effect> make_adhesion(double gamma_max_j_m2 = 10.0);

/// The six candidates with their default bounds, in a fixed order (the model discrepancy is not
/// a candidate effect: GapOptions holds it apart).
std::vector<std::unique_ptr<Effect>> standard_effects();

/// Signals of one case with `effect` (nullptr = baseline) at `params`.
Signals simulate_with(CaseSimulator& sim, const CaseConditions& c, const Effect* effect,
                      std::span<const double> params, std::uint64_t realisation = 0);

}  // namespace auger::gap
