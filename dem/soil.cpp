#include "dem/soil.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <optional>
#include <cmath>
#include <numbers>
#include <random>
#include <unordered_map>

#include "core/config.hpp"
#include "core/error.hpp"
#include "dem/clump.hpp"
#include "dem/simulation.hpp"

namespace auger::dem {
namespace {

constexpr int kClumpKinds = 4;                // the seed paper's 1-, 2-, 3- and 4-sphere clumps
constexpr int kMaxAttemptsPerBody = 2000;     // RSA tries before the column counts as jammed
constexpr double kLevelExcess = 1.1;          // insert 10 % more than the nominal count when levelling
constexpr double kStoneRadiusTolerance = 1e-6;  // relative: a free sphere this close to the stone radius is a stone

double sphere_volume_m3(double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; }

/// Uniform random rotation (Shoemake, Graphics Gems III, 1992).
Eigen::Quaterniond random_rotation(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double u1 = u01(rng), u2 = u01(rng), u3 = u01(rng);
  const double two_pi = 2 * std::numbers::pi;
  return Eigen::Quaterniond(std::sqrt(u1) * std::cos(two_pi * u3), std::sqrt(1 - u1) * std::sin(two_pi * u2),
                            std::sqrt(1 - u1) * std::cos(two_pi * u2), std::sqrt(u1) * std::sin(two_pi * u3));
}

/// Placed spheres on a uniform hash grid for the RSA overlap test.
class PlacedSpheres {
 public:
  explicit PlacedSpheres(double cell_m) : cell_(cell_m) {}
  bool overlaps(const Vector3& x, double r) const {
    const auto c = cell_of(x);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(key(c[0] + dx, c[1] + dy, c[2] + dz));
          if (it == cells_.end()) continue;
          for (int k : it->second) {
            const double rr = r + radius_[k];
            if ((x_[k] - x).squaredNorm() < rr * rr) return true;
          }
        }
    return false;
  }
  void add(const Vector3& x, double r) {
    const auto c = cell_of(x);
    cells_[key(c[0], c[1], c[2])].push_back(static_cast<int>(x_.size()));
    x_.push_back(x);
    radius_.push_back(r);
  }

 private:
  std::array<long, 3> cell_of(const Vector3& x) const {
    return {static_cast<long>(std::floor(x.x() / cell_)), static_cast<long>(std::floor(x.y() / cell_)),
            static_cast<long>(std::floor(x.z() / cell_))};
  }
  static std::int64_t key(long i, long j, long k) {
    constexpr long kOffset = 1 << 20;  // cells from −2^20 to 2^20 per axis
    return ((static_cast<std::int64_t>(i + kOffset) << 42) | (static_cast<std::int64_t>(j + kOffset) << 21) |
            static_cast<std::int64_t>(k + kOffset));
  }
  double cell_;
  std::unordered_map<std::int64_t, std::vector<int>> cells_;
  std::vector<Vector3> x_;
  std::vector<double> radius_;
};

}  // namespace

double SoilSpec::max_soil_radius_m() const { return radius_m * std::exp(truncate_sd * log_sd); }
double SoilSpec::min_soil_radius_m() const { return radius_m * std::exp(-truncate_sd * log_sd); }

SoilSpec read_soil(const Config& cfg) {
  SoilSpec s;
  s.soil = read_material(cfg, cfg.string("soil.material"), "soil.material");
  s.soil_pair = read_pair(cfg, cfg.string("soil.pair"), "soil.pair");
  s.radius_m = cfg.positive("soil.radius_m");
  s.clump_weights = cfg.numbers("soil.clump_weights", 0.0, 1e9);
  double wsum = 0;
  for (double w : s.clump_weights) wsum += w;
  if (s.clump_weights.size() != kClumpKinds || !(wsum > 0))
    cfg.fail("soil.clump_weights", "four non-negative weights (1-, 2-, 3-, 4-sphere clumps), not all zero");
  s.log_sd = cfg.number("soil.psd.log_sd", 0.0, 1.0);
  s.truncate_sd = cfg.number("soil.psd.truncate_sd", 0.0, 4.0);
  s.stone_fraction = cfg.number("soil.stones.volume_fraction", 0.0, 0.5);
  s.stone_radius_m = 0.5 * cfg.positive("soil.stones.diameter_m");
  if (s.has_stones() && !(s.stone_radius_m > s.max_soil_radius_m() * (1 + kStoneRadiusTolerance)))
    cfg.fail("soil.stones.diameter_m",
             fmt::format("a diameter above the largest soil sphere's, {:.4g} m (stones are told apart by size)",
                         2 * s.max_soil_radius_m()));
  s.stone.name = "stone";
  s.stone.shear_modulus_pa = cfg.positive("soil.stones.shear_modulus_pa");
  s.stone.poisson_ratio = cfg.number("soil.stones.poisson_ratio", 0.0, 0.5);
  s.stone.density_kg_m3 = cfg.positive("soil.stones.density_kg_m3");
  s.layer_top_depth_m = cfg.number("soil.layer.top_depth_m", 0.0, 10.0);
  const double stiff = cfg.number("soil.layer.stiffness_ratio", 1e-3, 1e3);
  const double gamma_ratio = cfg.number("soil.layer.surface_energy_ratio", 0.0, 1e3);
  s.layer = s.soil;
  s.layer.name = s.soil.name + "_layer";
  s.layer.shear_modulus_pa *= stiff;
  s.layer_pair = s.soil_pair;
  s.layer_pair.surface_energy_j_m2 *= gamma_ratio;
  s.bed_depth_m = cfg.positive("soil.bed_depth_m");
  if (!(s.bed_depth_m > 4 * s.radius_m)) cfg.fail("soil.bed_depth_m", "more than two particle diameters");
  s.level = cfg.boolean("soil.level");
  s.settled_packing = cfg.number("soil.settled_packing", 0.05, 0.74);
  s.insertion_packing = cfg.number("soil.insertion_packing", 0.01, 0.35);
  s.adhesion_j_m2 = cfg.number("soil.adhesion.surface_energy_j_m2", 0.0, 1e3);
  return s;
}

