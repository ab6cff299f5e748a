#include "dem/soil.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <unordered_map>

#include "core/config.hpp"
#include "core/error.hpp"
#include "dem/clump.hpp"
#include "dem/simulation.hpp"
#include "dem/time_step.hpp"

namespace auger::dem {
namespace {

constexpr int kClumpKinds = 4;             // the seed paper's 1-, 2-, 3- and 4-sphere clumps
constexpr int kMaxAttemptsPerBody = 2000;  // RSA tries per stone before the column counts as jammed
constexpr double kLatticeGap =
    0.02;  // fcc site spacing ≥ (1 + gap) × the largest body's bounding diameter
constexpr double kLevelExcess = 1.1;  // insert 10 % more than the nominal count when levelling
constexpr double kStoneRadiusTolerance =
    1e-6;  // relative: a free sphere this close to the stone radius is a stone

/// Uniform random rotation (Shoemake, Graphics Gems III, 1992).
Eigen::Quaterniond random_rotation(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double u1 = u01(rng), u2 = u01(rng), u3 = u01(rng);
  const double two_pi = 2 * std::numbers::pi;
  return Eigen::Quaterniond(
      std::sqrt(u1) * std::cos(two_pi * u3), std::sqrt(1 - u1) * std::sin(two_pi * u2),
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
    return {static_cast<long>(std::floor(x.x() / cell_)),
            static_cast<long>(std::floor(x.y() / cell_)),
            static_cast<long>(std::floor(x.z() / cell_))};
  }
  static std::int64_t key(long i, long j, long k) {
    constexpr long kOffset = 1 << 20;  // cells from −2^20 to 2^20 per axis
    return ((static_cast<std::int64_t>(i + kOffset) << 42) |
            (static_cast<std::int64_t>(j + kOffset) << 21) |
            static_cast<std::int64_t>(k + kOffset));
  }
  double cell_;
  std::unordered_map<std::int64_t, std::vector<int>> cells_;
  std::vector<Vector3> x_;
  std::vector<double> radius_;
};

/// The simulation's template equal to `t` (the fill of an earlier lift added it), else `t` added.
int clump_template_id(Simulation& sim, const ClumpTemplate& t) {
  const auto& have = sim.templates();
  for (std::size_t k = 0; k < have.size(); ++k)
    if (have[k].centres == t.centres && have[k].radii == t.radii) return static_cast<int>(k);
  return sim.add_clump_template(t);
}

/// The soil's body kinds: templates, mass properties (grid-integrated once), the mean body
/// volume and the largest bounding radius about a body's centre of mass.
struct SoilMix {
  std::vector<ClumpTemplate> tpl;
  std::vector<ClumpMassProperties> props;  // of the kinds with weight > 0 (clumps only)
  double mean_volume_m3 = 0, bound_m = 0;
};

SoilMix soil_mix(const SoilSpec& s) {
  SoilMix mix;
  mix.tpl = seed_paper_templates(s.radius_m);
  mix.props.resize(kClumpKinds);
  if (s.has_psd()) {
    // E[r³] of a lognormal: r_m³ exp(9 σ² / 2) (truncation lowers it slightly).
    mix.mean_volume_m3 = sphere_volume_m3(s.radius_m) * std::exp(4.5 * s.log_sd * s.log_sd);
    mix.bound_m = s.max_soil_radius_m();
    return mix;
  }
  double wsum = 0;
  for (int k = 0; k < kClumpKinds; ++k) {
    if (!(s.clump_weights[k] > 0)) continue;
    const ClumpTemplate& t = mix.tpl[static_cast<std::size_t>(k)];
    ClumpMassProperties& p = mix.props[static_cast<std::size_t>(k)];
    p = clump_mass_properties(t);
    mix.mean_volume_m3 += s.clump_weights[k] * p.volume_m3;
    wsum += s.clump_weights[k];
    for (std::size_t q = 0; q < t.radii.size(); ++q)
      mix.bound_m = std::max(mix.bound_m, p.body_offsets[q].norm() + t.radii[q]);
  }
  mix.mean_volume_m3 /= wsum;
  return mix;
}

/// The soil bodies' insertion lattice: face-centred cubic sites (hexagonal layers stacked ABC)
/// whose nearest-neighbour spacing exceeds the bounding diameter of the largest soil body, so
/// that bodies on distinct sites cannot overlap whatever their orientation and jitter.
struct InsertionLattice {
  double bound_m = 0;    // largest bounding radius of a soil body
  double spacing_m = 0;  // nearest-neighbour distance a
  double layer_m = 0;    // layer spacing a √(2/3)
  double disc_m = 0;     // sites lie within this radius of the axis
  double jitter_m = 0;   // each site moves by at most this (a ball), keeping 2 bound apart
  std::vector<std::vector<Eigen::Vector2d>>
      layers;  // sites of the three stacking positions A, B, C

