#pragma once
// TEST DOUBLE (tests/gap only, not part of auger_gap): an analytic stand-in for the DEM drilling
// scenario, so that the gap diagnosis can be exercised (self-test, unit tests) in milliseconds. It
// is NOT a model of the seed paper's soil: its constants only give loads of the paper's order (tens
// of N m, hundreds of N) and the right qualitative dependences:
//   - torque grows with depth (engaged flight length) and has flight-engagement cycles at the
//     rotation frequency and its second harmonic;
//   - cutting torque grows with the chip thickness h = v / (n/60), conveying torque with n^2;
//   - particle-scale fluctuations as an AR(1) process of fixed correlation time;
//   - each soil effect of gap/effects.hpp changes it as its physics says: stones (random spikes
//     when the flight meets one, height ~ d^2 G^(2/5), duration ~ G^(-2/5) + a mean rise), a
//     compacted layer (strength step with depth), a size distribution (denser packing, larger
//     fluctuations), soil-steel adhesion (torque in proportion to the steel area in contact).
#include <cstdint>

#include "gap/effects.hpp"

namespace auger::gap {

struct AnalyticDrillModel {
  // Geometry (the default auger of examples/default.toml).
  double outer_radius_m = 0.040;
  double shaft_radius_m = 0.0125;
  double pitch_m = 0.060;
  double tip_length_m = 0.030;
  double turns = 2.5;
  // Record: the auger turns in air for pre_contact_s, then feeds to final_depth_m
  // (overridden per case by conditions.extra["final_depth_m"]).
  double pre_contact_s = 0.4;
  double final_depth_m = 0.15;
  double sample_rate_hz = 500.0;
  // Loads at the reference operating point (200 rpm, 0.05 m/s).
  double reference_speed_rpm = 200.0;
  double reference_feed_m_s = 0.05;
  double cutting_torque_nm = 15.0;           // full cut face, reference chip thickness
  double chip_exponent = 0.6;                // T_cut ~ h^0.6
  double conveying_torque_nm_per_m = 150.0;  // per metre of buried flight, reference speed
  double inertial_fraction = 0.5;            // conveying torque x (1 + a (n/n_ref)^2) / (1 + a)
  double feed_exponent = 0.3;                // conveying torque ~ v^0.3
  double tip_torque_nm = 2.0;                // point fully buried
  double tip_force_n = 80.0;                 // axial force on the point fully buried
  double cycle_amplitude = 0.12;             // first harmonic of the flight-engagement cycle
  double cycle_amplitude_2 = 0.05;           // second harmonic
  double fluctuation = 0.06;                 // relative std of particle-scale fluctuations
  double fluctuation_time_s = 0.005;         // their correlation time
  // Soil-effect constants.
  double stone_mean_rise_per_fraction = 1.5;  // torque x (1 + k phi)
  double stone_spike_nm = 8.0;  // spike for a 15 mm stone of G = 1e8 Pa, ~ d^2 (G/1e8)^0.4
  double stone_reference_modulus_pa = 1.0e8;
  double layer_transition_m = 0.003;  // width of the strength step
  double layer_max_densification =
      0.15;  // density ratio 1 + a p / (p + p_ref) of the compacted layer
  double layer_reference_pressure_pa = 2.0e4;
  double layer_cohesion_share = 0.5;        // cutting strength x (1 + k (surface-energy ratio - 1))
  double psd_mean_rise_per_log_sd = 0.3;    // denser packing
  double psd_fluctuation_per_log_sd = 2.0;  // fluctuation x (1 + k sigma_ln)
  double adhesion_range_m = 2e-4;           // adhesive stress = gamma / range
  double adhesion_friction = 0.5;           // share of the adhesive stress that resists sliding
  // A mis-set model soil ("model.friction_scale" f in the settings, the self-test's wrong
  // baseline): conveying torque x f, cutting torque and tip force x (1 + f) / 2.
};

class AnalyticDrillSimulator final : public CaseSimulator {
 public:
  explicit AnalyticDrillSimulator(AnalyticDrillModel model = {}) : m_(model) {}
  Signals simulate(const CaseConditions& conditions, const EffectSettings& settings) override;
  const AnalyticDrillModel& model() const { return m_; }
  /// Count of simulate() calls (tests check that post-processing effects need no new runs).
  long calls() const { return calls_; }

 private:
  AnalyticDrillModel m_;
  long calls_ = 0;
};

}  // namespace auger::gap