SoilMaterials add_soil_materials(Simulation& sim, const SoilSpec& s, int wall, PairProperties wall_pair) {
  SoilMaterials m;
  m.soil = sim.add_material(s.soil);
  m.stone = sim.add_material(s.stone);
  m.layer = sim.add_material(s.layer);
  // Stones are coated in the same clay: stone–soil contacts use the soil pair (their E* differs
  // through the stone's modulus).
  for (int a : {m.soil, m.stone})
    for (int b : {m.soil, m.stone}) sim.set_pair(a, b, s.soil_pair);
  for (int a : {m.soil, m.stone, m.layer}) sim.set_pair(m.layer, a, s.layer_pair);
  if (s.adhesion_j_m2 > 0) wall_pair.surface_energy_j_m2 = s.adhesion_j_m2;
  for (int a : {m.soil, m.stone, m.layer}) sim.set_pair(a, wall, wall_pair);
  return m;
}

std::vector<double> lognormal_radii(const SoilSpec& s, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> z(0.0, 1.0);
  std::vector<double> r(n);
  for (auto& v : r) {
    double g = z(rng);
    while (std::abs(g) > s.truncate_sd) g = z(rng);  // truncation by rejection keeps the shape inside
    v = s.radius_m * std::exp(s.log_sd * g);
  }
  return r;
}

BedCounts bed_counts(const SoilSpec& s, double bin_radius_m) {
  BedCounts c;
  const double solid = s.settled_packing * std::numbers::pi * bin_radius_m * bin_radius_m * s.bed_depth_m *
                       (s.level ? kLevelExcess : 1.0);
  const double stone_v = sphere_volume_m3(s.stone_radius_m);
  c.stones = s.has_stones() ? static_cast<std::int64_t>(std::llround(s.stone_fraction * solid / stone_v)) : 0;
  double body_v = 0;
  if (s.has_psd()) {
    // E[r³] of a lognormal: r_m³ exp(9 σ² / 2) (truncation lowers it slightly).
    body_v = sphere_volume_m3(s.radius_m) * std::exp(4.5 * s.log_sd * s.log_sd);
  } else {
    const auto tpl = seed_paper_templates(s.radius_m);
    double wsum = 0;
    for (int k = 0; k < kClumpKinds; ++k) {
      body_v += s.clump_weights[k] * clump_mass_properties(tpl[k]).volume_m3;
      wsum += s.clump_weights[k];
    }
    body_v /= wsum;
  }
  c.soil_bodies = static_cast<std::int64_t>(std::llround((solid - static_cast<double>(c.stones) * stone_v) / body_v));
  c.column_height_m = solid / (s.insertion_packing * std::numbers::pi * bin_radius_m * bin_radius_m);
  return c;
}

