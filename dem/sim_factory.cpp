// Set-up of the DEM engine (dem/simulation.hpp): the particle arrays, materials and their pair
// constants, clump templates, single spheres and clumps, and the random particle factory.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "core/error.hpp"
#include "dem/clump.hpp"
#include "dem/sim_kernels.hpp"
#include "dem/simulation.hpp"

namespace auger::dem {

// ------------------------------------------------------------------ SphereArrays / ClumpArrays
void SphereArrays::resize(std::size_t n) {
  x.resize(n, Vector3::Zero());
  v.resize(n, Vector3::Zero());
  omega.resize(n, Vector3::Zero());
  f.resize(n, Vector3::Zero());
  torque.resize(n, Vector3::Zero());
  radius.resize(n, 0.0);
  mass.resize(n, 0.0);
  inv_inertia.resize(n, 0.0);
  material.resize(n, 0);
  clump.resize(n, -1);
  body_offset.resize(n, Vector3::Zero());
  id.resize(n, 0);
}

void SphereArrays::permute(const std::vector<int>& order) {
  permute_vector(x, order);
  permute_vector(v, order);
  permute_vector(omega, order);
  permute_vector(f, order);
  permute_vector(torque, order);
  permute_vector(radius, order);
  permute_vector(mass, order);
  permute_vector(inv_inertia, order);
  permute_vector(material, order);
  permute_vector(clump, order);
  permute_vector(body_offset, order);
  permute_vector(id, order);
}

// ------------------------------------------------------------------ set-up
Simulation::Simulation(SimulationSettings settings) : settings_(std::move(settings)) {
  if (!(settings_.time_step_s > 0)) throw InputError("dem: time step must be > 0");
  if (!(settings_.skin_m > 0)) throw InputError("dem: neighbour skin must be > 0");
}

int Simulation::add_material(const Material& m) {
  const int old_n = n_materials();
  materials_.push_back(m);
  const int n = old_n + 1;
  std::vector<PairProperties> props(n * n);
  for (int a = 0; a < old_n; ++a)
    for (int b = 0; b < old_n; ++b) props[a * n + b] = pair_props_[a * old_n + b];
  pair_props_ = std::move(props);
  pairs_.assign(n * n, PairConstants{});
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      pairs_[a * n + b] = make_pair_constants(materials_[a], materials_[b], pair_props_[a * n + b]);
  update_pair_range();
  return old_n;
}

void Simulation::set_pair(int a, int b, const PairProperties& p) {
  const int n = n_materials();
  if (a < 0 || b < 0 || a >= n || b >= n) throw InputError("dem: set_pair: unknown material index");
  pair_props_[a * n + b] = pair_props_[b * n + a] = p;
  pairs_[a * n + b] = make_pair_constants(materials_[a], materials_[b], p);
  pairs_[b * n + a] = make_pair_constants(materials_[b], materials_[a], p);
  update_pair_range();
}

void Simulation::update_pair_range() {
  max_range_m_ = 0;
  max_wall_range_m_ = 0;
  for (const auto& pc : pairs_) {
    // The JKR range grows with R*: the largest sphere pair has R* = r_max / 2, a wall R* = r_max.
    max_range_m_ = std::max(max_range_m_, interaction_range_m(pc, 0.5 * max_radius_m_));
    max_wall_range_m_ = std::max(max_wall_range_m_, interaction_range_m(pc, max_radius_m_));
  }
  list_valid_ = false;
}

int Simulation::add_clump_template(const ClumpTemplate& t) {
  templates_.push_back(t);
  template_props_.push_back(clump_mass_properties(t));
  return static_cast<int>(templates_.size()) - 1;
}

int Simulation::add_sphere(const Vector3& x, double radius_m, int material, const Vector3& v,
                           const Vector3& omega) {
  if (material < 0 || material >= n_materials())
    throw InputError("dem: add_sphere: unknown material");
  if (!(radius_m > 0))
    throw InputError(fmt::format("dem: sphere radius {} m: expected > 0", radius_m));
  const std::size_t i = s_.size();
  s_.resize(i + 1);
  const double m = engine_sphere_mass_kg(radius_m, materials_[material].density_kg_m3);
  s_.x[i] = x;
  s_.v[i] = v;
  s_.omega[i] = omega;
  s_.radius[i] = radius_m;
  s_.mass[i] = m;
  s_.inv_inertia[i] = 1.0 / sphere_inertia_kg_m2(m, radius_m);
  s_.material[i] = material;
  s_.clump[i] = -1;
  s_.id[i] = static_cast<std::int64_t>(i);
  s_.f[i] = m * settings_.gravity_m_s2;
  mesh_history_.resize(s_.size());
  if (radius_m > max_radius_m_) {
    max_radius_m_ = radius_m;
    update_pair_range();
  }
  list_valid_ = false;
  bond_index_valid_ = false;
  return static_cast<int>(i);
}

int Simulation::add_clump(int t, const Vector3& x, const Eigen::Quaterniond& q, int material,
                          const Vector3& v, const Vector3& omega) {
  if (t < 0 || t >= static_cast<int>(templates_.size()))
    throw InputError("dem: add_clump: unknown template");
  const ClumpMassProperties& p = template_props_[t];
  const double rho = materials_.at(material).density_kg_m3;
  const int c = static_cast<int>(c_.size());
  const double mass = rho * p.volume_m3;
  const Vector3 inertia = rho * p.principal_inertia;
  c_.x.push_back(x);
  c_.v.push_back(v);
  c_.q.push_back(q.normalized());
  // L = R I Rᵀ ω
  c_.angular_momentum.push_back(q * Vector3(inertia.cwiseProduct(q.conjugate() * omega)));
  c_.inertia.push_back(inertia);
  c_.mass.push_back(mass);
  c_.template_id.push_back(t);
  c_.f.push_back(mass * settings_.gravity_m_s2);
  c_.torque.push_back(Vector3::Zero());
  const auto& tpl = templates_[t];
  for (std::size_t k = 0; k < tpl.centres.size(); ++k) {
    const std::size_t i = s_.size();
    s_.resize(i + 1);
    s_.radius[i] = tpl.radii[k];
    s_.mass[i] = mass;  // PHYSICS.md: m* of a clump sphere uses the clump's mass
    s_.inv_inertia[i] = 0;
    s_.material[i] = material;
    s_.clump[i] = c;
    s_.body_offset[i] = p.body_offsets[k];
    s_.id[i] = static_cast<std::int64_t>(i);
    max_radius_m_ = std::max(max_radius_m_, tpl.radii[k]);
  }
  update_pair_range();
  mesh_history_.resize(s_.size());
  // The members are the spheres just appended: x = X + R b, v = V + ω × (R b), ω shared.
  const Vector3 w = c_.omega(c);
  for (std::size_t i = s_.size() - tpl.centres.size(); i < s_.size(); ++i) {
    const Vector3 arm = c_.q[c] * s_.body_offset[i];
    s_.x[i] = c_.x[c] + arm;
    s_.v[i] = c_.v[c] + w.cross(arm);
    s_.omega[i] = w;
  }
  clump_index_valid_ = false;
  member_arm_valid_ = false;
  list_valid_ = false;
  bond_index_valid_ = false;
  return c;
}

void Simulation::set_factory(const FactorySettings& f, std::uint64_t seed) {
  if (f.templates.size() != f.template_weights.size())
    throw InputError("dem: factory: one weight per clump template expected");
  if (!(f.radius_min_m > 0) || f.radius_max_m < f.radius_min_m)
    throw InputError("dem: factory: radius range must satisfy 0 < min <= max");
  factory_ = f;
  has_factory_ = true;
  rng_.seed(seed);
  inserted_ = 0;
  max_radius_m_ = std::max(max_radius_m_, f.radius_max_m);
  update_pair_range();
}

std::size_t Simulation::bodies() const {
  std::size_t n = c_.size();
  for (std::size_t i = 0; i < s_.size(); ++i) n += s_.clump[i] < 0;
  return n;
}

double Simulation::min_radius_m() const {
  double r = has_factory_ ? factory_.radius_min_m : 1e300;
  for (double x : s_.radius) r = std::min(r, x);
  return r;
}

// ------------------------------------------------------------------ factory
void Simulation::insert_from_factory() {
  if (!has_factory_ || inserted_ >= factory_.count || time_s_ < factory_.start_s) return;
  const auto due = std::min<std::int64_t>(
      factory_.count,
      static_cast<std::int64_t>(std::floor(factory_.rate_per_s * (time_s_ - factory_.start_s))) +
          1);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  while (inserted_ < due) {
    const double r =
        factory_.radius_min_m + (factory_.radius_max_m - factory_.radius_min_m) * u01(rng_);
    int tpl = -1;
    if (!factory_.templates.empty()) {
      std::discrete_distribution<int> pick(factory_.template_weights.begin(),
                                           factory_.template_weights.end());
      tpl = factory_.templates[pick(rng_)];
    }
    // The body's spheres relative to its centre (a clump template is scaled so that its first
    // sphere has radius r).
    std::vector<Vector3> offs{Vector3::Zero()};
    std::vector<double> radii{r};
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    double scale = 1;
    ClumpTemplate scaled;
    if (tpl >= 0) {
      const auto& base = templates_[tpl];
      scale = r / base.radii[0];
      // Uniform random rotation (Shoemake 1992).
      const double u1 = u01(rng_), u2 = u01(rng_), u3 = u01(rng_);
      q = Eigen::Quaterniond(std::sqrt(u1) * std::cos(2 * std::numbers::pi * u3),
                             std::sqrt(1 - u1) * std::sin(2 * std::numbers::pi * u2),
                             std::sqrt(1 - u1) * std::cos(2 * std::numbers::pi * u2),
                             std::sqrt(u1) * std::sin(2 * std::numbers::pi * u3));
      const auto& props = template_props_[tpl];
      offs.clear();
      radii.clear();
      for (std::size_t k = 0; k < base.centres.size(); ++k) {
        offs.push_back(q * (scale * props.body_offsets[k]));
        radii.push_back(scale * base.radii[k]);
      }
    }
    bool placed = false;
    for (int attempt = 0; attempt < factory_.max_attempts_per_body && !placed; ++attempt) {
      Vector3 p;
      double bound = 0;
      for (std::size_t k = 0; k < offs.size(); ++k)
        bound = std::max(bound, offs[k].norm() + radii[k]);
      if (factory_.region == FactorySettings::Region::box) {
        const Vector3 lo = factory_.box_lo_m + Vector3::Constant(bound);
        const Vector3 hi = factory_.box_hi_m - Vector3::Constant(bound);
        if ((hi.array() < lo.array()).any())
          throw InputError("dem: factory box smaller than a particle");
        p = lo + (hi - lo).cwiseProduct(Vector3(u01(rng_), u01(rng_), u01(rng_)));
      } else {
        const double rr = factory_.cylinder_radius_m - bound;
        const double h = factory_.cylinder_height_m - 2 * bound;
        if (rr <= 0 || h <= 0) throw InputError("dem: factory cylinder smaller than a particle");
        const double rho = rr * std::sqrt(u01(rng_)), phi = 2 * std::numbers::pi * u01(rng_);
        p = factory_.cylinder_centre_m +
            Vector3(rho * std::cos(phi), rho * std::sin(phi), bound + h * u01(rng_));
      }
      bool free = true;
      for (std::size_t i = 0; i < s_.size() && free; ++i) {
        const double reach = bound + s_.radius[i];
        if ((s_.x[i] - p).squaredNorm() >= reach * reach) continue;  // quick reject
        for (std::size_t k = 0; k < offs.size() && free; ++k) {
          const double rs = radii[k] + s_.radius[i];
          if ((s_.x[i] - (p + offs[k])).squaredNorm() < rs * rs) free = false;
        }
      }
      for (std::size_t w = 0; w < planes_.size() && free; ++w)
        for (std::size_t k = 0; k < offs.size() && free; ++k)
          if ((p + offs[k] - planes_[w].point_m - planes_[w].motion.displacement(time_s_))
                  .dot(planes_[w].normal) < radii[k])
            free = false;
      if (!free) continue;
      if (tpl < 0) {
        add_sphere(p, r, factory_.material, factory_.velocity_m_s);
      } else {
        scaled = templates_[tpl];
        for (auto& c : scaled.centres) c *= scale;
        for (auto& rad : scaled.radii) rad *= scale;
        // Scaled copies of a template share one cached entry per distinct scale.
        int id = -1;
        for (std::size_t k = 0; k < templates_.size(); ++k)
          if (templates_[k].name == scaled.name + fmt::format("@{:.9g}", scale))
            id = static_cast<int>(k);
        if (id < 0) {
          scaled.name += fmt::format("@{:.9g}", scale);
          id = add_clump_template(scaled);
        }
        add_clump(id, p, q, factory_.material, factory_.velocity_m_s);
      }
      placed = true;
    }
    ++inserted_;  // a body that found no free place is skipped (counted, so the rate holds)
  }
}

}  // namespace auger::dem
