// Closed-form verification cases of the contact laws (PHYSICS.md); see verification_laws.hpp.
#include "dem/verification_laws.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <numeric>
#include <string>
#include <vector>

#include "dem/mesh_contact.hpp"
#include "dem/particles.hpp"
#include "dem/time_step.hpp"

namespace auger::dem {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kGravity_m_s2 = 9.81;
// The seed paper's materials (Table 2) and pair sets (Table 10); these cases are fixed, they do
// not follow the user's config, so `auger verify` means the same everywhere.
const Material kSoil{"soil", 1.0e6, 0.35, 1570};
const Material kSteel{"steel", 7.94e10, 0.30, 7850};
const PairProperties kSoilSoil{0.65, 0.36, 0.2, 5.85};
const PairProperties kSoilSteel{0.2, 0.5, 0.05, 0.0};
constexpr double kPaperRadius_m = 0.004;  // 4 mm soil spheres (PHYSICS.md)

double sphere_mass_kg(const Material& m, double r) {
  return engine_sphere_mass_kg(r, m.density_kg_m3);
}

// A block (no rotation) on a plane tilted by θ; returns the acceleration along the slope over
// the second half of `duration_s` (after the Mindlin spring has loaded).
double incline_acceleration(const PairConstants& pc, double theta, double duration_s) {
  const double r = kPaperRadius_m, m = sphere_mass_kg(kSoil, r);
  const double dt =
      0.05 * rayleigh_step_s(r, kSoil.density_kg_m3, kSoil.shear_modulus_pa, kSoil.poisson_ratio);
  const Vec3 g(kGravity_m_s2 * std::sin(theta), 0, -kGravity_m_s2 * std::cos(theta));
  Vec3 x(0, 0, r - hertz_static_overlap_m(pc, m * kGravity_m_s2 * std::cos(theta), r)),
      v = Vec3::Zero();
  ContactHistory h;
  auto force = [&] {
    const ContactGeometry geo{Vec3::UnitZ(), r - x.z(), r, m, v};
    return Vec3(evaluate(HertzMindlin{}, pc, geo, h, dt).force_on_i + m * g);
  };
  Vec3 f = force();
  const int steps = static_cast<int>(std::lround(duration_s / dt));
  double v_mid = 0;
  for (int s = 1; s <= steps; ++s) {
    v += 0.5 * dt * f / m;
    x += dt * v;
    f = force();
    v += 0.5 * dt * f / m;
    if (s == steps / 2) v_mid = v.x();
  }
  return (v.x() - v_mid) / (dt * (steps - steps / 2));
}

}  // namespace

double sphere_on_plane_step_s() {
  return 0.1 * rayleigh_step_s(kPaperRadius_m, kSoil.density_kg_m3, kSoil.shear_modulus_pa,
                               kSoil.poisson_ratio);
}

void simulate_sphere_on_plane(const PairConstants& pc, Vec3 v, Vec3 w, double duration_s,
                              const std::function<bool(const Vec3&, const Vec3&, double)>& each) {
  const double r = kPaperRadius_m, m = sphere_mass_kg(kSoil, r),
               inertia = sphere_inertia_kg_m2(m, r);
  const double dt = sphere_on_plane_step_s();
  const Vec3 n = Vec3::UnitZ();
  Vec3 x(0, 0, r - hertz_static_overlap_m(pc, m * kGravity_m_s2, r));
  ContactHistory h;
  Vec3 f, tq;
  auto accel = [&] {
    const double delta = r - x.z();
    const Vec3 lever = -(r - delta) * n;
    const ContactGeometry geo{n, delta, r, m, v + w.cross(lever)};
    const ContactResult res = evaluate(HertzMindlin{}, pc, geo, h, dt);
    f = res.force_on_i + Vec3(0, 0, -m * kGravity_m_s2);
    const RollingContact rc{n, w,   Vec3::Zero(), lever.norm(), 0, r, delta, m, 0, 1.0 / inertia,
                            0, true};
    tq = lever.cross(res.force_on_i) + rolling_torques(pc, rc, res, h, dt).on_i;
  };
  accel();
  for (double t = dt; t <= duration_s + 0.5 * dt; t += dt) {
    v += 0.5 * dt * f / m;
    w += 0.5 * dt * tq / inertia;
    x += dt * v;
    accel();
    v += 0.5 * dt * f / m;
    w += 0.5 * dt * tq / inertia;
    if (!each(v, w, t)) return;
  }
}