  std::size_t sites_in(int layer) const {
    return layers[static_cast<std::size_t>(layer % 3)].size();
  }
  double z_of(int layer, double base_m) const {
    return base_m + bound_m + jitter_m + layer * layer_m;
  }
};

InsertionLattice insertion_lattice(const SoilSpec& s, const SoilMix& mix, double bin_radius_m) {
  InsertionLattice L;
  L.bound_m = mix.bound_m;
  // An fcc site holds a³/√2 of space; insertion_packing caps the lattice's solid fraction.
  const double a_packing =
      std::cbrt(std::numbers::sqrt2 * mix.mean_volume_m3 / s.insertion_packing);
  L.spacing_m = std::max(2 * L.bound_m * (1 + kLatticeGap), a_packing);
  L.layer_m = L.spacing_m * std::sqrt(2.0 / 3.0);
  L.jitter_m = 0.5 * (L.spacing_m - 2 * L.bound_m);
  L.disc_m = bin_radius_m - L.bound_m - L.jitter_m;
  if (!(L.disc_m > 0)) throw InputError("soil: the bin is smaller than a particle");
  const double a = L.spacing_m, row = a * std::sqrt(3.0) / 2.0;
  const int n = static_cast<int>(std::ceil(L.disc_m / a)) + 2;
  L.layers.resize(3);
  for (int c = 0; c < 3; ++c) {
    const Eigen::Vector2d shift = static_cast<double>(c) * Eigen::Vector2d(0.5 * a, row / 3.0);
    for (int j = -n; j <= n; ++j)
      for (int i = -n; i <= n; ++i) {
        const Eigen::Vector2d p = Eigen::Vector2d(a * (i + 0.5 * (j & 1)), row * j) + shift;
        if (p.norm() <= L.disc_m) L.layers[static_cast<std::size_t>(c)].push_back(p);
      }
  }
  if (L.layers[0].empty() || L.layers[1].empty() || L.layers[2].empty())
    throw InputError("soil: the bin is smaller than a particle");
  return L;
}

/// Height of the insertion column for `soil_bodies` lattice sites plus those a stone blocks
/// (every site within stone radius + body bound of a stone centre), m.
double lattice_column_height_m(const InsertionLattice& L, std::int64_t soil_bodies,
                               std::int64_t stones, double stone_radius_m) {
  const double site_volume = L.spacing_m * L.spacing_m * L.spacing_m / std::numbers::sqrt2;
  const double blocked =
      static_cast<double>(stones) * sphere_volume_m3(stone_radius_m + L.bound_m) / site_volume;
  const auto need =
      static_cast<std::int64_t>(std::ceil(static_cast<double>(soil_bodies) + blocked));
  int layers = 0;
  for (std::int64_t have = 0; have < need; ++layers)
    have += static_cast<std::int64_t>(L.sites_in(layers));
  return 2 * L.bound_m + std::max(0, layers - 1) * L.layer_m + 2 * L.jitter_m;
}

}  // namespace

namespace {

SoilBand make_band(const SoilSpec& s, double top_depth_m, double stiffness_ratio,
                   double surface_energy_ratio, const std::string& name) {
  SoilBand b;
  b.top_depth_m = top_depth_m;
  b.material = s.soil;
  b.material.name = name;
  b.material.shear_modulus_pa *= stiffness_ratio;
  b.pair = s.soil_pair;
  b.pair.surface_energy_j_m2 *= surface_energy_ratio;
  return b;
}

constexpr double kMinRatio = 1e-3, kMaxRatio = 1e3;  // band stiffness ratio range

/// [soil.layer] (one band, the single-layer keys) or [soil.bands] (several); not both.
std::vector<SoilBand> read_bands(const Config& cfg, const SoilSpec& s) {
  std::vector<SoilBand> bands;
  const double layer_top = cfg.number("soil.layer.top_depth_m", 0.0, 10.0);
  const double stiff = cfg.number("soil.layer.stiffness_ratio", kMinRatio, kMaxRatio);
  const double gamma_ratio = cfg.number("soil.layer.surface_energy_ratio", 0.0, kMaxRatio);
  const auto tops = cfg.numbers("soil.bands.top_depth_m", 0.0, 10.0);
  const auto stiffs = cfg.numbers("soil.bands.stiffness_ratio", kMinRatio, kMaxRatio);
  const auto gammas = cfg.numbers("soil.bands.surface_energy_ratio", 0.0, kMaxRatio);
  if (stiffs.size() != tops.size())
    cfg.fail("soil.bands.stiffness_ratio",
             fmt::format("{} ratios, one per band of soil.bands.top_depth_m", tops.size()));
  if (gammas.size() != tops.size())
    cfg.fail("soil.bands.surface_energy_ratio",
             fmt::format("{} ratios, one per band of soil.bands.top_depth_m", tops.size()));
  if (!tops.empty() && layer_top > 0)
    cfg.fail("soil.bands.top_depth_m",
             "[] when soil.layer.top_depth_m > 0 (give one band there or all in [soil.bands])");
  for (std::size_t k = 0; k < tops.size(); ++k)
    if (!(tops[k] > (k == 0 ? 0.0 : tops[k - 1])))
      cfg.fail("soil.bands.top_depth_m", "depths > 0 m, increasing (the shallowest band first)");
  if (layer_top > 0)
    bands.push_back(make_band(s, layer_top, stiff, gamma_ratio, s.soil.name + "_layer"));
  for (std::size_t k = 0; k < tops.size(); ++k)
    bands.push_back(
        make_band(s, tops[k], stiffs[k], gammas[k], fmt::format("{}_band{}", s.soil.name, k + 1)));
  return bands;
}

/// [soil.lifts]: thickness_m (or count equal lifts), one pressure per lift, the piston.
LiftsSpec read_lifts(const Config& cfg, const SoilSpec& s) {
  LiftsSpec L;
  const auto count = cfg.integer("soil.lifts.count", 0, 1000);
  const auto thick = cfg.numbers("soil.lifts.thickness_m", -1e9, 1e9);
  if (count > 0 && !thick.empty())
    cfg.fail("soil.lifts.count",
             "0 when soil.lifts.thickness_m is given (the lifts are those thicknesses)");
  for (double t : thick)
    if (!(t > 0)) cfg.fail("soil.lifts.thickness_m", "thicknesses > 0 m, bottom lift first");
  L.thickness_m = count > 0 ? std::vector<double>(static_cast<std::size_t>(count),
                                                  s.bed_depth_m / static_cast<double>(count))
                            : thick;
  L.pressure_pa = cfg.numbers("soil.lifts.pressure_pa", 0.0, 1e9);
  if (L.pressure_pa.size() != L.thickness_m.size())
    cfg.fail("soil.lifts.pressure_pa",
             fmt::format("{} pressures (Pa, ≥ 0), one per lift of soil.lifts.{}",
                         L.thickness_m.size(), count > 0 ? "count" : "thickness_m"));
  L.piston_speed_m_s = cfg.positive("soil.lifts.piston_speed_m_s");
  L.hold_s = cfg.number("soil.lifts.hold_s", 0.0, 100.0);
  L.relax_s = cfg.number("soil.lifts.relax_s", 0.0, 100.0);
  if (L.empty()) return L;
  double sum = 0;
  for (double t : L.thickness_m) sum += t;
  if (!(std::abs(sum - s.bed_depth_m) <= 1e-6 * s.bed_depth_m))
    cfg.fail("soil.lifts.thickness_m",
             fmt::format("thicknesses that sum to soil.bed_depth_m = {} m (the lifts make the bed; "
                         "they sum to {:.6g} m)",
                         s.bed_depth_m, sum));
  const double min_lift = s.min_lift_thickness_m();
  for (double t : L.thickness_m)
    if (!(t > min_lift))
      cfg.fail(count > 0 ? "soil.lifts.count" : "soil.lifts.thickness_m",
               fmt::format("lifts thicker than two particle diameters ({:.4g} m; one is {:.4g} m)",
                           min_lift, t));
  return L;
}

}  // namespace

double SoilSpec::max_soil_radius_m() const { return radius_m * std::exp(truncate_sd * log_sd); }
double SoilSpec::min_lift_thickness_m() const {
  return 4 * std::max(radius_m, max_soil_radius_m());
}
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
    cfg.fail("soil.clump_weights",
             "four non-negative weights (1-, 2-, 3-, 4-sphere clumps), not all zero");
  s.log_sd = cfg.number("soil.psd.log_sd", 0.0, 1.0);
  s.truncate_sd = cfg.number("soil.psd.truncate_sd", 0.0, 4.0);
  s.stone_fraction = cfg.number("soil.stones.volume_fraction", 0.0, 0.5);
  s.stone_radius_m = 0.5 * cfg.positive("soil.stones.diameter_m");
  if (s.has_stones() && !(s.stone_radius_m > s.max_soil_radius_m() * (1 + kStoneRadiusTolerance)))
    cfg.fail(
        "soil.stones.diameter_m",
        fmt::format(
            "a diameter above the largest soil sphere's, {:.4g} m (stones are told apart by size)",
            2 * s.max_soil_radius_m()));
  s.stone.name = "stone";
  s.stone.shear_modulus_pa = cfg.positive("soil.stones.shear_modulus_pa");
  s.stone.poisson_ratio = cfg.number("soil.stones.poisson_ratio", 0.0, 0.5);
  s.stone.density_kg_m3 = cfg.positive("soil.stones.density_kg_m3");
  s.bed_depth_m = cfg.positive("soil.bed_depth_m");
  if (!(s.bed_depth_m > 4 * s.radius_m))
    cfg.fail_relation(
        "soil.bed_depth_m",
        fmt::format("more than two particle diameters (4 soil.radius_m = {} m)", 4 * s.radius_m),
        "soil.radius_m",
        fmt::format("a radius below soil.bed_depth_m / 4 = {} m", s.bed_depth_m / 4));
  s.level = cfg.boolean("soil.level");
  s.settled_packing = cfg.number("soil.settled_packing", 0.05, 0.74);
  s.insertion_packing = cfg.number("soil.insertion_packing", 0.01, 0.35);
  s.adhesion_j_m2 = cfg.number("soil.adhesion.surface_energy_j_m2", 0.0, 1e3);
  s.bands = read_bands(cfg, s);
  s.lifts = read_lifts(cfg, s);
  return s;
}

