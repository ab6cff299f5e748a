// The contact laws integrated in small velocity-Verlet loops against closed forms
// (PHYSICS.md "Hertz–Mindlin" tests): normal impact duration and restitution, the sliding
// threshold on an incline, and a sphere rolling to rest under the type-A rolling torque.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dem/contact.hpp"
#include "dem/time_step.hpp"

namespace auger::dem {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kGravity_m_s2 = 9.81;
constexpr double kRadius_m = 0.004;  // the seed paper's soil spheres

Material soil() { return {"soil", 1.0e6, 0.35, 1570}; }
Material steel() { return {"steel", 7.94e10, 0.30, 7850}; }
double sphere_mass_kg(double r) { return soil().density_kg_m3 * 4.0 / 3.0 * kPi * r * r * r; }

struct ImpactOutcome {
  double contact_time_s, restitution;
};

// Head-on impact along x. Two equal free spheres (`wall` false) or one sphere on a fixed plane
// (`wall` true). Velocity Verlet with the force evaluated at the half-step velocity; contact
// start and end times are interpolated linearly on δ.
ImpactOutcome impact(const PairConstants& pc, bool wall, double speed_m_s,
                     double steps_per_contact) {
  const double m = sphere_mass_kg(kRadius_m);
  const double r_star = wall ? kRadius_m : kRadius_m / 2;
  const double m_star = wall ? m : m / 2;
  const double tc = hertz_contact_time_s(m_star, r_star, pc.e_star_pa, speed_m_s);
  const double dt = tc / steps_per_contact;
  // i at x_i moving towards −x; j (sphere at x = 0 moving +x, or the wall plane at x = 0).
  const double gap0 = 1e-3 * kRadius_m;
  double xi = (wall ? kRadius_m : 2 * kRadius_m) + gap0, xj = 0;
  double vi = wall ? -speed_m_s : -speed_m_s / 2, vj = wall ? 0 : speed_m_s / 2;
  ContactHistory h;
  auto overlap = [&] { return (wall ? kRadius_m : 2 * kRadius_m) - (xi - xj); };
  auto force = [&](double v_i, double v_j) {
    ContactGeometry g{Vec3::UnitX(), overlap(), r_star, m_star, Vec3(v_i - v_j, 0, 0)};
    return evaluate(HertzMindlin{}, pc, g, h, dt).force_on_i.x();
  };
  double t = 0, t_start = -1, t_end = -1, f = force(vi, vj);
  double v_rel_before = vi - vj;
  for (int step = 0; step < 100 * steps_per_contact && t_end < 0; ++step) {
    const double d_old = overlap();
    // velocity Verlet: half kick, drift, force at the new position and half-step velocity, kick
    vi += 0.5 * dt * f / m;
    if (!wall) vj -= 0.5 * dt * f / m;
    xi += dt * vi;
    if (!wall) xj += dt * vj;
    f = force(vi, vj);
    vi += 0.5 * dt * f / m;
    if (!wall) vj -= 0.5 * dt * f / m;
    const double d_new = overlap();
    if (t_start < 0 && d_old < 0 && d_new >= 0) t_start = t + dt * (-d_old) / (d_new - d_old);
    if (t_start >= 0 && d_old >= 0 && d_new < 0) t_end = t + dt * d_old / (d_old - d_new);
    t += dt;
  }
  return {t_end - t_start, -(vi - vj) / v_rel_before};
}

PairConstants hertz_pair(const Material& a, const Material& b, double restitution) {
  return make_pair_constants(a, b, {restitution, 0.5, 0.0, 0.0});
}

TEST(NormalImpact, ElasticContactTimeIsHertz) {
  for (bool wall : {false, true}) {
    for (double v : {0.1, 0.5, 2.0}) {
      const PairConstants pc = hertz_pair(soil(), wall ? steel() : soil(), 1.0);
      const double m = sphere_mass_kg(kRadius_m);
      const double r_star = wall ? kRadius_m : kRadius_m / 2, m_star = wall ? m : m / 2;
      const ImpactOutcome o = impact(pc, wall, v, 1000);
      // PHYSICS.md's rounded form 2.87 (m*² / (R* E*² v))^(1/5)
      const double tc =
          2.87 * std::pow(m_star * m_star / (r_star * pc.e_star_pa * pc.e_star_pa * v), 0.2);
      EXPECT_NEAR(o.contact_time_s / tc, 1.0, 0.01) << "wall " << wall << " v " << v;
      EXPECT_NEAR(o.contact_time_s / hertz_contact_time_s(m_star, r_star, pc.e_star_pa, v), 1.0,
                  2e-3);
      EXPECT_NEAR(o.restitution, 1.0, 1e-3);
    }
  }
}

TEST(NormalImpact, RestitutionEqualsTheInputCoefficient) {
  // The viscoelastic damping of PHYSICS.md gives a velocity-independent restitution equal to e.
  for (bool wall : {false, true}) {
    for (double e : {0.2, 0.4, 0.65, 0.9}) {
      for (double v : {0.2, 1.0}) {
        const ImpactOutcome o =
            impact(hertz_pair(soil(), wall ? steel() : soil(), e), wall, v, 1000);
        EXPECT_NEAR(o.restitution / e, 1.0, 0.01) << "wall " << wall << " e " << e << " v " << v;
      }
    }
  }
}

TEST(NormalImpact, NearlyElasticContactTimeStaysHertz) {
  // Damping lengthens the contact (about 5 % at e = 0.65); at e = 0.95 it is within 1 %.
  const PairConstants pc = hertz_pair(soil(), soil(), 0.95);
  const double m = sphere_mass_kg(kRadius_m);
  const ImpactOutcome o = impact(pc, false, 0.5, 1000);
  EXPECT_NEAR(o.contact_time_s / hertz_contact_time_s(m / 2, kRadius_m / 2, pc.e_star_pa, 0.5), 1.0,
              0.01);
  EXPECT_GT(impact(hertz_pair(soil(), soil(), 0.65), false, 0.5, 1000).contact_time_s,
            o.contact_time_s);
}

// A block (a sphere that cannot rotate) resting on a plane tilted by θ: gravity in the plane's
// frame is g (sin θ, 0, −cos θ). It must stick for tan θ < μs and slide with acceleration
// g (sin θ − μs cos θ) above.
struct InclineOutcome {
  double displacement_m, speed_m_s;          // at the end
  double mid_displacement_m, mid_speed_m_s;  // at half time
};
InclineOutcome incline(const PairConstants& pc, double theta, double duration_s) {
  const double m = sphere_mass_kg(kRadius_m);
  const double dt = 0.05 * rayleigh_step_s(kRadius_m, soil().density_kg_m3, soil().shear_modulus_pa,
                                           soil().poisson_ratio);
  const Vec3 g(kGravity_m_s2 * std::sin(theta), 0, -kGravity_m_s2 * std::cos(theta));
  // start at the static overlap of the normal load: (4/3) E* sqrt(R) δ^(3/2) = m g cos θ
  const double delta0 = std::pow(
      m * kGravity_m_s2 * std::cos(theta) / (4.0 / 3.0 * pc.e_star_pa * std::sqrt(kRadius_m)),
      2.0 / 3.0);
  Vec3 x(0, 0, kRadius_m - delta0), v = Vec3::Zero();
  ContactHistory h;
  auto force = [&](const Vec3& vel) {
    ContactGeometry geo{Vec3::UnitZ(), kRadius_m - x.z(), kRadius_m, m, vel};
    return Vec3(evaluate(HertzMindlin{}, pc, geo, h, dt).force_on_i + m * g);
  };
  Vec3 f = force(v);
  InclineOutcome out{};
  const int steps = static_cast<int>(std::lround(duration_s / dt));
  for (int s = 1; s <= steps; ++s) {
    v += 0.5 * dt * f / m;
    x += dt * v;
    f = force(v);
    v += 0.5 * dt * f / m;
    if (s == steps / 2) out.mid_displacement_m = x.x(), out.mid_speed_m_s = v.x();
  }
  out.displacement_m = x.x();
  out.speed_m_s = v.x();
  return out;
}

TEST(Incline, StartsSlidingAtTanThetaEqualsMu) {
  const double mu = 0.5;
  const PairConstants pc = make_pair_constants(soil(), steel(), {0.2, mu, 0.0, 0.0});
  const double theta_c = std::atan(mu);
  const double duration_s = 0.2;
  // Just below: it sticks. Released at once, the Mindlin spring overshoots and slips a few
  // micrometres, then holds: no speed and no further displacement in the second half.
  const InclineOutcome stick = incline(pc, theta_c - 0.01, duration_s);
  EXPECT_LT(std::abs(stick.displacement_m), 1e-4);
  EXPECT_LT(std::abs(stick.speed_m_s), 1e-6);
  EXPECT_LT(std::abs(stick.displacement_m - stick.mid_displacement_m), 1e-7);
  // Just above: it slides with the Coulomb acceleration (measured over the second half, after
  // the spring has loaded up to the limit).
  for (double theta : {theta_c + 0.01, theta_c + 0.2}) {
    const InclineOutcome slide = incline(pc, theta, duration_s);
    const double a = kGravity_m_s2 * (std::sin(theta) - mu * std::cos(theta));
    const double half_s = 0.5 * duration_s;
    EXPECT_NEAR((slide.speed_m_s - slide.mid_speed_m_s) / (a * half_s), 1.0, 0.01) << theta;
    const double dx = slide.displacement_m - slide.mid_displacement_m;
    EXPECT_NEAR(dx / (slide.mid_speed_m_s * half_s + 0.5 * a * half_s * half_s), 1.0, 0.01)
        << theta;
  }
}

// A sphere rolling on a plane with the type-A torque τ = −μr F_n R ω̂. Rolling without slip,
// (m + I/R²) dv/dt = −μr m g, so it stops after t = v0 (1 + I/(m R²)) / (μr g) = 1.4 v0 / (μr g).
TEST(Rolling, TypeATorqueStopsARollingSphereOnTime) {
  const double mu_r = 0.05, v0 = 0.1;
  const PairConstants pc = make_pair_constants(soil(), steel(), {0.2, 0.5, mu_r, 0.0});
  const double m = sphere_mass_kg(kRadius_m), inertia = 0.4 * m * kRadius_m * kRadius_m;
  const double dt = 0.1 * rayleigh_step_s(kRadius_m, soil().density_kg_m3, soil().shear_modulus_pa,
                                          soil().poisson_ratio);
  const double delta0 =
      std::pow(m * kGravity_m_s2 / (4.0 / 3.0 * pc.e_star_pa * std::sqrt(kRadius_m)), 2.0 / 3.0);
  Vec3 x(0, 0, kRadius_m - delta0), v(v0, 0, 0),
      w(0, v0 / kRadius_m, 0);  // ω × (−R z) = v: rolling
  ContactHistory h;
  const Vec3 n = Vec3::UnitZ();
  auto accel = [&](Vec3& f, Vec3& tq) {
    const double delta = kRadius_m - x.z();
    const Vec3 lever = -(kRadius_m - delta) * n;  // centre → contact point
    ContactGeometry geo{n, delta, kRadius_m, m, v + w.cross(lever)};
    const ContactResult r = evaluate(HertzMindlin{}, pc, geo, h, dt);
    f = r.force_on_i + Vec3(0, 0, -m * kGravity_m_s2);
    tq = lever.cross(r.force_on_i) + rolling_torque(pc.mu_r, r.rolling_limit_n, lever.norm(), w);
  };
  Vec3 f, tq;
  accel(f, tq);
  const double t_expected = 1.4 * v0 / (mu_r * kGravity_m_s2);
  double t = 0, t_stop = -1;
  while (t < 2 * t_expected) {
    v += 0.5 * dt * f / m;
    w += 0.5 * dt * tq / inertia;
    x += dt * v;
    accel(f, tq);
    v += 0.5 * dt * f / m;
    w += 0.5 * dt * tq / inertia;
    t += dt;
    if (t_stop < 0 && v.x() <= 0) t_stop = t;
  }
  EXPECT_NEAR(t_stop / t_expected, 1.0, 0.01);
  // at rest afterwards: the constant torque chatters about ω = 0 but cannot drive it
  EXPECT_LT(std::abs(v.x()), 1e-3 * v0);
}

}  // namespace
}  // namespace auger::dem