double rolling_stop_time_s(const PairConstants& pc, double v0) {
  const double t_max = 10.0 * v0 / (pc.mu_r * kGravity_m_s2);
  double t_stop = t_max;
  simulate_sphere_on_plane(pc, Vec3(v0, 0, 0), Vec3(0, v0 / kPaperRadius_m, 0), t_max,
                           [&](const Vec3& v, const Vec3&, double t) {
                             if (v.x() > 0) return true;
                             t_stop = t;
                             return false;
                           });
  return t_stop;
}

namespace {

// Largest number of contacts, and largest deviation of normal and overlap, of a sphere swept
// across a flat welded mesh of 2×8² triangles smaller than the sphere.
struct FlatMeshSweep {
  std::size_t max_contacts = 0, min_contacts = 1000;
  double max_normal_error = 0, max_overlap_error_m = 0;
};
FlatMeshSweep flat_mesh_sweep() {
  const int k = 8;
  const double side = 0.02, radius = kPaperRadius_m, overlap = 5e-5;
  meshes::TriMesh mesh;
  for (int j = 0; j <= k; ++j)
    for (int i = 0; i <= k; ++i) mesh.vertices.emplace_back(side * i / k, side * j / k, 0.0);
  for (int j = 0; j < k; ++j) {
    for (int i = 0; i < k; ++i) {
      const int v00 = j * (k + 1) + i, v10 = v00 + 1, v01 = v00 + k + 1, v11 = v01 + 1;
      mesh.triangles.push_back({v00, v10, v11});
      mesh.triangles.push_back({v00, v11, v01});
    }
  }
  std::vector<int> cand(mesh.triangles.size());
  std::iota(cand.begin(), cand.end(), 0);
  std::vector<MeshContactPoint> out;
  FlatMeshSweep s;
  // through vertices, along mesh lines and diagonals, and a generic path
  const Vec3 paths[][2] = {{{0.005, 0.005, 0}, {0.015, 0.005, 0}},
                           {{0.005, 0.005, 0}, {0.015, 0.015, 0}},
                           {{0.0051, 0.0063, 0}, {0.0149, 0.0131, 0}}};
  for (const auto& p : paths) {
    for (int step = 0; step <= 200; ++step) {
      const Vec3 c = p[0] + (p[1] - p[0]) * (step / 200.0) + Vec3(0, 0, radius - overlap);
      resolve_mesh_contacts(c, radius, 0.0, cand, mesh, out);
      s.max_contacts = std::max(s.max_contacts, out.size());
      s.min_contacts = std::min(s.min_contacts, out.size());
      for (const auto& q : out) {
        s.max_normal_error = std::max(s.max_normal_error, (q.normal - Vec3::UnitZ()).norm());
        s.max_overlap_error_m = std::max(s.max_overlap_error_m, std::abs(q.overlap_m - overlap));
      }
    }
  }
  return s;
}

}  // namespace

double hertz_static_overlap_m(const PairConstants& pc, double load_n, double r_star_m) {
  return std::pow(load_n / (4.0 / 3.0 * pc.e_star_pa * std::sqrt(r_star_m)), 2.0 / 3.0);
}