BedCounts fill_cylinder(Simulation& sim, const SoilSpec& s, const SoilMaterials& m, double bin_radius_m,
                        std::uint64_t seed) {
  const BedCounts want = bed_counts(s, bin_radius_m);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const auto tpl = seed_paper_templates(s.radius_m);
  std::vector<int> tpl_id(kClumpKinds, -1);
  std::vector<ClumpMassProperties> props(kClumpKinds);
  for (int k = 1; k < kClumpKinds; ++k) {  // k = 0 (one sphere) is a free sphere
    if (!(s.clump_weights[k] > 0) || s.has_psd()) continue;
    tpl_id[k] = sim.add_clump_template(tpl[k]);
    props[k] = clump_mass_properties(tpl[k]);
  }
  const double r_max = std::max(s.has_stones() ? s.stone_radius_m : 0.0, s.max_soil_radius_m());
  PlacedSpheres placed(2 * std::max(r_max, 2.5 * s.radius_m));
  const std::vector<double> psd = s.has_psd() ? lognormal_radii(s, static_cast<std::size_t>(want.soil_bodies), seed + 1)
                                              : std::vector<double>{};
  std::discrete_distribution<int> pick(s.clump_weights.begin(), s.clump_weights.end());
  BedCounts got;
  got.column_height_m = want.column_height_m;
  auto place = [&](const std::vector<Vector3>& offs, const std::vector<double>& radii) -> std::optional<Vector3> {
    double bound = 0;
    for (std::size_t k = 0; k < offs.size(); ++k) bound = std::max(bound, offs[k].norm() + radii[k]);
    const double rr = bin_radius_m - bound, h = want.column_height_m - 2 * bound;
    if (rr <= 0 || h <= 0) throw InputError("soil: the bin is smaller than a particle");
    for (int attempt = 0; attempt < kMaxAttemptsPerBody; ++attempt) {
      const double rho = rr * std::sqrt(u01(rng)), phi = 2 * std::numbers::pi * u01(rng);
      const Vector3 p(rho * std::cos(phi), rho * std::sin(phi), bound + h * u01(rng));
      bool free = true;
      for (std::size_t k = 0; k < offs.size() && free; ++k) free = !placed.overlaps(p + offs[k], radii[k]);
      if (!free) continue;
      for (std::size_t k = 0; k < offs.size(); ++k) placed.add(p + offs[k], radii[k]);
      return p;
    }
    return std::nullopt;
  };
  auto jammed = [&](const char* what) {
    throw InputError(fmt::format("soil.insertion_packing = {}: the insertion column jammed placing {} (lower it)",
                                 s.insertion_packing, what));
  };
  for (std::int64_t k = 0; k < want.stones; ++k) {
    const auto p = place({Vector3::Zero()}, {s.stone_radius_m});
    if (!p) jammed("stones");
    sim.add_sphere(*p, s.stone_radius_m, m.stone);
    ++got.stones;
  }
  for (std::int64_t b = 0; b < want.soil_bodies; ++b) {
    if (s.has_psd()) {
      const double r = psd[static_cast<std::size_t>(b)];
      const auto p = place({Vector3::Zero()}, {r});
      if (!p) jammed("soil spheres");
      sim.add_sphere(*p, r, m.soil);
    } else {
      const int kind = pick(rng);
      if (kind == 0) {
        const auto p = place({Vector3::Zero()}, {s.radius_m});
        if (!p) jammed("soil spheres");
        sim.add_sphere(*p, s.radius_m, m.soil);
      } else {
        const Eigen::Quaterniond q = random_rotation(rng);
        std::vector<Vector3> offs;
        for (const auto& o : props[kind].body_offsets) offs.push_back(q * o);
        const auto p = place(offs, tpl[kind].radii);
        if (!p) jammed("soil clumps");
        sim.add_clump(tpl_id[kind], *p, q, m.soil);
      }
    }
    ++got.soil_bodies;
  }
  return got;
}

double measure_surface_z(const SphereArrays& s, double inner_radius_m, double column_width_m) {
  std::unordered_map<std::int64_t, double> top;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Vector3& x = s.x[i];
    if (x.head<2>().norm() > inner_radius_m) continue;
    const auto ix = static_cast<std::int64_t>(std::floor(x.x() / column_width_m));
    const auto iy = static_cast<std::int64_t>(std::floor(x.y() / column_width_m));
    const std::int64_t key = (ix + (1 << 20)) * (std::int64_t{1} << 22) + (iy + (1 << 20));
    const double z = x.z() + s.radius[i];
    auto [it, fresh] = top.try_emplace(key, z);
    if (!fresh) it->second = std::max(it->second, z);
  }
  if (top.empty()) return 0;
  double sum = 0;
  for (const auto& [k, z] : top) sum += z;
  return sum / static_cast<double>(top.size());
}

std::size_t assign_soil_materials(Simulation& sim, const SoilSpec& s, const SoilMaterials& m, double surface_z_m) {
  SphereArrays& sp = sim.spheres();
  const double z_layer = surface_z_m - s.layer_top_depth_m;
  std::size_t layer = 0;
  for (std::size_t i = 0; i < sp.size(); ++i) {
    if (sp.material[i] == m.stone) continue;
    const double z = sp.clump[i] < 0 ? sp.x[i].z() : sim.clumps().x[static_cast<std::size_t>(sp.clump[i])].z();
    if (s.has_layer() && z < z_layer) {
      sp.material[i] = m.layer;  // same density: the masses stay right
      ++layer;
    }
  }
  return layer;
}

}  // namespace auger::dem
