// TEST DOUBLE for the DEM drilling scenario; see support_analytic_simulator.hpp.
#include "tests/gap/support_analytic_simulator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "core/hash.hpp"

namespace auger::gap {

namespace {

constexpr double kPi = std::numbers::pi;

/// Logistic step 0 -> 1 around z0 with width w, and its integral from 0 to z.
double logistic(double z, double z0, double w) { return 1.0 / (1.0 + std::exp(-(z - z0) / w)); }
double logistic_integral(double z, double z0, double w) {
  auto F = [&](double x) {
    const double a = (x - z0) / w;
    return a > 30.0 ? w * a : w * std::log1p(std::exp(a));
  };
  return F(z) - F(0.0);
}

}  // namespace

Signals AnalyticDrillSimulator::simulate(const CaseConditions& c, const EffectSettings& e) {
  ++calls_;
  const AnalyticDrillModel& m = m_;
  const double n = c.speed_rpm, v = c.feed_m_s;
  const double omega = 2.0 * kPi * n / 60.0;
  const auto fd = c.extra.find("final_depth_m");
  const double final_depth = fd != c.extra.end() ? fd->second : m.final_depth_m;
  const double dt = 1.0 / m.sample_rate_hz;
  const double duration = m.pre_contact_s + final_depth / v;
  const std::size_t samples = static_cast<std::size_t>(std::floor(duration / dt)) + 1;
  const double r_mid = 0.5 * (m.outer_radius_m + m.shaft_radius_m);
  const double flight_face_m2 =
      kPi * (m.outer_radius_m * m.outer_radius_m - m.shaft_radius_m * m.shaft_radius_m);

  // Soil effects (absent keys = off).
  const double phi = e.value("soil.stones.volume_fraction", 0.0);
  const double d_stone = e.value("soil.stones.diameter_m", 0.015);
  const bool layer = e.has("soil.layer.top_depth_m");
  const double z_layer = e.value("soil.layer.top_depth_m", 1e9);
  const double pressure = e.value("soil.layer.compaction_pressure_pa", 0.0);
  const double density_ratio =
      1.0 + m.layer_max_densification * pressure / (pressure + m.layer_reference_pressure_pa);
  const double cohesion =
      1.0 + m.layer_cohesion_share * (e.value("soil.layer.surface_energy_ratio", 1.0) - 1.0);
  const double layer_ratio =
      density_ratio * density_ratio * density_ratio * cohesion;  // cutting strength
  const double conv_ratio = density_ratio * density_ratio;       // conveyed mass, pressure
  const double friction = e.value("model.friction_scale", 1.0);
  const double g_stone = e.value("soil.stones.shear_modulus_pa", m.stone_reference_modulus_pa);
  const double log_sd = e.value("soil.psd.log_sd", 0.0);
  const double gamma = e.value("soil.adhesion.surface_energy_j_m2", 0.0);

  const double h = v * 60.0 / n, h_ref = m.reference_feed_m_s * 60.0 / m.reference_speed_rpm;
  const double cut_nm =
      m.cutting_torque_nm * std::pow(h / h_ref, m.chip_exponent) * 0.5 * (1.0 + friction);
  const double speed_ratio = n / m.reference_speed_rpm;
  const double conveying_nm_per_m =
      m.conveying_torque_nm_per_m * (1.0 + m.inertial_fraction * speed_ratio * speed_ratio) /
      (1.0 + m.inertial_fraction) * std::pow(v / m.reference_feed_m_s, m.feed_exponent) * friction;
  const double bulk =
      (1.0 + m.stone_mean_rise_per_fraction * phi) * (1.0 + m.psd_mean_rise_per_log_sd * log_sd);
  const double fluct = m.fluctuation * (1.0 + m.psd_fluctuation_per_log_sd * log_sd);
  const double adhesive_stress_pa = gamma / m.adhesion_range_m;

  std::mt19937_64 rng(fnv1a64(c.name) ^ (0x9E3779B97F4A7C15ull * (e.realisation + 1)));
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double phase1 = 2.0 * kPi * uni(rng), phase2 = 2.0 * kPi * uni(rng);

  Signals s;
  s.t_s.resize(samples);
  s.depth_m.resize(samples);
  s.torque_nm.resize(samples);
  s.fx_n.resize(samples);
  s.fy_n.resize(samples);
  s.fz_n.resize(samples);
  std::vector<double> soil_torque(samples, 0.0);
  const double rho = std::exp(-dt / m.fluctuation_time_s);
  double ar = gauss(rng);
  for (std::size_t i = 0; i < samples; ++i) {
    const double t = static_cast<double>(i) * dt;
    const double d = v * (t - m.pre_contact_s);
    s.t_s[i] = t;
    s.depth_m[i] = d;
    ar = rho * ar + std::sqrt(1.0 - rho * rho) * gauss(rng);
    if (d <= 0.0) continue;
    // Soil strength factor at depth z (compacted layer) and its integral over the flight.
    auto strength = [&](double z) {
      return layer ? 1.0 + (layer_ratio - 1.0) * logistic(z, z_layer, m.layer_transition_m) : 1.0;
    };
    const double tip_in = std::min(d, m.tip_length_m) / m.tip_length_m;
    const double buried =
        std::clamp(d - m.tip_length_m, 0.0, m.turns * m.pitch_m);      // flight below surface
    const double cut_face = std::clamp(buried / m.pitch_m, 0.0, 1.0);  // first turn: cut face grows
    double conveyed = buried;
    if (layer)
      conveyed += (conv_ratio - 1.0) *
                      logistic_integral(d - m.tip_length_m, z_layer, m.layer_transition_m) -
                  (conv_ratio - 1.0) *
                      logistic_integral(d - m.tip_length_m - buried, z_layer, m.layer_transition_m);
    const double t_tip = m.tip_torque_nm * tip_in * tip_in * strength(d);
    const double t_cut = cut_nm * cut_face * strength(d - m.tip_length_m);
    const double t_conv = conveying_nm_per_m * std::max(conveyed, 0.0);
    // Adhesion: flight faces (both sides) and shaft in contact with soil.
    const double steel_area =
        2.0 * flight_face_m2 * buried / m.pitch_m + 2.0 * kPi * m.shaft_radius_m * d;
    const double t_adh = m.adhesion_friction * adhesive_stress_pa * steel_area * r_mid;
    const double cycle =
        1.0 + cut_face * (m.cycle_amplitude * std::sin(omega * t + phase1) +
                          m.cycle_amplitude_2 * std::sin(2.0 * omega * t + phase2));
    const double soil = (t_tip + t_cut + t_conv) * bulk * cycle * (1.0 + fluct * ar) + t_adh;
    soil_torque[i] = soil;
    s.fy_n[i] = (m.tip_force_n * 0.5 * (1.0 + friction) * tip_in * strength(d) +
                 0.8 * t_cut / r_mid - 0.3 * t_conv / r_mid * std::sqrt(speed_ratio)) *
                bulk * (1.0 + fluct * ar);
  }
  // Stones: unit-rate Poisson arrivals in "expected stone count", met by the flight at depth
  // u / lambda below the flight start; lambda = phi A / V_stone per metre of feed.
  if (phi > 0.0 && d_stone > 0.0) {
    const double lambda_per_m =
        phi * kPi * m.outer_radius_m * m.outer_radius_m / (kPi * d_stone * d_stone * d_stone / 6.0);
    const double hertz = std::pow(g_stone / m.stone_reference_modulus_pa, 0.4);
    const double spike_nm = m.stone_spike_nm * (d_stone / 0.015) * (d_stone / 0.015) * hertz;
    const double spike_s =
        d_stone / (omega * r_mid) /
        hertz;  // contact time: the flight passing a stone, shorter for a stiffer one
    double u = 0.0;
    std::exponential_distribution<double> gap_count(1.0);
    for (;;) {
      u += gap_count(rng);
      const double depth_met = m.tip_length_m + u / lambda_per_m;
      if (depth_met >= final_depth) break;
      const double t_centre = m.pre_contact_s + depth_met / v;
      const double t0 = t_centre - 0.5 * spike_s;
      const std::size_t i0 = static_cast<std::size_t>(std::max(0.0, std::ceil(t0 / dt)));
      for (std::size_t i = i0; i < samples && s.t_s[i] <= t0 + spike_s; ++i)
        soil_torque[i] +=
            spike_nm * std::sin(kPi * (s.t_s[i] - t0) / spike_s);  // half-sine load pulse
    }
  }
  for (std::size_t i = 0; i < samples; ++i) {
    const double t = s.t_s[i];
    s.torque_nm[i] = soil_torque[i];
    s.fx_n[i] = soil_torque[i] / (0.6 * m.outer_radius_m);  // tangential resistance at 0.6 R_o
    s.fz_n[i] =
        0.25 * s.fx_n[i] *
        (1.0 + 0.5 * std::cos(omega * t + phase1));  // radial, from the one-sided flight start
  }
  return s;
}

}  // namespace auger::gap
