#pragma once
// Closed-form verification cases of the contact laws, materials and time-step rules
// (PHYSICS.md), for `auger verify` (the engine adds them to dem::verification_cases).
#include <functional>

#include "core/verify.hpp"
#include "dem/contact.hpp"

namespace auger::dem {

/// JKR forces at their closed-form points, δ_c of the paper's soil, E*, the Rayleigh step,
/// the Hertz contact time, simulated normal impacts (duration and restitution), the incline
/// sliding threshold, the rolling stop of every rolling law, flat-mesh smoothness, and the EEPA
/// loading curve, cycle work, pull-off and plastic restitution. Takes about 0.1 s.
VerifyCases contact_law_verification();

/// A sphere of the paper's soil (4 mm) rolling without slipping at `v0_m_s` on a fixed plane
/// (pair constants `pc`, its rolling_model): the time until its centre stops, s. Closed form for
/// a rolling torque of μr F R: 1.4 v0 / (μr g).
double rolling_stop_time_s(const PairConstants& pc, double v0_m_s);
/// The time step of those runs: 0.1 T_R of the 4 mm soil sphere, s.
double sphere_on_plane_step_s();
/// The 4 mm soil sphere resting on a fixed plane (overlap of its weight) with centre velocity `v`
/// and angular velocity `w`, stepped by velocity Verlet at sphere_on_plane_step_s() for up to
/// `duration_s`; `each(v, w, t)` after every step, return false to stop.
void simulate_sphere_on_plane(const PairConstants& pc, Vec3 v, Vec3 w, double duration_s,
                              const std::function<bool(const Vec3&, const Vec3&, double)>& each);

/// The Hertz overlap under a static normal load, δ = (F / ((4/3) E* sqrt(R*)))^(2/3), m.
double hertz_static_overlap_m(const PairConstants& pc, double load_n, double r_star_m);

/// Outcome of a simulated head-on normal impact (velocity Verlet; the pair's own contact model,
/// evaluate_pair). A contact that never separates (captured) reports contact_time_s < 0.
struct NormalImpactResult {
  double contact_time_s = 0;
  double restitution = 0;  // −(relative normal speed after) / (before)
};
/// Two equal spheres of `radius_m` and `material`, or (`wall`) one sphere on a fixed plane of
/// `wall_material`, approaching at `speed_m_s`; `steps_per_contact` of the Hertz time
/// (pair_contact_time_s: for EEPA with the unloading modulus).
NormalImpactResult simulate_normal_impact(const Material& material, const Material& wall_material,
                                          const PairProperties& pair, bool wall, double radius_m,
                                          double speed_m_s, double steps_per_contact);

}  // namespace auger::dem