SoilSpec SoilSpec::lift(std::size_t k) const {
  SoilSpec one = *this;
  one.lifts = LiftsSpec{};
  one.bed_depth_m = lifts.thickness_m.at(k);
  one.level = level && k + 1 == lifts.thickness_m.size();
  return one;
}

std::vector<StepContact> soil_step_contacts(const SoilSpec& s, const Material& wall,
                                            PairProperties wall_pair, double soil_speed_m_s,
                                            double wall_speed_m_s) {
  const double r = s.min_soil_radius_m();
  const double m = sphere_mass_kg(r, s.soil.density_kg_m3);
  std::vector<StepContact> out;
  out.push_back(
      {make_pair_constants(s.soil, s.soil, s.soil_pair), 0.5 * m, 0.5 * r, soil_speed_m_s});
  for (const SoilBand& b : s.bands) {
    const double mb = sphere_mass_kg(r, b.material.density_kg_m3);
    out.push_back(
        {make_pair_constants(b.material, b.material, b.pair), 0.5 * mb, 0.5 * r, soil_speed_m_s});
  }
  if (s.adhesion_j_m2 > 0) wall_pair.surface_energy_j_m2 = s.adhesion_j_m2;
  out.push_back({make_pair_constants(s.soil, wall, wall_pair), m, r, wall_speed_m_s});
  return out;
}