NormalImpactResult simulate_normal_impact(const Material& material, const Material& wall_material,
                                          const PairProperties& pair, bool wall, double radius_m,
                                          double speed_m_s, double steps_per_contact) {
  const PairConstants pc = make_pair_constants(material, wall ? wall_material : material, pair);
  const double m = sphere_mass_kg(material, radius_m);
  const double r_star = wall ? radius_m : radius_m / 2, m_star = wall ? m : m / 2;
  const double dt = pair_contact_time_s(pc, m_star, r_star, speed_m_s) / steps_per_contact;
  // Relative coordinate: x = centre distance, reduced mass m*; the same dynamics as two free
  // spheres (or one on a fixed wall) with Newton's third law.
  const double touch = wall ? radius_m : 2 * radius_m;
  double x = touch * (1 + 1e-3), v = -speed_m_s;
  ContactHistory h;
  auto force = [&] {
    const ContactGeometry g{Vec3::UnitX(), touch - x, r_star, m_star, Vec3(v, 0, 0)};
    return evaluate_pair(pc, g, h, dt).force_on_i.x();
  };
  double f = force(), t = 0, t_start = -1, t_end = -1;
  const int max_steps = static_cast<int>(100 * steps_per_contact);
  for (int s = 0; s < max_steps && t_end < 0; ++s) {
    const double d_old = touch - x;
    v += 0.5 * dt * f / m_star;
    x += dt * v;
    f = force();
    v += 0.5 * dt * f / m_star;
    const double d_new = touch - x;
    if (t_start < 0 && d_old < 0 && d_new >= 0) t_start = t + dt * (-d_old) / (d_new - d_old);
    if (t_start >= 0 && d_old >= 0 && d_new < 0) t_end = t + dt * d_old / (d_old - d_new);
    t += dt;
  }
  if (t_end < 0) return {-1.0, 0.0};        // captured: the contact never separated
  return {t_end - t_start, v / speed_m_s};  // −v_after / v_before with v_before = −speed
}

