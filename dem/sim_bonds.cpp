// Parallel bonds of the DEM engine (dem/simulation.hpp, dem/BONDS.md): parameters, formation,
// the per-step update in parallel over bonds, the loads added per sphere in bond order, the
// per-sphere diagnostics and the bonded step limit (block Gershgorin).
#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.hpp"
#include "dem/sim_kernels.hpp"
#include "dem/simulation.hpp"

namespace auger::dem {

// ------------------------------------------------------------------ parallel bonds
void Simulation::set_bond_parameters(const BondParameters& p) {
  auto bad = [](double v) { return !(v > 0) || !std::isfinite(v); };
  if (bad(p.normal_stiffness_pa_m) || bad(p.shear_stiffness_pa_m) || bad(p.radius_multiplier) ||
      bad(p.tensile_strength_pa) || bad(p.shear_strength_pa) || !(p.damping_ratio >= 0) ||
      !std::isfinite(p.damping_ratio) || !(p.softening_ratio >= 1) ||
      !std::isfinite(p.softening_ratio))
    throw InputError(fmt::format(
        "dem: bond parameters k̄n {} Pa/m, k̄s {} Pa/m, λ̄ {}, σ̄c {} Pa, τ̄c {} Pa, ζ {}, "
        "r_f {}: expected positive stiffnesses, multiplier and strengths, ζ ≥ 0 and "
        "r_f ≥ 1",
        p.normal_stiffness_pa_m, p.shear_stiffness_pa_m, p.radius_multiplier, p.tensile_strength_pa,
        p.shear_strength_pa, p.damping_ratio, p.softening_ratio));
  bond_params_ = p;
  bond_params_set_ = true;
}

void Simulation::set_time_step(double dt_s) {
  if (!(dt_s > 0) || !std::isfinite(dt_s))
    throw InputError(fmt::format("dem: time step {} s: expected > 0", dt_s));
  settings_.time_step_s = dt_s;
}

namespace {
/// The bond point of slots i, j (the middle of their overlap or gap, as the pair loop's contact
/// point) and the unit normal from j to i, for the step limits.
struct BondPoint {
  Vector3 point, normal;
};
BondPoint bond_point(const SphereArrays& s, int i, int j) {
  const Vector3 d = s.x[i] - s.x[j];
  const double dist = d.norm();
  const double overlap = s.radius[i] + s.radius[j] - dist;
  return {s.x[i] - (s.radius[i] - 0.5 * overlap) * d / dist, d / dist};
}

/// The order of the bond list (and the healing candidates): by (id_i, id_j).
constexpr auto by_ids = [](const auto& a, const auto& b) {
  return a.id_i != b.id_i ? a.id_i < b.id_i : a.id_j < b.id_j;
};

/// Slot of every sphere id (ids are the insertion indices 0..n-1, permuted by the re-sorts).
std::vector<int> slots_of_ids(const SphereArrays& s) {
  std::vector<int> slot(s.size(), -1);
  for (std::size_t k = 0; k < s.size(); ++k)
    slot[static_cast<std::size_t>(s.id[k])] = static_cast<int>(k);
  return slot;
}
}  // namespace

std::size_t Simulation::form_bonds(double max_gap_ratio,
                                   const std::function<bool(int, int)>& accept) {
  if (!bond_params_set_)
    throw InputError("dem: form_bonds needs the bond parameters (set_bond_parameters)");
  if (!std::isfinite(max_gap_ratio))
    throw InputError(
        fmt::format("dem: bond formation gap ratio {}: expected a finite number", max_gap_ratio));
  const int n = static_cast<int>(s_.size());
  if (n < 2) return 0;
  double r_max = 0;
  for (double r : s_.radius) r_max = std::max(r_max, r);
  // Every pair with a gap up to max_gap_ratio · min(R) lies within r_i + r_j + extra.
  const double extra = std::max(0.0, max_gap_ratio) * r_max * (1 + 1e-9) + 1e-12;
  CellGrid grid;
  grid.build(s_.x, 2 * r_max + extra);
  NeighborList near;
  near.build(s_, grid, extra);
  std::vector<std::pair<std::int64_t, std::int64_t>> have;
  have.reserve(bonds_.size());
  for (const Bond& b : bonds_)
    have.emplace_back(b.id_i, b.id_j);  // bonds_ is sorted by (id_i, id_j)
  std::vector<Bond> fresh;
  for (int a = 0; a < n; ++a) {
    for (int k = near.offsets[a]; k < near.offsets[a + 1]; ++k) {
      int i = a, j = near.partner[k];
      if (s_.id[i] > s_.id[j]) std::swap(i, j);  // the bond's side i is the lower id
      const Vector3 d = s_.x[i] - s_.x[j];
      const double dist = d.norm();
      const double gap = dist - s_.radius[i] - s_.radius[j];
      if (!bond_forms(gap, s_.radius[i], s_.radius[j], max_gap_ratio)) continue;
      if (accept && !accept(i, j)) continue;
      const std::pair<std::int64_t, std::int64_t> key{s_.id[i], s_.id[j]};
      if (std::binary_search(have.begin(), have.end(), key))
        continue;  // broken bonds never re-form
      Bond b;
      b.id_i = key.first;
      b.id_j = key.second;
      const double li = s_.radius[i] + 0.5 * gap;  // to the middle of the gap (or overlap)
      b.formed_z_m = (s_.x[i] - li * d / dist).z();
      fresh.push_back(b);
    }
  }
  const std::size_t added = fresh.size();
  bonds_.insert(bonds_.end(), fresh.begin(), fresh.end());
  std::sort(bonds_.begin(), bonds_.end(), by_ids);
  bond_index_valid_ = false;
  return added;
}

void Simulation::ensure_bond_index() {
  if (bond_index_valid_) return;
  const std::vector<int> slot = slots_of_ids(s_);
  const std::size_t nb = bonds_.size(), n = s_.size();
  bond_slots_.resize(nb);
  bond_of_slot_start_.assign(n + 1, 0);
  for (std::size_t b = 0; b < nb; ++b) {
    bond_slots_[b] = {slot[static_cast<std::size_t>(bonds_[b].id_i)],
                      slot[static_cast<std::size_t>(bonds_[b].id_j)]};
    if (!bonds_[b].state.intact) continue;
    ++bond_of_slot_start_[static_cast<std::size_t>(bond_slots_[b].i) + 1];
    ++bond_of_slot_start_[static_cast<std::size_t>(bond_slots_[b].j) + 1];
  }
  for (std::size_t k = 0; k < n; ++k) bond_of_slot_start_[k + 1] += bond_of_slot_start_[k];
  bond_of_slot_.resize(static_cast<std::size_t>(bond_of_slot_start_[n]));
  std::vector<int> fill(bond_of_slot_start_.begin(), bond_of_slot_start_.end() - 1);
  for (std::size_t b = 0; b < nb; ++b) {  // in bond order: each sphere adds its loads in that order
    if (!bonds_[b].state.intact) continue;
    bond_of_slot_[static_cast<std::size_t>(fill[static_cast<std::size_t>(bond_slots_[b].i)]++)] =
        static_cast<int>(2 * b);
    bond_of_slot_[static_cast<std::size_t>(fill[static_cast<std::size_t>(bond_slots_[b].j)]++)] =
        static_cast<int>(2 * b + 1);
  }
  bond_index_valid_ = true;
}

void Simulation::update_bonds(double dt) {
  const int nb = static_cast<int>(bonds_.size());
  bond_load_.resize(bonds_.size());
  const BondParameters& p = bond_params_;
  const std::int64_t this_step = step_ + 1;  // the step whose forces these are
#pragma omp parallel for schedule(static) if (nb >= kMinParallelSpheres)
  for (int b = 0; b < nb; ++b) {
    Bond& bond = bonds_[static_cast<std::size_t>(b)];
    BondLoadOut& out = bond_load_[static_cast<std::size_t>(b)];
    out = {Vector3::Zero(), Vector3::Zero(), Vector3::Zero()};
    if (!bond.state.intact) continue;
    const int i = bond_slots_[static_cast<std::size_t>(b)].i,
              j = bond_slots_[static_cast<std::size_t>(b)].j;
    const Vector3 d = s_.x[i] - s_.x[j];
    const double dist = d.norm();
    const double overlap = s_.radius[i] + s_.radius[j] - dist;
    BondKinematics k;
    k.n = d / dist;
    // The bond point as the contact point of the pair law: the middle of the overlap (or gap).
    k.lever_i_m = s_.radius[i] - 0.5 * overlap;
    k.lever_j_m = s_.radius[j] - 0.5 * overlap;
    k.v_rel = (s_.v[i] + s_.omega[i].cross(-k.lever_i_m * k.n)) -
              (s_.v[j] + s_.omega[j].cross(k.lever_j_m * k.n));
    k.omega_i = s_.omega[i];
    k.omega_j = s_.omega[j];
    k.mass_star_kg = s_.mass[i] * s_.mass[j] / (s_.mass[i] + s_.mass[j]);
    const BondSection x = BondSection::of(p, s_.radius[i], s_.radius[j]);
    BondParameters healed;  // a healed bond has its own strength
    const BondParameters* q = &p;
    if (bond.strength_scale != 1) {
      healed = p;
      healed.tensile_strength_pa *= bond.strength_scale;
      healed.shear_strength_pa *= bond.strength_scale;
      q = &healed;
    }
    const BondLoad l = update_bond(bond.state, *q, x, k, dt);
    bond.stress_ratio = std::max(l.tensile_stress_pa / q->tensile_strength_pa,
                                 l.shear_stress_pa / q->shear_strength_pa);
    if (l.broke) {
      bond.broken_step = this_step;
      ++bond.breaks;
      continue;
    }
    out = {l.force_on_i, l.torque_on_i, l.torque_on_j};
  }
}

void Simulation::set_bond_healing(const BondHealing& h) {
  if (!bond_params_set_)
    throw InputError("dem: set_bond_healing needs the bond parameters (set_bond_parameters)");
  if (!(h.pressure_pa >= 0) || !std::isfinite(h.pressure_pa) || !(h.time_s >= 0) ||
      !std::isfinite(h.time_s) || !(h.strength_ratio > 0 && h.strength_ratio <= 10) ||
      !(h.check_interval_s > 0) || !std::isfinite(h.check_interval_s))
    throw InputError(fmt::format(
        "dem: bond healing stress {} Pa, time {} s, strength ratio {}, check interval {} s: "
        "expected a stress and a time ≥ 0, a ratio in (0, 10] and an interval > 0",
        h.pressure_pa, h.time_s, h.strength_ratio, h.check_interval_s));
  heal_ = h;
  next_heal_check_s_ = time_s_ + h.check_interval_s;
}

std::size_t Simulation::heal_bonds() {
  next_heal_check_s_ = time_s_ + heal_.check_interval_s;
  if (!(heal_.pressure_pa > 0)) return 0;
  // Pairs pressed at or above the healing stress now (the Hertz force of the overlap over the
  // bond section π R̄²), in (id_i, id_j) order.
  std::vector<HealCandidate> pressed;
  const int n = static_cast<int>(s_.size());
  const int nm = n_materials();
  for (int a = 0; a < n && a + 1 < static_cast<int>(list_.offsets.size()); ++a) {
    for (int k = list_.offsets[a]; k < list_.offsets[a + 1]; ++k) {
      const int b = list_.partner[k];
      if (s_.clump[a] >= 0 && s_.clump[a] == s_.clump[b]) continue;  // one rigid body
      const double ri = s_.radius[a], rj = s_.radius[b];
      const double overlap = ri + rj - (s_.x[a] - s_.x[b]).norm();
      if (!(overlap > 0)) continue;
      const PairConstants& pc =
          pairs_[static_cast<std::size_t>(s_.material[a] * nm + s_.material[b])];
      const double r_star = ri * rj / (ri + rj);
      const double force =
          4.0 / 3.0 * pc.e_star_pa * std::sqrt(r_star) * overlap * std::sqrt(overlap);
      const double rb = bond_params_.radius_multiplier * std::min(ri, rj);
      if (force < heal_.pressure_pa * std::numbers::pi * rb * rb) continue;
      HealCandidate c;
      c.id_i = std::min(s_.id[a], s_.id[b]);
      c.id_j = std::max(s_.id[a], s_.id[b]);
      c.since_s = time_s_;
      pressed.push_back(c);
    }
  }
  std::sort(pressed.begin(), pressed.end(), by_ids);
  // Pairs with an intact bond are not candidates; the others keep the time they were first seen
  // pressed, if they were pressed at the last check too.
  std::vector<HealCandidate> pending;
  std::vector<Bond> fresh;
  std::size_t healed = 0;
  auto old = heal_pending_.begin();
  for (HealCandidate c : pressed) {
    const auto bond = std::lower_bound(bonds_.begin(), bonds_.end(), c, by_ids);
    const bool has_bond = bond != bonds_.end() && bond->id_i == c.id_i && bond->id_j == c.id_j;
    if (has_bond && bond->state.intact) continue;
    while (old != heal_pending_.end() && by_ids(*old, c)) ++old;
    if (old != heal_pending_.end() && old->id_i == c.id_i && old->id_j == c.id_j)
      c.since_s = old->since_s;
    if (time_s_ - c.since_s < heal_.time_s * (1 - 1e-9)) {
      pending.push_back(c);
      continue;
    }
    // Healed: a new bond, stress-free in the current configuration.
    Bond* b = nullptr;
    if (has_bond) {
      b = &*bond;
    } else {
      fresh.emplace_back();
      b = &fresh.back();
      b->id_i = c.id_i;
      b->id_j = c.id_j;
      b->bed = false;
    }
    b->state = BondState{};
    b->stress_ratio = 0;
    b->strength_scale = heal_.strength_ratio;
    ++b->heals;
    ++healed;
  }
  heal_pending_ = std::move(pending);
  if (healed == 0) return 0;
  if (!fresh.empty()) {
    // The new pairs' bond points (the middle of the overlap), for the summary's depth bands.
    const std::vector<int> slot = slots_of_ids(s_);
    for (Bond& b : fresh) {
      const int i = slot[static_cast<std::size_t>(b.id_i)],
                j = slot[static_cast<std::size_t>(b.id_j)];
      b.formed_z_m = bond_point(s_, i, j).point.z();
    }
    bonds_.insert(bonds_.end(), fresh.begin(), fresh.end());
    std::sort(bonds_.begin(), bonds_.end(), by_ids);
  }
  heals_total_ += static_cast<std::int64_t>(healed);
  bond_index_valid_ = false;
  return healed;
}

void Simulation::add_bond_loads(int lo, int hi) {
  const int* start = bond_of_slot_start_.data();
  const int* entry = bond_of_slot_.data();
  for (int i = lo; i < hi; ++i) {
    for (int e = start[i]; e < start[i + 1]; ++e) {
      const BondLoadOut& l = bond_load_[static_cast<std::size_t>(entry[e] >> 1)];
      if (entry[e] & 1) {
        s_.f[i] -= l.force_on_i;
        s_.torque[i] += l.torque_on_j;
      } else {
        s_.f[i] += l.force_on_i;
        s_.torque[i] += l.torque_on_i;
      }
    }
  }
}

std::size_t Simulation::intact_bonds() const {
  std::size_t n = 0;
  for (const Bond& b : bonds_) n += b.state.intact ? 1 : 0;
  return n;
}

namespace {
/// f(slot, bond) for both spheres of every intact bond.
template <class F>
void for_each_intact_bond_end(const std::vector<Bond>& bonds, const SphereArrays& s, F&& f) {
  if (bonds.empty()) return;
  const std::vector<int> slot = slots_of_ids(s);
  for (const Bond& b : bonds)
    if (b.state.intact)
      for (const std::int64_t id : {b.id_i, b.id_j})
        f(static_cast<std::size_t>(slot[static_cast<std::size_t>(id)]), b);
}
}  // namespace

std::vector<int> Simulation::intact_bond_counts() const {
  std::vector<int> count(s_.size(), 0);
  for_each_intact_bond_end(bonds_, s_, [&](std::size_t k, const Bond&) { ++count[k]; });
  return count;
}

std::vector<double> Simulation::bond_stress_ratios() const {
  std::vector<double> ratio(s_.size(), 0.0);
  for_each_intact_bond_end(bonds_, s_, [&](std::size_t k, const Bond& b) {
    ratio[k] = std::max(ratio[k], b.stress_ratio);
  });
  return ratio;
}

double Simulation::bond_energy_j() const {
  if (bonds_.empty()) return 0;
  const std::vector<int> slot = slots_of_ids(s_);
  double e = 0;
  for (const Bond& b : bonds_)
    if (b.state.intact) {
      const BondSection x = BondSection::of(
          bond_params_, s_.radius[static_cast<std::size_t>(slot[static_cast<std::size_t>(b.id_i)])],
          s_.radius[static_cast<std::size_t>(slot[static_cast<std::size_t>(b.id_j)])]);
      e += bond_strain_energy_j(b.state, bond_params_, x);
    }
  return e;
}

BondStepLimit Simulation::bond_time_step_limit_s(double steps_per_period) const {
  // Linearised about the current configuration, a bond couples the translations u and rotations θ
  // of its two bodies through the relative displacement of the bond point,
  //   Δ = (u_i + θ_i × r_i) − (u_j + θ_j × r_j)   (r: body centre → bond point),
  // with K_c = k̄n A nnᵀ + k̄s A (1 − nnᵀ) on Δ and K_r = k̄s J nnᵀ + k̄n I (1 − nnᵀ) on θ_i − θ_j.
  // Block Gershgorin on M^-1/2 K M^-1/2 (3×3 blocks, spectral norms): the largest eigenvalue is at
  // most the largest row sum over the bodies' translation and rotation rows, where each bond adds
  // ‖K_ii‖/m_i + ‖K_ij‖/√(m_i m_j) terms. ‖K_c‖ = max(k̄n, k̄s) A; ‖K_c [r×]‖ = k̄s A |r| for a free
  // sphere (r ∥ n), at most max(k̄n, k̄s) A |r| for a clump member; ‖K_r‖ = max(k̄s J, k̄n I). A clump
  // body uses its mass, its smallest principal moment and its members' levers to its centre of
  // mass.
  BondStepLimit out;
  out.dt_s = std::numeric_limits<double>::infinity();
  if (bonds_.empty()) return out;
  const std::vector<int> slot = slots_of_ids(s_);
  const std::size_t n = s_.size();
  std::vector<double> row_t(n + c_.size(), 0.0), row_r(n + c_.size(), 0.0);
  std::vector<int> count(n + c_.size(), 0);
  std::vector<std::int64_t> id_of_body(n + c_.size(), -1);
  const BondParameters& p = bond_params_;
  for (const Bond& b : bonds_) {
    if (!b.state.intact) continue;
    const int s[2] = {slot[static_cast<std::size_t>(b.id_i)],
                      slot[static_cast<std::size_t>(b.id_j)]};
    const Vector3 point = bond_point(s_, s[0], s[1]).point;
    const BondSection x = BondSection::of(p, s_.radius[s[0]], s_.radius[s[1]]);
    const double ka = std::max(p.normal_stiffness_pa_m, p.shear_stiffness_pa_m) * x.area_m2;
    const double ks = p.shear_stiffness_pa_m * x.area_m2;
    const double kr =
        std::max(p.shear_stiffness_pa_m * x.polar_m4, p.normal_stiffness_pa_m * x.inertia_m4);
    double m[2], inertia[2], lever[2], c[2];
    std::size_t body[2];
    for (int k = 0; k < 2; ++k) {
      const int q = s[k];
      const int cl = s_.clump[q];
      if (cl < 0) {
        m[k] = s_.mass[q];
        inertia[k] = 1.0 / s_.inv_inertia[q];
        lever[k] = (point - s_.x[q]).norm();
        c[k] = ks;
        body[k] = static_cast<std::size_t>(q);
      } else {
        const std::size_t cc = static_cast<std::size_t>(cl);
        m[k] = c_.mass[cc];
        inertia[k] = c_.inertia[cc].minCoeff();
        lever[k] = (point - c_.x[cc]).norm();
        c[k] = ka;
        body[k] = n + cc;
      }
    }
    for (int k = 0; k < 2; ++k) {
      const int o = 1 - k;
      const double sm = std::sqrt(m[k] * m[o]), si = std::sqrt(inertia[k] * inertia[o]);
      row_t[body[k]] += ka / m[k] + ka / sm + c[k] * lever[k] / std::sqrt(m[k] * inertia[k]) +
                        c[o] * lever[o] / std::sqrt(m[k] * inertia[o]);
      row_r[body[k]] += (c[k] * lever[k] * lever[k] + kr) / inertia[k] +
                        (std::min(c[k], c[o]) * lever[k] * lever[o] + kr) / si +
                        c[k] * lever[k] / std::sqrt(inertia[k] * m[k]) +
                        c[k] * lever[k] / std::sqrt(inertia[k] * m[o]);
      ++count[body[k]];
      id_of_body[body[k]] = k == 0 ? b.id_i : b.id_j;
    }
  }
  double lambda = 0;
  for (std::size_t q = 0; q < row_t.size(); ++q) {
    const double r = std::max(row_t[q], row_r[q]);
    if (r > lambda) {
      lambda = r;
      out.sphere_id = id_of_body[q];
      out.bonds_of_body = count[q];
    }
  }
  if (!(lambda > 0)) return out;
  out.omega_bound_rad_s = std::sqrt(lambda);
  out.dt_s = 2.0 * std::numbers::pi / (out.omega_bound_rad_s * steps_per_period);
  return out;
}

double Simulation::bond_max_eigenvalue_estimate(int iterations, bool damping) const {
  // Lanczos on A = M^-1/2 K M^-1/2 (6 unknowns per body: translation, rotation), K the linearised
  // stiffness of the intact bonds as in bond_time_step_limit_s: a bond's bond-point spring
  // K_c = k̄n A nnᵀ + k̄s A (1 − nnᵀ) acts on Δ = (u_i + θ_i × r_i) − (u_j + θ_j × r_j), its
  // rotational spring K_r = k̄s J nnᵀ + k̄n I (1 − nnᵀ) on θ_i − θ_j. M is block diagonal: m 1 and
  // the world inertia R diag(I_p) Rᵀ of a clump (I 1 of a free sphere). The largest Ritz value of
  // the Lanczos tridiagonal plus its residual bound |β_m s_m| is returned: Ritz values never exceed
  // the largest eigenvalue, the residual bound says how far one may still lie below an eigenvalue.
  if (bonds_.empty() || iterations < 1 || (damping && !(bond_params_.damping_ratio > 0))) return 0;
  const std::vector<int> slot = slots_of_ids(s_);
  const std::size_t n = s_.size(), nb = n + c_.size();
  const BondParameters& p = bond_params_;
  struct Link {
    std::size_t body[2];
    Vector3 lever[2];  // body centre (of mass) → bond point
    Vector3 normal;
    double kn_a, ks_a, ks_j, kn_i;
  };
  std::vector<Link> links;
  std::vector<char> used(nb, 0);
  for (const Bond& b : bonds_) {
    if (!b.state.intact) continue;
    const int q[2] = {slot[static_cast<std::size_t>(b.id_i)],
                      slot[static_cast<std::size_t>(b.id_j)]};
    const BondPoint bp = bond_point(s_, q[0], q[1]);
    const Vector3& point = bp.point;
    const BondSection x = BondSection::of(p, s_.radius[q[0]], s_.radius[q[1]]);
    Link l;
    l.normal = bp.normal;
    l.kn_a = p.normal_stiffness_pa_m * x.area_m2;
    l.ks_a = p.shear_stiffness_pa_m * x.area_m2;
    l.ks_j = p.shear_stiffness_pa_m * x.polar_m4;
    l.kn_i = p.normal_stiffness_pa_m * x.inertia_m4;
    if (damping) {  // the bond's dashpots (bond.hpp): c = 2 ζ sqrt(m* k) at the bond point only
      const double m_star = s_.mass[q[0]] * s_.mass[q[1]] / (s_.mass[q[0]] + s_.mass[q[1]]);
      l.kn_a = 2.0 * p.damping_ratio * std::sqrt(m_star * l.kn_a);
      l.ks_a = 2.0 * p.damping_ratio * std::sqrt(m_star * l.ks_a);
      l.ks_j = l.kn_i = 0;
    }
    for (int k = 0; k < 2; ++k) {
      const int cl = s_.clump[q[k]];
      l.body[k] = cl < 0 ? static_cast<std::size_t>(q[k]) : n + static_cast<std::size_t>(cl);
      l.lever[k] = point - (cl < 0 ? s_.x[q[k]] : c_.x[static_cast<std::size_t>(cl)]);
      used[l.body[k]] = 1;
    }
    links.push_back(l);
  }
  if (links.empty()) return 0;
  // M^-1/2 per body: 1/sqrt(m) and the rotation block (a symmetric 3x3).
  std::vector<double> inv_sqrt_m(nb, 0.0);
  std::vector<Eigen::Matrix3d> inv_sqrt_i(nb, Eigen::Matrix3d::Zero());
  for (std::size_t k = 0; k < nb; ++k) {
    if (!used[k]) continue;
    if (k < n) {
      inv_sqrt_m[k] = 1.0 / std::sqrt(s_.mass[k]);
      inv_sqrt_i[k] = std::sqrt(s_.inv_inertia[k]) * Eigen::Matrix3d::Identity();
    } else {
      const std::size_t c = k - n;
      const Eigen::Matrix3d r = c_.q[c].toRotationMatrix();
      inv_sqrt_m[k] = 1.0 / std::sqrt(c_.mass[c]);
      inv_sqrt_i[k] = r * c_.inertia[c].cwiseSqrt().cwiseInverse().asDiagonal() * r.transpose();
    }
  }
  using Vec = std::vector<Vector3>;  // [2k]: translation of body k, [2k+1]: rotation
  Vec z(2 * nb);                     // M^-1/2 x, reused by every product
  auto apply = [&](const Vec& x, Vec& y) {
    for (std::size_t k = 0; k < nb; ++k) {
      z[2 * k] = inv_sqrt_m[k] * x[2 * k];
      z[2 * k + 1] = inv_sqrt_i[k] * x[2 * k + 1];
    }
    std::fill(y.begin(), y.end(), Vector3::Zero());
    for (const Link& l : links) {
      const std::size_t i = l.body[0], j = l.body[1];
      const Vector3 delta =
          (z[2 * i] + z[2 * i + 1].cross(l.lever[0])) - (z[2 * j] + z[2 * j + 1].cross(l.lever[1]));
      const double dn = l.normal.dot(delta);
      const Vector3 f = l.kn_a * dn * l.normal + l.ks_a * (delta - dn * l.normal);  // K_c Δ
      const Vector3 dth = z[2 * i + 1] - z[2 * j + 1];
      const double tn = l.normal.dot(dth);
      const Vector3 m = l.ks_j * tn * l.normal + l.kn_i * (dth - tn * l.normal);  // K_r Δθ
      y[2 * i] += f;
      y[2 * j] -= f;
      y[2 * i + 1] += l.lever[0].cross(f) + m;
      y[2 * j + 1] -= l.lever[1].cross(f) + m;
    }
    for (std::size_t k = 0; k < nb; ++k) {
      y[2 * k] = inv_sqrt_m[k] * y[2 * k];
      y[2 * k + 1] = inv_sqrt_i[k] * y[2 * k + 1];
    }
  };
  auto dot = [&](const Vec& a, const Vec& b) {
    double s = 0;
    for (std::size_t k = 0; k < a.size(); ++k) s += a[k].dot(b[k]);
    return s;
  };
  // Deterministic start vector on the bonded bodies (a hash of the body index).
  Vec v(2 * nb, Vector3::Zero()), w(2 * nb), v_prev(2 * nb, Vector3::Zero());
  for (std::size_t k = 0; k < 2 * nb; ++k) {
    if (!used[k / 2]) continue;
    for (int c = 0; c < 3; ++c) {
      std::uint64_t h = (static_cast<std::uint64_t>(k) * 3 + static_cast<std::uint64_t>(c) + 1) *
                        0x9E3779B97F4A7C15ULL;
      h ^= h >> 31;
      h *= 0xBF58476D1CE4E5B9ULL;
      h ^= h >> 29;
      v[k][c] = static_cast<double>(h >> 11) / 9007199254740992.0 - 0.5;
    }
  }
  const double norm0 = std::sqrt(dot(v, v));
  for (auto& e : v) e /= norm0;
  std::vector<double> alpha, beta;
  double b_prev = 0;
  for (int it = 0; it < iterations; ++it) {
    apply(v, w);
    const double a = dot(w, v);
    for (std::size_t k = 0; k < w.size(); ++k) w[k] -= a * v[k] + b_prev * v_prev[k];
    alpha.push_back(a);
    const double b = std::sqrt(dot(w, w));
    beta.push_back(b);
    if (!(b > 1e-12 * std::abs(a))) break;
    v_prev.swap(v);
    for (std::size_t k = 0; k < w.size(); ++k) v[k] = w[k] / b;
    b_prev = b;
  }
  const int m = static_cast<int>(alpha.size());
  Eigen::MatrixXd t = Eigen::MatrixXd::Zero(m, m);
  for (int k = 0; k < m; ++k) {
    t(k, k) = alpha[static_cast<std::size_t>(k)];
    if (k + 1 < m) t(k, k + 1) = t(k + 1, k) = beta[static_cast<std::size_t>(k)];
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(t);
  const double theta = es.eigenvalues()(m - 1);
  const double residual = std::abs(beta.back() * es.eigenvectors()(m - 1, m - 1));
  return theta + residual;
}

}  // namespace auger::dem
