#include "gap/effects.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace auger::gap {

void Effect::configure(std::span<const double> params, EffectSettings& settings) const {
  for (std::size_t i = 0; i < parameters_.size() && i < params.size(); ++i)
    if (!parameters_[i].config_key.empty()) settings.values[parameters_[i].config_key] = params[i];
}

void Effect::apply(const CaseConditions&, std::span<const double>, Signals&) const {}

// ---------------------------------------------------------------- drivetrain losses

DrivetrainLosses::DrivetrainLosses(double c0_max_nm, double c1_max_nm_per_rpm) {
  parameters_ = {{"c0_nm", "", 0.0, c0_max_nm,
                  "speed-independent (Coulomb) friction torque of bearings and seals, N m"},
                 {"c1_nm_per_rpm", "", 0.0, c1_max_nm_per_rpm,
                  "viscous loss torque per rpm of gearbox and bearings, N m/rpm"}};
}

std::string DrivetrainLosses::meaning() const {
  return "rig friction adds c0 + c1 n to the measured torque whenever the auger turns, also before "
         "soil contact";
}

void DrivetrainLosses::apply(const CaseConditions& c, std::span<const double> params,
                             Signals& s) const {
  const double loss_nm = params[0] + params[1] * c.speed_rpm;
  for (double& m : s.torque_nm) m += loss_nm;
}

// ---------------------------------------------------------------- sensor dynamics

SensorDynamics::SensorDynamics(double tau_max_s, double delay_max_s) {
  parameters_ = {{"tau_s", "", 0.0, tau_max_s,
                  "time constant of the first-order sensor / amplifier low-pass, s"},
                 {"delay_s", "", 0.0, delay_max_s, "transport delay of the measurement chain, s"}};
}

std::string SensorDynamics::meaning() const {
  return "the torque sensor and load cells respond as a first-order low-pass with a delay: peaks "
         "lowered and late, "
         "means kept";
}

std::vector<double> first_order_lowpass(const std::vector<double>& t_s,
                                        const std::vector<double>& x, double tau_s) {
  if (x.empty() || tau_s <= 0.0) return x;
  std::vector<double> y(x.size());
  y[0] = x[0];
  for (std::size_t k = 0; k + 1 < x.size(); ++k) {
    // tau y' = x - y with x linear on [t_k, t_k+1]: particular solution x(t) - s tau.
    const double h = t_s[k + 1] - t_s[k];
    const double slope = (x[k + 1] - x[k]) / h;
    const double decay = std::exp(-h / tau_s);
    y[k + 1] = x[k + 1] - slope * tau_s + (y[k] - x[k] + slope * tau_s) * decay;
  }
  return y;
}

std::vector<double> resample(const std::vector<double>& t_from, const std::vector<double>& x,
                             const std::vector<double>& t_to) {
  if (x.empty()) return {};
  std::vector<double> out(t_to.size());
  for (std::size_t i = 0; i < t_to.size(); ++i) {
    const double t = t_to[i];
    if (t <= t_from.front()) {
      out[i] = x.front();
    } else if (t >= t_from.back()) {
      out[i] = x.back();
    } else {
      const std::size_t j = static_cast<std::size_t>(
          std::upper_bound(t_from.begin(), t_from.end(), t) - t_from.begin());
      const double w = (t - t_from[j - 1]) / (t_from[j] - t_from[j - 1]);
      out[i] = (1.0 - w) * x[j - 1] + w * x[j];
    }
  }
  return out;
}

std::vector<double> delayed(const std::vector<double>& t_s, const std::vector<double>& x,
                            double delay_s) {
  if (x.empty() || delay_s <= 0.0) return x;
  std::vector<double> shifted(t_s.size());
  for (std::size_t i = 0; i < t_s.size(); ++i) shifted[i] = t_s[i] - delay_s;
  return resample(t_s, x, shifted);
}

void SensorDynamics::apply(const CaseConditions&, std::span<const double> params,
                           Signals& s) const {
  const double tau_s = params[0], delay_s = params[1];
  for (Signal sig : kAllSignals) {
    std::vector<double>& v = signal_values(s, sig);
    if (v.empty()) continue;
    v = first_order_lowpass(s.t_s, delayed(s.t_s, v, delay_s), tau_s);
  }
}

// ---------------------------------------------------------------- model discrepancy

ModelDiscrepancy::ModelDiscrepancy(double scale_min, double scale_max, double trend_max) {
  parameters_ = {{"scale", "", scale_min, scale_max,
                  "measured / simulated soil loads (soil-strength error), -"},
                 {"depth_trend", "", -trend_max, trend_max,
                  "linear drift of that ratio from the surface to the bottom of the hole, +-, -"}};
}

std::string ModelDiscrepancy::meaning() const {
  return "the model itself is off: every soil load scaled by s (1 + g (2 d / d_end - 1)), a "
         "soil-strength error";
}

