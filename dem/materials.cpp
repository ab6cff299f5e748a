// Materials and pair quantities (PHYSICS.md "Materials and pair quantities").
#include "dem/materials.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "core/config.hpp"
#include "core/error.hpp"
#include "dem/contact_jkr.hpp"

namespace auger::dem {
namespace {

// Range of the Poisson ratio accepted for soils and metals (thermodynamics allows (−1, 0.5];
// no material of this project is auxetic).
constexpr double kPoissonMin = 0.0;
constexpr double kPoissonMax = 0.5;

void check_material(const Material& m) {
  if (!(std::isfinite(m.shear_modulus_pa) && m.shear_modulus_pa > 0) ||
      !(m.poisson_ratio >= kPoissonMin && m.poisson_ratio <= kPoissonMax) ||
      !(std::isfinite(m.density_kg_m3) && m.density_kg_m3 > 0)) {
    throw InputError(fmt::format(
        "material '{}': shear_modulus_pa = {}, poisson_ratio = {}, density_kg_m3 = {}: expected "
        "G > 0, ν in [{}, {}], ρ > 0",
        m.name, m.shear_modulus_pa, m.poisson_ratio, m.density_kg_m3, kPoissonMin, kPoissonMax));
  }
}

void check_pair(const PairProperties& p) {
  if (!(p.restitution > 0 && p.restitution <= 1) ||
      !(std::isfinite(p.static_friction) && p.static_friction >= 0) ||
      !(std::isfinite(p.rolling_friction) && p.rolling_friction >= 0) ||
      !(std::isfinite(p.surface_energy_j_m2) && p.surface_energy_j_m2 >= 0)) {
    throw InputError(fmt::format(
        "pair properties: restitution = {}, static_friction = {}, rolling_friction = {}, "
        "surface_energy_j_m2 = {}: expected e in (0, 1], μs ≥ 0, μr ≥ 0, γ ≥ 0",
        p.restitution, p.static_friction, p.rolling_friction, p.surface_energy_j_m2));
  }
}

// Accepted ranges of the EEPA parameters (Thakur et al. 2014 use n = 1 or 3/2 and χ from 1 to 5).
constexpr double kEepaMinExponent = 1.0, kEepaMaxExponent = 2.0;
constexpr double kEepaMinAdhesiveExponent = 1.0, kEepaMaxAdhesiveExponent = 5.0;

void check_eepa(const EepaProperties& e, double jkr_gamma) {
  if (!(e.plasticity_ratio >= 0 && e.plasticity_ratio < 1) ||
      !(e.exponent >= kEepaMinExponent && e.exponent <= kEepaMaxExponent) ||
      !(e.adhesive_exponent >= kEepaMinAdhesiveExponent &&
        e.adhesive_exponent <= kEepaMaxAdhesiveExponent) ||
      !(std::isfinite(e.pulloff_force_n) && e.pulloff_force_n <= 0) ||
      !(std::isfinite(e.surface_energy_j_m2) && e.surface_energy_j_m2 >= 0) ||
      !(std::isfinite(e.loading_modulus_pa) && e.loading_modulus_pa >= 0) ||
      !(std::isfinite(e.tangential_multiplier) && e.tangential_multiplier > 0) || jkr_gamma != 0) {
    throw InputError(fmt::format(
        "EEPA pair: plasticity_ratio = {}, exponent = {}, adhesive_exponent = {}, pulloff_force_n "
        "= {}, "
        "surface_energy_j_m2 = {}, loading_modulus_pa = {}, tangential_multiplier = {}, JKR "
        "surface energy = {}: "
        "expected λp in [0, 1), n in [{}, {}], χ in [{}, {}], f0 ≤ 0, Δγ ≥ 0, E_load ≥ 0, η > 0, "
        "JKR γ = 0",
        e.plasticity_ratio, e.exponent, e.adhesive_exponent, e.pulloff_force_n,
        e.surface_energy_j_m2, e.loading_modulus_pa, e.tangential_multiplier, jkr_gamma,
        kEepaMinExponent, kEepaMaxExponent, kEepaMinAdhesiveExponent, kEepaMaxAdhesiveExponent));
  }
}

// Fail unless [<section>.<name>] exists; name the key that chose it and list the choices.
void require_section(const Config& cfg, std::string_view section, std::string_view name,
                     std::string_view referenced_by) {
  const std::string key = fmt::format("{}.{}", section, name);
  if (cfg.has(key)) return;
  std::string known;
  if (const toml::table* t = cfg.table()[section].as_table()) {
    for (const auto& [k, v] : *t) known += (known.empty() ? "" : ", ") + std::string(k.str());
  }
  const std::string expected = fmt::format("the name of a [{}.*] section ({})", section, known);
  if (!referenced_by.empty() && cfg.has(referenced_by)) cfg.fail(referenced_by, expected);
  throw InputError(
      fmt::format("{}: no section [{}]: expected {}", cfg.origin(section), key, expected));
}

}  // namespace

double damping_ratio_beta(double restitution) {
  const double ln_e = std::log(restitution);
  return ln_e / std::sqrt(ln_e * ln_e + std::numbers::pi * std::numbers::pi);
}

PairConstants make_pair_constants(const Material& a, const Material& b, const PairProperties& p) {
  check_material(a);
  check_material(b);
  check_pair(p);
  const double ea = a.youngs_modulus_pa(), eb = b.youngs_modulus_pa();
  const double na = a.poisson_ratio, nb = b.poisson_ratio;
  PairConstants c;
  c.e_star_pa = 1.0 / ((1.0 - na * na) / ea + (1.0 - nb * nb) / eb);
  c.g_star_pa = 1.0 / (2.0 * (2.0 - na) * (1.0 + na) / ea + 2.0 * (2.0 - nb) * (1.0 + nb) / eb);
  c.e_star_materials_pa = c.e_star_pa;
  c.beta = damping_ratio_beta(p.restitution);
  c.mu_s = p.static_friction;
  c.cap_spring_only = p.tangential_cap_spring;
  c.mu_r = p.rolling_friction;
  c.rolling = p.rolling_model;
  c.gamma_j_m2 = p.surface_energy_j_m2;
  c.jkr = p.surface_energy_j_m2 > 0;
  c.damping_factor = -2.0 * std::sqrt(5.0 / 6.0) * c.beta;
  if (c.jkr) {
    c.jkr_c = std::sqrt(std::numbers::pi * c.gamma_j_m2 / c.e_star_pa);
    const double k =
        jkr_break_coefficient(c.gamma_j_m2, c.e_star_pa,
                              p.jkr_break == JkrBreak::lammps ? kJkrBreakLammpsU : kJkrBreakEdemU);
    c.jkr_break_cube = k * k * k;
  }
  if (p.law == NormalLaw::eepa) {
    check_eepa(p.eepa, p.surface_energy_j_m2);
    c.eepa = true;
    if (p.eepa.loading_modulus_pa > 0) c.e_star_pa = p.eepa.loading_modulus_pa;
    c.g_star_pa *= p.eepa.tangential_multiplier;
    c.eepa_n = p.eepa.exponent;
    c.eepa_chi = p.eepa.adhesive_exponent;
    c.eepa_f0_n = p.eepa.pulloff_force_n;
    c.eepa_gamma_j_m2 = p.eepa.surface_energy_j_m2;
    c.eepa_lambda_p = p.eepa.plasticity_ratio;
  }
  c.tangential_damping_ratio = std::sqrt(4.0 * c.g_star_pa / c.e_star_pa);
  return c;
}

Material read_material(const Config& cfg, std::string_view name, std::string_view referenced_by) {
  require_section(cfg, "materials", name, referenced_by);
  const std::string base = fmt::format("materials.{}.", name);
  Material m;
  m.name = std::string(name);
  m.shear_modulus_pa = cfg.positive(base + "shear_modulus_pa");
  m.poisson_ratio = cfg.number(base + "poisson_ratio", kPoissonMin, kPoissonMax);
  m.density_kg_m3 = cfg.positive(base + "density_kg_m3");
  return m;
}

PairProperties read_pair(const Config& cfg, std::string_view pair, std::string_view referenced_by) {
  require_section(cfg, "pairs", pair, referenced_by);
  const std::string base = fmt::format("pairs.{}.", pair);
  PairProperties p;
  const std::string e_key = base + "restitution";
  p.restitution = cfg.number(e_key);
  // (0, 1]: e = 0 would make β = −1 with an infinite ln e; the closed interval is refused.
  if (!(p.restitution > 0 && p.restitution <= 1)) cfg.fail(e_key, "a restitution in (0, 1]");
  p.static_friction = cfg.number(base + "static_friction", 0.0, HUGE_VAL);
  p.rolling_friction = cfg.number(base + "rolling_friction", 0.0, HUGE_VAL);
  const std::string rm = cfg.choice(base + "rolling_model", {"edem", "cdt", "cdt_limited", "sds"});
  p.rolling_model = rm == "edem"          ? RollingModel::edem
                    : rm == "cdt"         ? RollingModel::cdt
                    : rm == "cdt_limited" ? RollingModel::cdt_limited
                                          : RollingModel::sds;
  p.surface_energy_j_m2 = cfg.number(base + "surface_energy_j_m2", 0.0, HUGE_VAL);
  p.jkr_break = cfg.choice(base + "jkr_break", {"edem", "lammps"}) == "lammps" ? JkrBreak::lammps
                                                                               : JkrBreak::edem;
  p.tangential_cap_spring = cfg.choice(base + "tangential_cap", {"total", "spring"}) == "spring";
  if (cfg.choice(base + "model", {"hertz_jkr", "eepa"}) == "eepa") {
    p.law = NormalLaw::eepa;
    if (p.surface_energy_j_m2 != 0)
      cfg.fail(
          base + "surface_energy_j_m2",
          fmt::format(
              "0 with model = \"eepa\" (the EEPA surface energy is {}eepa.surface_energy_j_m2)",
              base));
    const std::string e = base + "eepa.";
    EepaProperties& q = p.eepa;
    q.plasticity_ratio = cfg.number(e + "plasticity_ratio", 0.0, HUGE_VAL);
    if (!(q.plasticity_ratio < 1))
      cfg.fail(e + "plasticity_ratio", "a plasticity ratio λp in [0, 1)");
    q.exponent = cfg.number(e + "exponent", kEepaMinExponent, kEepaMaxExponent);
    q.adhesive_exponent =
        cfg.number(e + "adhesive_exponent", kEepaMinAdhesiveExponent, kEepaMaxAdhesiveExponent);
    q.pulloff_force_n = cfg.number(e + "pulloff_force_n", -HUGE_VAL, 0.0);
    q.surface_energy_j_m2 = cfg.number(e + "surface_energy_j_m2", 0.0, HUGE_VAL);
    q.loading_modulus_pa = cfg.number(e + "loading_modulus_pa", 0.0, HUGE_VAL);
    q.tangential_multiplier = cfg.positive(e + "tangential_multiplier");
  }
  return p;
}

}  // namespace auger::dem