VerifyCases contact_law_verification() {
  VerifyCases cases;
  const PairConstants ss = make_pair_constants(kSoil, kSoil, kSoilSoil);
  const PairConstants st = make_pair_constants(kSoil, kSteel, kSoilSteel);
  const double r_star = kPaperRadius_m / 2, gamma = ss.gamma_j_m2, es = ss.e_star_pa;
  const double pgr = kPi * gamma * r_star;

  // Materials and pair quantities
  cases.push_back({"soil_soil_effective_modulus", 1.538e6, es, 5e-4, "Pa"});
  cases.push_back({"steel_youngs_modulus", 2.0644e11, kSteel.youngs_modulus_pa(), 1e-4, "Pa"});

  // JKR closed forms (in units of π γ R*)
  cases.push_back(
      {"jkr_force_minimum_over_pi_gamma_r", -3.0,
       jkr_force(std::cbrt(9 * kPi * gamma * r_star * r_star / (4 * es)), gamma, es, r_star) / pgr,
       1e-10, ""});
  cases.push_back(
      {"jkr_force_at_zero_overlap_over_pi_gamma_r", -8.0 / 3.0,
       jkr_force(jkr_contact_radius(0.0, gamma, es, r_star, 0.0), gamma, es, r_star) / pgr, 1e-9,
       ""});
  cases.push_back(
      {"jkr_force_at_turning_point_over_pi_gamma_r", -5.0 / 3.0,
       jkr_force(jkr_turning_contact_radius(gamma, es, r_star), gamma, es, r_star) / pgr, 1e-10,
       ""});
  cases.push_back(
      {"jkr_force_at_critical_radius_over_pi_gamma_r", -1.5,
       jkr_force(jkr_critical_contact_radius(gamma, es, r_star), gamma, es, r_star) / pgr, 1e-10,
       ""});
  cases.push_back({"jkr_critical_overlap_paper_soil", -78.1e-6,
                   jkr_critical_overlap(gamma, es, r_star), 1e-3, "m"});
  {
    // contact-radius inversion on the stable branch: worst relative error in a over [δ_c, 0.1 R*]
    const double dc = jkr_critical_overlap(gamma, es, r_star);
    double worst = 0;
    for (int i = 0; i <= 500; ++i) {
      const double delta = dc + (0.1 * r_star - dc) * std::pow(i / 500.0, 2);
      const double a = jkr_contact_radius(delta, gamma, es, r_star, 0.0);
      const double slope = 2 * a / r_star - std::sqrt(kPi * gamma / (es * a));
      worst = std::max(worst, std::abs(jkr_overlap(a, gamma, es, r_star) - delta) / slope / a);
    }
    cases.push_back({"jkr_contact_radius_inversion_rel_error", 0.0, worst, 1e-10, ""});
  }

  {
    // quasi-static pull-off through evaluate(): loaded to 0.05 R*, separated in steps of
    // 1e-4 |δ_c|: the most tensile force is −3 π γ R* and the contact breaks at δ_c
    const double dc = jkr_critical_overlap(gamma, es, r_star), step = 1e-4 * std::abs(dc);
    ContactHistory h;
    double f_min = 0, last = 0;
    for (double d = 0; d < 0.05 * r_star; d += step)
      evaluate(HertzMindlinJKR{}, ss, {Vec3::UnitZ(), d, r_star, 1e-4, Vec3::Zero()}, h, 1e-6);
    for (double d = 0.05 * r_star;; d -= step) {
      const ContactResult r =
          evaluate(HertzMindlinJKR{}, ss, {Vec3::UnitZ(), d, r_star, 1e-4, Vec3::Zero()}, h, 1e-6);
      if (!r.active) break;
      f_min = std::min(f_min, r.normal_force_n);
      last = d;
    }
    cases.push_back({"jkr_pull_off_force_quasi_static", -3.0 * pgr, f_min, 1e-6, "N"});
    cases.push_back({"jkr_snap_off_overlap_quasi_static", dc, last, 2e-4, "m"});
  }

  // Time step
  const double tr = rayleigh_step_s(kPaperRadius_m, kSoil.density_kg_m3, kSoil.shear_modulus_pa,
                                    kSoil.poisson_ratio);
  cases.push_back({"rayleigh_step_4mm_soil", 0.533e-3, tr, 1e-3, "s"});
  const double m = sphere_mass_kg(kSoil, kPaperRadius_m);
  cases.push_back({"hertz_contact_time_soil_soil_0.5m_s", 1.29e-3,
                   hertz_contact_time_s(m / 2, r_star, es, 0.5), 5e-3, "s"});

  // Normal impacts (simulated with evaluate()) against the Hertz duration and the input e
  for (bool wall : {false, true}) {
    const std::string what = wall ? "sphere_wall" : "sphere_sphere";
    const double rs = wall ? kPaperRadius_m : r_star, ms = wall ? m : m / 2;
    const Material& other = wall ? kSteel : kSoil;
    const PairConstants elastic = make_pair_constants(kSoil, other, {1.0, 0.5, 0.0, 0.0});
    const NormalImpactResult o =
        simulate_normal_impact(kSoil, kSteel, {1.0, 0.5, 0.0, 0.0}, wall, kPaperRadius_m, 0.5, 500);
    cases.push_back(
        {"hertz_contact_time_" + what,
         2.87 * std::pow(ms * ms / (rs * elastic.e_star_pa * elastic.e_star_pa * 0.5), 0.2),
         o.contact_time_s, 0.01, "s"});
    for (double e : {0.2, 0.65}) {
      const NormalImpactResult d =
          simulate_normal_impact(kSoil, kSteel, {e, 0.5, 0.0, 0.0}, wall, kPaperRadius_m, 0.5, 500);
      cases.push_back(
          {"restitution_" + what + "_e" + (e < 0.5 ? "0.2" : "0.65"), e, d.restitution, 0.01, ""});
    }
  }

  // EEPA (dem/contact_eepa.hpp): a quasi-static load to 0.02 R* and unload through evaluate()
  // against the closed forms, and the plastic restitution of an impact.
  {
    PairProperties p{1.0, 0.36, 0.0, 0.0};
    p.law = NormalLaw::eepa;
    p.eepa.plasticity_ratio = 0.5;
    p.eepa.pulloff_force_n = -1e-4;
    p.eepa.surface_energy_j_m2 = 2.0;
    const PairConstants pe = make_pair_constants(kSoil, kSoil, p);
    const EepaLaw law = eepa_law(pe, r_star);
    const double dmax = 0.02 * r_star;
    const int steps = 20000;
    ContactHistory h;
    auto f_at = [&](double d) {
      return evaluate(HertzMindlinEEPA{}, pe, {Vec3::UnitZ(), d, r_star, 1e-4, Vec3::Zero()}, h,
                      1e-6)
          .normal_force_n;
    };
    double w = 0, f_prev = law.f0_n, f_min = 0;
    for (int i = 1; i <= steps; ++i) {
      const double f = f_at(dmax * i / steps);
      w += 0.5 * (f + f_prev) * dmax / steps;
      f_prev = f;
    }
    cases.push_back({"eepa_loading_force_at_0.02_r_star", law.f0_n + law.k1 * std::pow(dmax, 1.5),
                     f_prev, 1e-12, "N"});
    for (int i = steps - 1; i >= 0; --i) {
      const double f = i > 0 ? f_at(dmax * i / steps) : law.f0_n;
      w -= 0.5 * (f + f_prev) * dmax / steps;
      f_min = std::min(f_min, f);
      f_prev = f;
    }
    cases.push_back({"eepa_cycle_dissipated_work",
                     eepa_loading_work_j(law, dmax) - eepa_unloading_work_j(law, dmax), w, 1e-5,
                     "J"});
    cases.push_back({"eepa_pull_off_f0_minus_1.5_pi_gamma_a", eepa_min_force_n(law, dmax), f_min,
                     2e-4, "N"});  // sampled every δmax/20000
    // f0 = Δγ = 0: e² = [1 − λp^(5/3) − (5/2) λp (1 − λp^(2/3))] / (1 − λp) = 0.4449 at λp = 0.5
    p.eepa.pulloff_force_n = 0;
    p.eepa.surface_energy_j_m2 = 0;
    const double lp = 0.5;
    const double e = std::sqrt(
        (1 - std::pow(lp, 5.0 / 3.0) - 2.5 * lp * (1 - std::pow(lp, 2.0 / 3.0))) / (1 - lp));
    cases.push_back(
        {"eepa_plastic_restitution_lambda_0.5", e,
         simulate_normal_impact(kSoil, kSoil, p, false, kPaperRadius_m, 0.5, 500).restitution, 0.01,
         ""});
  }

  // Sliding on an incline: acceleration g (sin θ − μs cos θ) above tan θ = μs, none below
  {
    const double theta = std::atan(st.mu_s) + 0.05;
    cases.push_back({"incline_sliding_acceleration",
                     kGravity_m_s2 * (std::sin(theta) - st.mu_s * std::cos(theta)),
                     incline_acceleration(st, theta, 0.2), 0.01, "m/s2"});
    cases.push_back({"incline_sticks_below_tan_theta_mu", 0.0,
                     incline_acceleration(st, std::atan(st.mu_s) - 0.05, 0.2), 1e-6, "m/s2"});
  }
  // Every rolling law stops a sphere rolling on a plane at t = 1.4 v0 / (μr g): the constant
  // forms from the start, sds once its spring reached the plastic limit (after ~1e-2 rad).
  for (const auto& [model, label] :
       {std::pair{RollingModel::edem, "edem"}, std::pair{RollingModel::cdt, "cdt"},
        std::pair{RollingModel::cdt_limited, "cdt_limited"}, std::pair{RollingModel::sds, "sds"}}) {
    PairConstants pc = st;
    pc.rolling = model;
    cases.push_back({std::string("rolling_stop_time_") + label,
                     1.4 * 0.1 / (pc.mu_r * kGravity_m_s2), rolling_stop_time_s(pc, 0.1), 0.01,
                     "s"});
  }

  // A sphere swept across a flat mesh of many triangles: one contact, normal +z, constant overlap
  {
    const FlatMeshSweep s = flat_mesh_sweep();
    cases.push_back({"flat_mesh_max_contacts", 1.0, static_cast<double>(s.max_contacts), 0.0, ""});
    cases.push_back({"flat_mesh_min_contacts", 1.0, static_cast<double>(s.min_contacts), 0.0, ""});
    cases.push_back({"flat_mesh_normal_deviation", 0.0, s.max_normal_error, 1e-12, ""});
  }
  return cases;
}

}  // namespace auger::dem