void ModelDiscrepancy::apply(const CaseConditions&, std::span<const double> params,
                             Signals& s) const {
  double d_end = 0.0;
  for (double d : s.depth_m) d_end = std::max(d_end, d);
  if (!(d_end > 0.0)) return;
  const double scale = params[0], trend = params[1];
  for (std::size_t i = 0; i < s.depth_m.size(); ++i) {
    const double d = s.depth_m[i];
    if (d < 0.0) continue;
    const double f = std::max(scale * (1.0 + trend * (2.0 * d / d_end - 1.0)), 0.0);
    for (Signal sig : kAllSignals) {
      auto& v = signal_values(s, sig);
      if (i < v.size()) v[i] *= f;
    }
  }
}

WithDiscrepancy::WithDiscrepancy(std::shared_ptr<const Effect> effect,
                                 std::shared_ptr<const ModelDiscrepancy> discrepancy)
    : effect_(std::move(effect)), discrepancy_(std::move(discrepancy)) {
  parameters_ = effect_->parameters();
  for (const auto& p : discrepancy_->parameters()) parameters_.push_back(p);
}

void WithDiscrepancy::configure(std::span<const double> params, EffectSettings& settings) const {
  effect_->configure(params.subspan(0, effect_parameters()), settings);
}

void WithDiscrepancy::apply(const CaseConditions& c, std::span<const double> params,
                            Signals& s) const {
  discrepancy_->apply(c, params.subspan(effect_parameters()), s);
  effect_->apply(c, params.subspan(0, effect_parameters()), s);
}

// ---------------------------------------------------------------- soil effects

SoilEffect::SoilEffect(std::string name, std::string meaning, std::vector<EffectParameter> params)
    : name_(std::move(name)), meaning_(std::move(meaning)) {
  parameters_ = std::move(params);
}

std::unique_ptr<Effect> make_stones(double fraction_max, double d_min_m, double d_max_m,
                                    double g_min_pa, double g_max_pa) {
  return std::make_unique<SoilEffect>(
      "stones",
      "stiff stones in the clay: each one met by the flight gives an isolated load spike above the "
      "local trend; they "
      "raise the mean a little",
      std::vector<EffectParameter>{
          {"volume_fraction", "soil.stones.volume_fraction", 0.0, fraction_max,
           "volume fraction of stones in the soil, -"},
          {"diameter_m", "soil.stones.diameter_m", d_min_m, d_max_m, "stone diameter, m"},
          {"shear_modulus_pa", "soil.stones.shear_modulus_pa", g_min_pa, g_max_pa,
           "shear modulus of a stone, Pa"}});
}

std::unique_ptr<Effect> make_compaction_layer(double top_min_m, double top_max_m,
                                              double pressure_max_pa, double energy_ratio_max) {
  return std::make_unique<SoilEffect>(
      "layers",
      "a compacted layer (plough pan) below a depth, denser and more cohesive: the load profiles "
      "change slope there",
      std::vector<EffectParameter>{
          {"top_depth_m", "soil.layer.top_depth_m", top_min_m, top_max_m,
           "depth of the top of the compacted layer, m", false},
          {"compaction_pressure_pa", "soil.layer.compaction_pressure_pa", 0.0, pressure_max_pa,
           "pressure that compacted the layer (its density), Pa"},
          {"surface_energy_ratio", "soil.layer.surface_energy_ratio", 1.0, energy_ratio_max,
           "cohesion (JKR surface energy) of the layer's contacts / the soil's, -"}});
}

std::unique_ptr<Effect> make_size_distribution(double log_sd_max) {
  return std::make_unique<SoilEffect>(
      "psd",
      "a spread of aggregate sizes instead of one size: denser packing and larger load "
      "fluctuations",
      std::vector<EffectParameter>{
          {"log_sd", "soil.psd.log_sd", 0.0, log_sd_max,
           "standard deviation of ln(particle radius) of a log-normal size distribution, -"}});
}

std::unique_ptr<Effect> make_adhesion(double gamma_max_j_m2) {
  return std::make_unique<SoilEffect>(
      "adhesion",
      "wet clay sticks to the steel: extra torque in proportion to the steel area in contact with "
      "soil",
      std::vector<EffectParameter>{{"surface_energy_j_m2", "soil.adhesion.surface_energy_j_m2", 0.0,
                                    gamma_max_j_m2,
                                    "JKR surface energy of the soil-steel pair, J/m^2"}});
}

std::vector<std::unique_ptr<Effect>> standard_effects() {
  std::vector<std::unique_ptr<Effect>> e;
  e.push_back(std::make_unique<DrivetrainLosses>());
  e.push_back(std::make_unique<SensorDynamics>());
  e.push_back(make_stones());
  e.push_back(make_compaction_layer());
  e.push_back(make_size_distribution());
  e.push_back(make_adhesion());
  return e;
}

Signals simulate_with(CaseSimulator& sim, const CaseConditions& c, const Effect* effect,
                      std::span<const double> params, std::uint64_t realisation) {
  EffectSettings settings;
  settings.realisation = realisation;
  if (effect != nullptr) effect->configure(params, settings);
  Signals s = sim.simulate(c, settings);
  if (effect != nullptr) effect->apply(c, params, s);
  return s;
}

}  // namespace auger::gap