SoilMaterials add_soil_materials(Simulation& sim, const SoilSpec& s, int wall,
                                 PairProperties wall_pair) {
  SoilMaterials m;
  m.soil = sim.add_material(s.soil);
  m.stone = sim.add_material(s.stone);
  for (const SoilBand& b : s.bands) m.bands.push_back(sim.add_material(b.material));
  // Stones are coated in the same clay: stone–soil contacts use the soil pair (their E* differs
  // through the stone's modulus). A contact with a band body takes the deeper band's pair (a
  // single layer: its own pair with the soil above and with stones).
  for (int a : {m.soil, m.stone})
    for (int b : {m.soil, m.stone}) sim.set_pair(a, b, s.soil_pair);
  for (std::size_t k = 0; k < m.bands.size(); ++k) {
    for (int a : {m.soil, m.stone}) sim.set_pair(m.bands[k], a, s.bands[k].pair);
    for (std::size_t j = 0; j <= k; ++j) sim.set_pair(m.bands[k], m.bands[j], s.bands[k].pair);
  }
  if (s.adhesion_j_m2 > 0) wall_pair.surface_energy_j_m2 = s.adhesion_j_m2;
  for (int a : {m.soil, m.stone}) sim.set_pair(a, wall, wall_pair);
  for (int b : m.bands) sim.set_pair(b, wall, wall_pair);
  return m;
}

