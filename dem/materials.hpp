#pragma once
// Materials and pair quantities (PHYSICS.md "Materials and pair quantities").
//
// A Material is what one body is made of (G, ν, ρ); PairProperties are the calibrated
// interaction parameters of one pair of materials (e, μs, μr, γ); PairConstants are derived once
// per pair (E*, G*, β, ...) and are what the contact laws read in the hot loop.
#include <string>
#include <string_view>

namespace auger {
class Config;
}

namespace auger::dem {

struct Material {
  std::string name;
  double shear_modulus_pa = 0;
  double poisson_ratio = 0;
  double density_kg_m3 = 0;
  /// E = 2 G (1 + ν) for an isotropic elastic solid.
  double youngs_modulus_pa() const { return 2.0 * shear_modulus_pa * (1.0 + poisson_ratio); }
};

/// The normal law of a pair: Hertz (JKR when γ > 0) or the elasto-plastic adhesive EEPA.
enum class NormalLaw { hertz_jkr, eepa };

/// Rolling-resistance law of a pair (dem/CONTACT_LAWS.md "Rolling resistance"; dem/contact.hpp
/// rolling_torques):
/// - edem: constant directional torque on each body against its own angular velocity,
///   −μr F R_i ω̂_i (EDEM type A as the seed paper uses it; not objective, chatters at rest);
/// - cdt: LIGGGHTS 3.8 `rolling_model cdt`: μr k_n δ R* against the relative rotation
///   ω_i − ω_j, torsion removed; on walls the particle's own ω (as LIGGGHTS);
/// - cdt_limited: cdt's torque against the relative rolling rotation (walls: relative to the
///   wall's rotation), capped so it cannot reverse that rotation within one step;
/// - sds: elastic–plastic spring–dashpot (type C, Ai et al. 2011; LAMMPS `rolling sds`).
enum class RollingModel { edem, cdt, cdt_limited, sds };
/// Where a JKR contact ends (dem/contact_jkr.hpp): EDEM's a_c, or LAMMPS's pull-off-force point.
enum class JkrBreak { edem, lammps };

/// EEPA parameters ([pairs.<name>.eepa]; dem/contact_eepa.hpp, dem/CONTACT_LAWS.md "EEPA").
struct EepaProperties {
  double plasticity_ratio = 0.5;   // λp = 1 − k1/k2 in [0, 1)
  double exponent = 1.5;           // n of the loading and unloading branches, in [1, 2]
  double adhesive_exponent = 1.5;  // χ of the adhesive branch, in [1, 5]
  double pulloff_force_n = 0;      // constant pull-off f0 ≤ 0 (attractive), N
  double surface_energy_j_m2 = 0;  // Δγ ≥ 0: f_min = f0 − (3/2) π Δγ sqrt(R* δmax)
  double loading_modulus_pa = 0;   // E_load of k1 = (4/3) E_load R*^(2−n); 0: E* of the materials
  double tangential_multiplier = 1;  // η > 0: tangential stiffness S_t = η 8 G* sqrt(R* δ)
};

struct PairProperties {
  double restitution = 1;       // e in (0, 1]
  double static_friction = 0;   // μs ≥ 0
  double rolling_friction = 0;  // μr ≥ 0 (dimensionless; its meaning depends on rolling_model)
  double surface_energy_j_m2 = 0;        // γ ≥ 0; 0: plain Hertz–Mindlin, > 0: JKR cohesion
  NormalLaw law = NormalLaw::hertz_jkr;  // eepa: surface_energy_j_m2 must be 0, `eepa` applies
  EepaProperties eepa{};
  RollingModel rolling_model = RollingModel::sds;  // the law μr belongs to
  JkrBreak jkr_break = JkrBreak::edem;             // where a JKR contact ends
  bool tangential_cap_spring = false;  // "spring": LIGGGHTS's Coulomb cap (spring alone)
};

/// Derived once per material pair; read by every contact of that pair.
struct PairConstants {
  double e_star_pa = 0;          // 1/E* = (1 − ν1²)/E1 + (1 − ν2²)/E2
  double g_star_pa = 0;          // 1/G* = 2(2 − ν1)(1 + ν1)/E1 + 2(2 − ν2)(1 + ν2)/E2
  double beta = 0;               // ln e / sqrt(ln²e + π²), ≤ 0 (0 for e = 1)
  double mu_s = 0;               // static (sliding) friction coefficient
  bool cap_spring_only = false;  // tangential_cap = "spring": only the spring is held to μs·limit
  double mu_r = 0;               // rolling friction coefficient
  RollingModel rolling = RollingModel::sds;
  double gamma_j_m2 = 0;  // surface energy (JKR)
  bool jkr = false;       // γ > 0
  /// 2 sqrt(5/6) (−β) ≥ 0: the dimensionless factor of both viscoelastic dampers, so that
  /// c = damping_factor · sqrt(S m*) (PHYSICS.md "Hertz–Mindlin").
  double damping_factor = 0;
  /// sqrt(S_t / S_n) = sqrt(4 G* / E*): c_t = c_n · this (one square root per contact).
  double tangential_damping_ratio = 0;
  // JKR constants of the hot loop (0 unless jkr; filled by make_pair_constants):
  double jkr_c = 0;           // sqrt(π γ / E*), m^(1/2): δ(a) = a²/R* − 2 c sqrt(a)
  double jkr_break_cube = 0;  // k³ with δ_c = k R*^(1/3): the contact breaks when δ³ < k³ R*
  // EEPA (law == eepa). Then e_star_pa is the loading modulus E_load (E* of the materials
  // unless eepa.loading_modulus_pa > 0) and g_star_pa carries the tangential multiplier η, so
  // damping, the Mindlin spring and the time-step rules read the EEPA contact's stiffness.
  bool eepa = false;
  double eepa_n = 1.5, eepa_chi = 1.5;  // exponents n, χ
  double eepa_f0_n = 0;                 // f0 ≤ 0, N
  double eepa_gamma_j_m2 = 0;           // Δγ, J/m²
  double eepa_lambda_p = 0;             // λp in [0, 1)
  double e_star_materials_pa = 0;  // E* of the two materials (= e_star_pa unless EEPA's E_load)
};

/// Effective moduli and damping of the pair (a, b) with the given interaction properties.
/// Throws InputError if a modulus, Poisson ratio or property is outside its physical range.
PairConstants make_pair_constants(const Material& a, const Material& b, const PairProperties& p);

/// β = ln e / sqrt(ln²e + π²) (PHYSICS.md); 0 for e = 1.
double damping_ratio_beta(double restitution);

/// [materials.<name>] of the config: shear_modulus_pa > 0, poisson_ratio in [0, 0.5],
/// density_kg_m3 > 0. InputError naming the key otherwise. When there is no such section the
/// error names `referenced_by` (the key that chose the name, e.g. "bed.material") and lists
/// the sections that exist.
Material read_material(const Config& cfg, std::string_view name,
                       std::string_view referenced_by = {});
/// [pairs.<pair>] of the config ("soil_soil", "soil_steel"): restitution in (0, 1],
/// static_friction ≥ 0, rolling_friction ≥ 0, rolling_model "edem", "cdt", "cdt_limited" or
/// "sds", surface_energy_j_m2 ≥ 0, model "hertz_jkr" or
/// "eepa" (then [pairs.<pair>.eepa] is read and surface_energy_j_m2 must be 0).
PairProperties read_pair(const Config& cfg, std::string_view pair,
                         std::string_view referenced_by = {});

}  // namespace auger::dem
