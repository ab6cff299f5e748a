#pragma once
// Contact laws (PHYSICS.md "Hertz–Mindlin", "Hertz–Mindlin with JKR"); decisions in
// dem/CONTACT_LAWS.md.
//
// Composition in the style of LAMMPS GRANULAR: the kinematics of one contact are computed once
// (normal and tangential relative velocity), then four small pieces are applied in order:
//   normal (HertzNormal | JkrNormal | EepaNormal) → damping (ViscoelasticDamping) →
//   tangential (MindlinTangential, Coulomb-limited, with history) → rolling (rolling_torque).
// The pieces are value types; a model is a struct naming them. `with_contact_model` is the one
// place a pair's model is chosen from its flags (a branch, nothing virtual per contact):
// `evaluate_pair`, which the engine calls per contact, and `model_for` (tests and tools) are built
// on it.
//
// Every piece works with the contact radius a: Hertz and EEPA a = sqrt(R* δ), JKR a from the
// stable branch of δ(a). Then S_n = 2 E* a and S_t = 8 G* a in compression and in tension alike.
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string_view>
#include <variant>

#include "dem/contact_eepa.hpp"
#include "dem/contact_jkr.hpp"
#include "dem/materials.hpp"

namespace auger::dem {

using Vec3 = Eigen::Vector3d;

/// Per-pair state carried from step to step (stored beside the neighbour pair).
struct ContactHistory {
  Vec3 xi = Vec3::Zero();  // accumulated tangential displacement ξ, m
  Vec3 roll_rad =
      Vec3::Zero();  // rolling_model sds: accumulated relative rolling rotation θ_r, rad
  double contact_radius_m = 0;  // JKR: last contact radius (Newton's start), m
  double max_overlap_m = 0;     // EEPA: largest overlap δmax since the contact formed, m
  bool touching = false;        // JKR, EEPA: the contact has formed and not yet broken
  // The bytes after `touching` up to the 8-byte alignment, as a zeroed member: a history is
  // compared with a fresh one byte for byte (Simulation::set_wall_history), so no byte may be
  // left uninitialised.
  char padding_[7] = {};
};
static_assert(sizeof(ContactHistory) == 72,
              "ContactHistory: the explicit padding must fill it to 72 bytes");

/// Filled by the caller per pair per step.
struct ContactGeometry {
  Vec3 n;                      // unit normal pointing from j (or the wall) to i
  double overlap_m;            // δ = r_i + r_j − distance (> 0 overlapping, < 0 separated)
  double r_star_m, m_star_kg;  // effective radius and mass (wall: R and m of the particle/clump)
  Vec3 v_rel;                  // velocity of i's contact point minus j's (incl. ω × r terms)
};

struct ContactResult {
  bool active = false;             // false: no force (separated beyond range or not yet touching)
  Vec3 force_on_i = Vec3::Zero();  // normal + damping + tangential force on i; j gets −force_on_i
  double normal_force_n = 0;       // signed normal force incl. damping (> 0 repulsive)
  /// The normal load that limits friction: |F_n,elastic + 2 F_pulloff| with F_pulloff = 3 π γ R*
  /// for JKR (LAMMPS's rule) and 0 for Hertz–Mindlin, i.e. the elastic Hertz force there.
  /// Used for the Coulomb cap μs·limit and by rolling_torque (μr·limit·R_i).
  double rolling_limit_n = 0;
  double contact_radius_m = 0;  // a (Hertz: sqrt(R* δ)); for output and wear
};

// ------------------------------------------------------------------ shared kinematics
/// Relative velocity split once per contact: v_n = v_rel·n (< 0 approaching), v_t = v_rel − v_n n.
struct ContactKinematics {
  double v_n;
  Vec3 v_t;
  static ContactKinematics of(const ContactGeometry& g) {
    const double vn = g.v_rel.dot(g.n);
    return {vn, g.v_rel - vn * g.n};
  }
};

/// What the normal piece decides: whether there is a force, the contact radius and the elastic
/// normal force.
struct NormalState {
  bool active = false;
  double contact_radius_m = 0;
  double elastic_force_n = 0;  // > 0 repulsive
  double pulloff_force_n = 0;  // 3 π γ R* for JKR, −(the contact's pull-off) for EEPA, 0 otherwise
};

// ------------------------------------------------------------------ normal pieces
/// Hertz: F_n = (4/3) E* sqrt(R*) δ^(3/2) for δ > 0, no force otherwise.
struct HertzNormal {
  NormalState operator()(const PairConstants& pc, const ContactGeometry& g,
                         ContactHistory& h) const {
    NormalState s;
    if (!(g.overlap_m > 0)) {
      h.touching = false;
      return s;
    }
    h.touching = true;
    const double a = std::sqrt(g.r_star_m * g.overlap_m);
    s.active = true;
    s.contact_radius_m = a;
    // (4/3) E* sqrt(R*) δ^(3/2) = (4/3) E* a δ
    s.elastic_force_n = 4.0 / 3.0 * pc.e_star_pa * a * g.overlap_m;
    return s;
  }
};

/// JKR: the contact forms at δ ≥ 0 and holds in tension down to δ_c < 0; a(δ) on the stable
/// branch, started from the previous step's radius. Needs PairConstants from
/// make_pair_constants (jkr_c, jkr_break_cube).
struct JkrNormal {
  NormalState operator()(const PairConstants& pc, const ContactGeometry& g,
                         ContactHistory& h) const {
    NormalState s;
    const double rs = g.r_star_m, d = g.overlap_m;
    if (!h.touching) {
      if (!(d >= 0)) return s;  // approaching: no force until the surfaces touch
      h.touching = true;
      h.contact_radius_m = 0;  // fresh contact: Newton starts from its upper bound
    } else if (d < 0 && d * d * d < pc.jkr_break_cube * rs) {  // δ < δ_c = k R*^(1/3)
      h.touching = false;                                      // broken: pulled apart beyond δ_c
      h.contact_radius_m = 0;
      return s;
    }
    const double a = jkr_contact_radius_from_c(d, pc.jkr_c, rs, h.contact_radius_m);
    h.contact_radius_m = a;
    s.active = true;
    s.contact_radius_m = a;
    // F(a) = −4 sqrt(π γ E*) a^(3/2) + (4 E* / (3 R*)) a³, with sqrt(π γ E*) = c E*
    s.elastic_force_n = pc.e_star_pa * a * (4.0 / 3.0 * a * a / rs - 4.0 * pc.jkr_c * std::sqrt(a));
    s.pulloff_force_n = 3.0 * std::numbers::pi * pc.gamma_j_m2 * rs;
    return s;
  }
};

/// The EEPA constants of one contact of an EEPA pair at effective radius R*.
inline EepaLaw eepa_law(const PairConstants& pc, double r_star_m) {
  EepaLaw law;
  law.n = pc.eepa_n;
  law.chi = pc.eepa_chi;
  law.f0_n = pc.eepa_f0_n;
  law.gamma_j_m2 = pc.eepa_gamma_j_m2;
  law.lambda_p = pc.eepa_lambda_p;
  law.r_star_m = r_star_m;
  law.k1 = eepa_loading_stiffness(pc.e_star_pa, law.n, r_star_m);
  return law;
}

/// EEPA (dem/contact_eepa.hpp): acts while δ > 0 and keeps the largest overlap δmax in the
/// history; the contact and δmax end when δ ≤ 0 (the adhesive branch ends at δ = 0).
/// a = sqrt(R* δ); the friction limit uses pulloff_force_n = −(most tensile force the contact
/// can transmit at its δmax), as JKR's 3 π γ R* (dem/CONTACT_LAWS.md, EEPA decision 4).
struct EepaNormal {
  NormalState operator()(const PairConstants& pc, const ContactGeometry& g,
                         ContactHistory& h) const {
    NormalState s;
    const double d = g.overlap_m;
    if (!(d > 0)) {
      h.touching = false;
      h.max_overlap_m = 0;
      return s;
    }
    h.touching = true;
    const double rs = g.r_star_m;
    const EepaLaw law = eepa_law(pc, rs);
    h.max_overlap_m = std::max(h.max_overlap_m, d);
    // The branches of δmax (dem/contact_eepa.hpp, tested against the closed forms there).
    const EepaBranches b = eepa_branches(law, h.max_overlap_m);
    s.elastic_force_n = eepa_force_n(law, d, h.max_overlap_m, b);
    s.active = true;
    s.contact_radius_m = std::sqrt(rs * d);
    s.pulloff_force_n = -b.pulloff_n;
    return s;
  }
};

// ------------------------------------------------------------------ damping piece
/// Viscoelastic damping of EDEM/LIGGGHTS Hertz–Mindlin: c = 2 sqrt(5/6) (−β) sqrt(S m*), with
/// S = S_n = 2 E* a (normal) or S_t = 8 G* a (tangential). With this β the normal impact
/// restitution equals e (tests/dem/test_contact_impact.cpp).
/// Both coefficients come from one square root: c_t = c_n sqrt(S_t / S_n) = c_n sqrt(4 G* / E*),
/// the constant ratio PairConstants::tangential_damping_ratio.
struct ViscoelasticDamping {
  double normal_coefficient(const PairConstants& pc, double a, double m_star) const {
    return pc.damping_factor * std::sqrt(2.0 * pc.e_star_pa * a * m_star);
  }
  /// c_t from the contact's c_n (no second square root).
  double tangential_from_normal(const PairConstants& pc, double c_n) const {
    return c_n * pc.tangential_damping_ratio;
  }
  double tangential_coefficient(const PairConstants& pc, double a, double m_star) const {
    return tangential_from_normal(pc, normal_coefficient(pc, a, m_star));
  }
};

// ------------------------------------------------------------------ tangential piece
/// Mindlin no-slip spring with history and the Coulomb limit.
/// Per step: ξ is rotated into the current tangent plane keeping its length (LAMMPS), then
/// ξ += v_t dt. Trial force F_t = −S_t ξ − c_t v_t. If the spring alone exceeds the limit
/// (sliding), ξ is rescaled so that |S_t ξ| = μs·limit and F_t = −S_t ξ (damping is dropped
/// while sliding, as in LIGGGHTS); if only spring + damping exceed it, F_t is capped and ξ kept.
/// So |F_t| ≤ μs·limit always. With `pairs.<name>.tangential_cap = "spring"` (LIGGGHTS 3.8's
/// `tangential history`) that last cap is not applied: spring + damping may exceed μs·limit while
/// the spring alone is below it (dem/CONTACT_LAWS.md "Coulomb cap").
struct MindlinTangential {
  Vec3 operator()(const PairConstants& pc, const ContactGeometry& g, const ContactKinematics& k,
                  double a, double limit_n, double c_t, ContactHistory& h, double dt_s) const {
    // Rotate ξ into the tangent plane and restore its length (the pair turned as a whole).
    const double len2 = h.xi.squaredNorm();
    if (len2 > 0) {
      h.xi -= h.xi.dot(g.n) * g.n;
      const double new2 = h.xi.squaredNorm();
      if (new2 > 0) h.xi *= std::sqrt(len2 / new2);
    }
    h.xi += k.v_t * dt_s;
    const double s_t = 8.0 * pc.g_star_pa * a;
    const Vec3 spring = -s_t * h.xi;
    const double cap = pc.mu_s * limit_n;
    const double spring2 = spring.squaredNorm();
    if (spring2 > cap * cap) {
      // Sliding: put the spring on the limit.
      const double scale = cap / std::sqrt(spring2);
      h.xi *= scale;
      return spring * scale;
    }
    Vec3 f = spring - c_t * k.v_t;
    if (pc.cap_spring_only) return f;
    const double f2 = f.squaredNorm();
    if (f2 > cap * cap) f *= cap / std::sqrt(f2);
    return f;
  }
};

// ------------------------------------------------------------------ models
template <class Normal>
struct ContactModel {
  Normal normal;
  ViscoelasticDamping damping;
  MindlinTangential tangential;
};

/// Soil–steel and the non-cohesive default.
struct HertzMindlin : ContactModel<HertzNormal> {
  static constexpr std::string_view name = "hertz_mindlin";
};
/// Soil–soil with cohesion.
struct HertzMindlinJKR : ContactModel<JkrNormal> {
  static constexpr std::string_view name = "hertz_mindlin_jkr";
};
/// Elasto-plastic adhesive soil (EEPA normal, Mindlin tangential with the multiplier η).
struct HertzMindlinEEPA : ContactModel<EepaNormal> {
  static constexpr std::string_view name = "eepa_mindlin";
};
/// The contact model of a pair, chosen from PairConstants::eepa and ::jkr (EEPA first, then JKR,
/// else Hertz–Mindlin): returns f(model) for a value of HertzMindlinEEPA, HertzMindlinJKR or
/// HertzMindlin. The only place the choice is written; a predictable branch, so the per-contact
/// call (`evaluate_pair`) costs no std::visit or virtual call.
template <class F>
inline auto with_contact_model(const PairConstants& pc, F&& f) {
  if (pc.eepa) [[unlikely]]
    return f(HertzMindlinEEPA{});
  return pc.jkr ? f(HertzMindlinJKR{}) : f(HertzMindlin{});
}

/// The model of a pair as a value (tests and tools), as with_contact_model picks it.
using ContactModelVariant = std::variant<HertzMindlin, HertzMindlinJKR, HertzMindlinEEPA>;
inline ContactModelVariant model_for(const PairConstants& pc) {
  return with_contact_model(pc, [](const auto& model) -> ContactModelVariant { return model; });
}

/// Evaluate one contact and update its history (see the pieces above). `dt_s` is the step.
/// When inactive the tangential history is cleared.
template <class Model>
inline ContactResult evaluate(const Model& model, const PairConstants& pc, const ContactGeometry& g,
                              ContactHistory& h, double dt_s) {
  ContactResult r;
  const NormalState ns = model.normal(pc, g, h);
  if (!ns.active) {
    h.xi.setZero();
    h.roll_rad.setZero();
    return r;
  }
  const ContactKinematics k = ContactKinematics::of(g);
  const double a = ns.contact_radius_m;
  // Normal damping opposes the normal relative velocity: on i, −c_n v_n along n.
  const double c_n = model.damping.normal_coefficient(pc, a, g.m_star_kg);
  const double fn = ns.elastic_force_n - c_n * k.v_n;
  const double limit = std::abs(ns.elastic_force_n + 2.0 * ns.pulloff_force_n);
  const double c_t = model.damping.tangential_from_normal(pc, c_n);
  const Vec3 ft = model.tangential(pc, g, k, a, limit, c_t, h, dt_s);
  r.active = true;
  r.force_on_i = fn * g.n + ft;
  r.normal_force_n = fn;
  r.rolling_limit_n = limit;
  r.contact_radius_m = a;
  return r;
}

/// Evaluate one contact with the pair's own model (with_contact_model): what the engine calls per
/// sphere-sphere and sphere-wall contact.
inline ContactResult evaluate_pair(const PairConstants& pc, const ContactGeometry& g,
                                   ContactHistory& h, double dt_s) {
  return with_contact_model(pc, [&](const auto& model) { return evaluate(model, pc, g, h, dt_s); });
}

/// Angular speed below which the rolling direction is undefined and no torque is applied, rad/s.
inline constexpr double kRollingTinyAngularSpeed_rad_s = 1e-12;

/// Rolling resistance, constant directional torque (EDEM type A): τ = −μr |F_n| R_i ω̂_i, with
/// R_i (`lever_m`) the distance from the contact point to i's centre of mass and ω̂_i the unit
/// angular velocity of i; zero when |ω| is below kRollingTinyAngularSpeed_rad_s. Torque on i.
inline Vec3 rolling_torque(double mu_r, double rolling_limit_n, double lever_m, const Vec3& omega) {
  const double w = omega.norm();
  if (!(w > kRollingTinyAngularSpeed_rad_s)) return Vec3::Zero();
  return (-mu_r * rolling_limit_n * lever_m / w) * omega;
}

/// Viscous damping ratio η_r of the sds rolling dashpot, c_r = η_r · 2 sqrt(I_r k_r)
/// (dem/CONTACT_LAWS.md "Rolling resistance": the value is ours, inside Ai et al.'s 0–1 range).
inline constexpr double kRollingDampingRatio = 0.3;
/// Ai et al. (2011) rolling stiffness factor: k_r = 2.25 k_n μr² R*².
inline constexpr double kRollingStiffnessFactor = 2.25;

/// What the rolling laws need of one contact besides the normal result (filled by the caller).
struct RollingContact {
  Vec3 n;                       // unit normal from j (or the wall) to i
  Vec3 omega_i, omega_j;        // angular velocities; for a wall ω_j is the wall's (planes: 0)
  double lever_i_m, lever_j_m;  // contact point → centre of mass of i, j (edem, sds)
  double r_star_m;              // effective radius R* (a wall: R_i)
  double overlap_m;             // δ (cdt's elastic k_n δ)
  double mass_i_kg, mass_j_kg;  // body masses (sds inertia about the contact; a wall: unused)
  double inv_inertia_i, inv_inertia_j;  // 1/I of the bodies, 1/(kg m²); a wall: 0
  bool wall;
};

struct RollingTorques {
  Vec3 on_i = Vec3::Zero(), on_j = Vec3::Zero();
};

/// The rolling torques of one contact under the pair's rolling_model (dem/CONTACT_LAWS.md
/// "Rolling resistance"). `r` is the contact's evaluate() result; `h` its history (sds keeps
/// θ_r there). Every form but edem applies equal and opposite torques (angular momentum kept).
/// - edem: −μr F R_i ω̂_i on i and −μr F R_j ω̂_j on j (own ω, F = rolling_limit_n); a wall
///   gets none.
/// - cdt (LIGGGHTS 3.8): τ = μr F_H R* ω̂_rel, F_H = (4/3) E* sqrt(R*) δ^{3/2} the Hertz force,
///   ω_rel = ω_i − ω_j (walls: ω_i), then the component along n removed; −τ on i, +τ on j.
/// - cdt_limited: ω_⊥ = (ω_i − ω_j)_⊥ (walls: relative to the wall's rotation);
///   |τ| = min(μr F R*, |ω_⊥| / (Δt (1/I_i + 1/I_j))) along ω̂_⊥, F = rolling_limit_n.
/// - sds: θ_r (tangent plane, rotated with n as ξ) += ω_⊥ Δt; M = −k_r θ_r − c_r ω_⊥ with
///   k_r = 2.25 S_n μr² R*² (S_n = 2 E* a), c_r = η_r 2 sqrt(I_r k_r),
///   1/I_r = 1/(I_i + m_i l_i²) + 1/(I_j + m_j l_j²); |k_r θ_r| ≤ μr F R* (plastic: θ_r rescaled,
///   damping dropped), |M| ≤ μr F R*.
[[gnu::always_inline]] inline RollingTorques rolling_torques(const PairConstants& pc,
                                                             const RollingContact& c,
                                                             const ContactResult& r,
                                                             ContactHistory& h, double dt_s) {
  RollingTorques out;
  switch (pc.rolling) {
    case RollingModel::edem:
      out.on_i = rolling_torque(pc.mu_r, r.rolling_limit_n, c.lever_i_m, c.omega_i);
      if (!c.wall) out.on_j = rolling_torque(pc.mu_r, r.rolling_limit_n, c.lever_j_m, c.omega_j);
      return out;
    case RollingModel::cdt: {
      const Vec3 w = c.wall ? c.omega_i : Vec3(c.omega_i - c.omega_j);
      const double wm = w.norm();
      if (!(wm > kRollingTinyAngularSpeed_rad_s) || !(c.overlap_m > 0)) return out;
      const double fh =
          4.0 / 3.0 * pc.e_star_pa * std::sqrt(c.r_star_m * c.overlap_m) * c.overlap_m;
      Vec3 t = (pc.mu_r * fh * c.r_star_m / wm) * w;
      t -= t.dot(c.n) * c.n;
      out.on_i = -t;
      out.on_j = t;
      return out;
    }
    case RollingModel::cdt_limited: {
      Vec3 w = c.omega_i - c.omega_j;
      w -= w.dot(c.n) * c.n;
      const double wm = w.norm();
      if (!(wm > kRollingTinyAngularSpeed_rad_s)) return out;
      const double cap = pc.mu_r * r.rolling_limit_n * c.r_star_m;
      const double stop = wm / (dt_s * (c.inv_inertia_i + c.inv_inertia_j));
      out.on_i = (-std::min(cap, stop) / wm) * w;
      out.on_j = -out.on_i;
      return out;
    }
    case RollingModel::sds: {
      Vec3 w = c.omega_i - c.omega_j;
      w -= w.dot(c.n) * c.n;
      // Rotate θ_r into the current tangent plane keeping its length (as ξ), then integrate.
      const double len2 = h.roll_rad.squaredNorm();
      if (len2 > 0) {
        h.roll_rad -= h.roll_rad.dot(c.n) * c.n;
        const double new2 = h.roll_rad.squaredNorm();
        if (new2 > 0) h.roll_rad *= std::sqrt(len2 / new2);
      }
      h.roll_rad += w * dt_s;
      const double k_r = kRollingStiffnessFactor * 2.0 * pc.e_star_pa * r.contact_radius_m *
                         pc.mu_r * pc.mu_r * c.r_star_m * c.r_star_m;
      const double cap = pc.mu_r * r.rolling_limit_n * c.r_star_m;
      const Vec3 spring = -k_r * h.roll_rad;
      const double spring2 = spring.squaredNorm();
      Vec3 m;
      if (spring2 > cap * cap) {
        const double scale = cap / std::sqrt(spring2);
        h.roll_rad *= scale;
        m = spring * scale;
      } else {
        // I about the contact point: I + m l² of each body (a wall: infinite), as
        // 1/(I + m l²) = (1/I) / (1 + (1/I) m l²); c_r = η_r 2 sqrt(k_r I_r) with
        // I_r = 1/(1/I_i' + 1/I_j').
        const double inv_i =
            c.inv_inertia_i / (1.0 + c.inv_inertia_i * c.mass_i_kg * c.lever_i_m * c.lever_i_m);
        const double inv_j = c.wall ? 0.0
                                    : c.inv_inertia_j / (1.0 + c.inv_inertia_j * c.mass_j_kg *
                                                                   c.lever_j_m * c.lever_j_m);
        const double c_r = kRollingDampingRatio * 2.0 * std::sqrt(k_r / (inv_i + inv_j));
        m = spring - c_r * w;
        const double m2 = m.squaredNorm();
        if (m2 > cap * cap) m *= cap / std::sqrt(m2);
      }
      out.on_i = m;
      out.on_j = -m;
      return out;
    }
  }
  return out;
}

/// The separation beyond touching at which a pair still interacts: |δ_c| for JKR, 0 otherwise
/// (EEPA's adhesive branch ends at δ = 0).
/// The neighbour search must extend its cutoff by this much.
inline double interaction_range_m(const PairConstants& pc, double r_star_m) {
  if (!pc.jkr) return 0.0;
  return -jkr_critical_overlap(pc.gamma_j_m2, pc.e_star_pa, r_star_m);
}

}  // namespace auger::dem