std::vector<double> lognormal_radii(const SoilSpec& s, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> z(0.0, 1.0);
  std::vector<double> r(n);
  for (auto& v : r) {
    double g = z(rng);
    while (std::abs(g) > s.truncate_sd)
      g = z(rng);  // truncation by rejection keeps the shape inside
    v = s.radius_m * std::exp(s.log_sd * g);
  }
  return r;
}

namespace {
BedCounts bed_counts(const SoilSpec& s, const SoilMix& mix, double bin_radius_m) {
  BedCounts c;
  const double solid = s.settled_packing * std::numbers::pi * bin_radius_m * bin_radius_m *
                       s.bed_depth_m * (s.level ? kLevelExcess : 1.0);
  const double stone_v = sphere_volume_m3(s.stone_radius_m);
  c.stones = s.has_stones()
                 ? static_cast<std::int64_t>(std::llround(s.stone_fraction * solid / stone_v))
                 : 0;
  c.soil_bodies = static_cast<std::int64_t>(
      std::llround((solid - static_cast<double>(c.stones) * stone_v) / mix.mean_volume_m3));
  c.column_height_m = lattice_column_height_m(insertion_lattice(s, mix, bin_radius_m),
                                              c.soil_bodies, c.stones, s.stone_radius_m);
  return c;
}
}  // namespace

BedCounts bed_counts(const SoilSpec& s, double bin_radius_m) {
  const SoilMix mix = soil_mix(s);
  if (s.lifts.empty()) return bed_counts(s, mix, bin_radius_m);
  BedCounts sum;
  for (std::size_t k = 0; k < s.lifts.thickness_m.size(); ++k) {
    const BedCounts c = bed_counts(s.lift(k), mix, bin_radius_m);
    sum.soil_bodies += c.soil_bodies;
    sum.stones += c.stones;
    sum.column_height_m += c.column_height_m;
  }
  return sum;
}

BedCounts fill_cylinder(Simulation& sim, const SoilSpec& s, const SoilMaterials& m,
                        double bin_radius_m, std::uint64_t seed, double base_z_m) {
  const SoilMix mix = soil_mix(s);
  const BedCounts want = bed_counts(s, mix, bin_radius_m);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const auto& tpl = mix.tpl;
  const auto& props = mix.props;
  std::vector<int> tpl_id(kClumpKinds, -1);
  for (int k = 1; k < kClumpKinds; ++k)  // k = 0 (one sphere) is a free sphere
    if (s.clump_weights[k] > 0 && !s.has_psd()) tpl_id[k] = clump_template_id(sim, tpl[k]);
  const InsertionLattice L = insertion_lattice(s, mix, bin_radius_m);
  const double r_max = std::max(s.has_stones() ? s.stone_radius_m : 0.0, s.max_soil_radius_m());
  PlacedSpheres stones(2 * std::max(r_max, 2.5 * s.radius_m));
  const std::vector<double> psd =
      s.has_psd() ? lognormal_radii(s, static_cast<std::size_t>(want.soil_bodies), seed + 1)
                  : std::vector<double>{};
  std::discrete_distribution<int> pick(s.clump_weights.begin(), s.clump_weights.end());
  BedCounts got;

  // Stones first, by random sequential addition over the column (few, and they must not lie on
  // the soil's lattice); a stone that finds no room in kMaxAttemptsPerBody tries is an input error.
  {
    const double rr = bin_radius_m - s.stone_radius_m,
                 h = want.column_height_m - 2 * s.stone_radius_m;
    if (want.stones > 0 && (rr <= 0 || h <= 0))
      throw InputError("soil: the bin is smaller than a stone");
    for (std::int64_t k = 0; k < want.stones; ++k) {
      bool done = false;
      for (int attempt = 0; attempt < kMaxAttemptsPerBody && !done; ++attempt) {
        const double rho = rr * std::sqrt(u01(rng)), phi = 2 * std::numbers::pi * u01(rng);
        const Vector3 p(rho * std::cos(phi), rho * std::sin(phi),
                        base_z_m + s.stone_radius_m + h * u01(rng));
        if (stones.overlaps(p, s.stone_radius_m)) continue;
        stones.add(p, s.stone_radius_m);
        sim.add_sphere(p, s.stone_radius_m, m.stone);
        ++got.stones;
        done = true;
      }
      if (!done)
        throw InputError(fmt::format(
            "soil.stones.volume_fraction = {}: no room for stone {} of {} in the insertion column",
            s.stone_fraction, k + 1, want.stones));
    }
  }

  // Soil bodies on the fcc lattice, bottom layer first, in random order within a layer (a
  // partly filled top layer is spread over the disc), each turned at random and jittered within
  // the lattice's slack. Bodies on distinct sites cannot overlap, so the fill cannot jam; sites
  // overlapping a stone are skipped.
  std::vector<std::size_t> order;
  int layer = 0;
  std::size_t next = 0;
  double top = base_z_m;
  auto next_site = [&]() -> Vector3 {
    if (next == order.size()) {
      if (next > 0) ++layer;
      order.resize(L.sites_in(layer));
      for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
      std::shuffle(order.begin(), order.end(), rng);
      next = 0;
    }
    const Eigen::Vector2d& xy = L.layers[static_cast<std::size_t>(layer % 3)][order[next++]];
    Vector3 j;
    do j = Vector3(2 * u01(rng) - 1, 2 * u01(rng) - 1, 2 * u01(rng) - 1);
    while (j.squaredNorm() > 1);
    return Vector3(xy.x(), xy.y(), L.z_of(layer, base_z_m)) + L.jitter_m * j;
  };
  auto put = [&](const std::vector<Vector3>& offs, const std::vector<double>& radii) -> Vector3 {
    for (;;) {
      const Vector3 p = next_site();
      bool free = true;
      for (std::size_t k = 0; k < offs.size() && free && want.stones > 0; ++k)
        free = !stones.overlaps(p + offs[k], radii[k]);
      if (!free) continue;
      top = std::max(top, p.z() + L.bound_m);
      return p;
    }
  };
  for (std::int64_t b = 0; b < want.soil_bodies; ++b) {
    if (s.has_psd()) {
      const double r = psd[static_cast<std::size_t>(b)];
      sim.add_sphere(put({Vector3::Zero()}, {r}), r, m.soil);
    } else {
      const int kind = pick(rng);
      if (kind == 0) {
        sim.add_sphere(put({Vector3::Zero()}, {s.radius_m}), s.radius_m, m.soil);
      } else {
        const Eigen::Quaterniond q = random_rotation(rng);
        std::vector<Vector3> offs;
        for (const auto& o : props[kind].body_offsets) offs.push_back(q * o);
        sim.add_clump(tpl_id[kind], put(offs, tpl[kind].radii), q, m.soil);
      }
    }
    ++got.soil_bodies;
  }
  got.column_height_m = std::max(top - base_z_m, want.column_height_m);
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

int band_at(const SoilSpec& s, double z_m, double surface_z_m) {
  int band = -1;
  for (std::size_t k = 0; k < s.bands.size(); ++k)
    if (z_m < surface_z_m - s.bands[k].top_depth_m) band = static_cast<int>(k);
  return band;
}

std::size_t assign_soil_materials(Simulation& sim, const SoilSpec& s, const SoilMaterials& m,
                                  double surface_z_m, std::vector<std::size_t>* per_band) {
  SphereArrays& sp = sim.spheres();
  std::vector<std::size_t> count(s.bands.size(), 0);
  std::size_t in_bands = 0;
  for (std::size_t i = 0; i < sp.size(); ++i) {
    if (sp.material[i] == m.stone) continue;
    const double z =
        sp.clump[i] < 0 ? sp.x[i].z() : sim.clumps().x[static_cast<std::size_t>(sp.clump[i])].z();
    const int band = band_at(s, z, surface_z_m);
    if (band >= 0) {
      sp.material[i] =
          m.bands[static_cast<std::size_t>(band)];  // same density: the masses stay right
      ++count[static_cast<std::size_t>(band)];
      ++in_bands;
    }
  }
  if (per_band) *per_band = std::move(count);
  return in_bands;
}

}  // namespace auger::dem

namespace auger::dem {

double soil_rayleigh_step_s(const SoilSpec& s) {
  const double r = s.min_soil_radius_m();
  const auto step = [](const Material& m, const PairProperties& pair, double radius) {
    return pair_rayleigh_step_s(
        make_pair_constants(m, m, pair),
        rayleigh_step_s(radius, m.density_kg_m3, m.shear_modulus_pa, m.poisson_ratio));
  };
  double t_r = step(s.soil, s.soil_pair, r);
  for (const SoilBand& b : s.bands) t_r = std::min(t_r, step(b.material, b.pair, r));
  if (s.has_stones()) t_r = std::min(t_r, step(s.stone, s.soil_pair, s.stone_radius_m));
  return t_r;
}

}  // namespace auger::dem
