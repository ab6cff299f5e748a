#pragma once
// The soil of a bin as first-class config ([soil] of examples/default.toml): the particle shape
// (the seed paper's 1–4-sphere clumps of one radius, or single spheres with a lognormal size
// distribution), stones as stiffer, larger spheres of a second material at a volume fraction,
// depth bands of other stiffness and cohesion ([soil.layer]: one band below a depth; [soil.bands]:
// several), a bed made in lifts ([soil.lifts]: fill, settle and compact each lift by a piston,
// then the next; dem/compaction.hpp), and soil–steel adhesion.
//
// The bed is built in a tall cylinder column which then settles under gravity: stones by random
// sequential addition (RSA), the soil bodies on a face-centred cubic lattice spaced by the largest
// body's bounding diameter (random orientation and jitter, bottom layer first). RSA of the
// seed paper's clumps jammed at a solid fraction near 0.23 (a clump's excluded volume is far
// larger than its volume); the lattice cannot jam. The engine's factory
// is not used: it inserts one material with a uniform radius, and with a radius distribution it
// would compute clump mass properties for every distinct scale.
#include <cstdint>
#include <vector>

#include "dem/materials.hpp"
#include "dem/particles.hpp"
#include "dem/time_step.hpp"

namespace auger {
class Config;
}

namespace auger::dem {
class Simulation;

/// A depth band: soil bodies whose centre lies deeper than top_depth_m below the surface (and
/// above the next band's top) get `material` (the soil's modulus scaled) and `pair` (the soil
/// pair's γ scaled) for their contacts with shallower bodies and stones.
struct SoilBand {
  double top_depth_m = 0;
  Material material;
  PairProperties pair;
};

/// The bed made in lifts, bottom to top: lift k holds the soil of a settled layer thickness_m[k]
/// thick (at soil.settled_packing), is filled above the lifts below, settles, and is compacted by
/// a piston at pressure_pa[k] (0: none). Empty: the whole bed in one fill, as without lifts.
struct LiftsSpec {
  std::vector<double> thickness_m, pressure_pa;
  double piston_speed_m_s = 0.05, hold_s = 0.05, relax_s = 0.05;
  bool empty() const { return thickness_m.empty(); }
};

struct SoilSpec {
  Material soil, stone;
  PairProperties soil_pair;     // soil–soil (and soil–stone, stone–stone)
  std::vector<SoilBand> bands;  // by top depth, shallowest first; empty: no band
  LiftsSpec lifts;
  double radius_m = 0.004;            // sphere radius (median with a size distribution)
  std::vector<double> clump_weights;  // 1..4-sphere clumps
  double log_sd = 0, truncate_sd = 2;
  double stone_fraction = 0, stone_radius_m = 0.0075;
  double bed_depth_m = 0.12;
  bool level = true;
  double settled_packing = 0.55, insertion_packing = 0.25;
  double adhesion_j_m2 = 0;  // soil–steel γ override (0: keep the wall pair's)

  bool has_psd() const { return log_sd > 0; }
  bool has_stones() const { return stone_fraction > 0; }
  bool has_layer() const { return !bands.empty(); }
  /// Lift k alone: the spec of a bed thickness_m[k] deep without lifts (levelled only when it
  /// is the top lift of a levelled bed).
  SoilSpec lift(std::size_t k) const;
  /// Largest soil sphere radius (truncated lognormal), m.
  double max_soil_radius_m() const;
  /// The thinnest lift a bed may be made of: two diameters of the largest soil particle.
  double min_lift_thickness_m() const;
  double min_soil_radius_m() const;
};

/// [soil] with range checks; InputError naming the key.
SoilSpec read_soil(const Config& cfg);

/// The smallest Rayleigh step T_R of the soil's particles (soil, each band and the stones, at the
/// smallest soil radius; stones at theirs), s. For an EEPA pair it is the step of the unloading
/// stiffness (dem/time_step.hpp pair_rayleigh_step_s), so dem.time_step_fraction keeps an EEPA
/// soil stable; for Hertz and JKR pairs it is the materials' T_R.
double soil_rayleigh_step_s(const SoilSpec& s);

/// The contacts a soil's time step must resolve (choose_time_step): two smallest soil spheres of
/// the soil pair and of each band's pair at `soil_speed_m_s`, and a smallest soil sphere against
/// `wall` with `wall_pair` (soil.adhesion's γ applied, as add_soil_materials does) at
/// `wall_speed_m_s`.
std::vector<StepContact> soil_step_contacts(const SoilSpec& s, const Material& wall,
                                            PairProperties wall_pair, double soil_speed_m_s,
                                            double wall_speed_m_s);

/// Material indices of a soil in a simulation (bands: one per SoilSpec::bands).
struct SoilMaterials {
  int soil = 0, stone = 0;
  std::vector<int> bands;
};
/// Adds the soil, stone and band materials, their pairs among themselves (a contact with a band
/// body uses the deeper band's pair; soil, stone: the soil pair) and with `wall` (wall_pair,
/// with the adhesion override).
SoilMaterials add_soil_materials(Simulation& sim, const SoilSpec& s, int wall,
                                 PairProperties wall_pair);

/// Bodies to insert for a bed of `bed_depth_m` in a bin of radius `bin_radius_m`; with lifts the
/// sums over the lifts, and the column height the sum of theirs (each lift's column stands on
/// the lifts below, which settled lower than their columns).
struct BedCounts {
  std::int64_t soil_bodies = 0, stones = 0;
  double column_height_m =
      0;  // insertion column height (lattice layers needed, with the sites stones block)
};
BedCounts bed_counts(const SoilSpec& s, double bin_radius_m);

/// Fills the cylinder r < bin_radius_m from z = base_z_m: the stones first by RSA over the column,
/// then the soil bodies on the fcc lattice (sites a stone blocks are skipped). Lifts are not
/// looked at (dem/compaction.hpp fills them one by one with `s.lift(k)`). Returns the counts placed
/// and the column's top above base_z_m (an InputError only when the stones find no room).
BedCounts fill_cylinder(Simulation& sim, const SoilSpec& s, const SoilMaterials& m,
                        double bin_radius_m, std::uint64_t seed, double base_z_m = 0);

/// Surface height of a bed: the mean over square columns of width 2 r_max inside
/// `inner_radius_m` of the highest sphere top in each column, m.
double measure_surface_z(const SphereArrays& s, double inner_radius_m, double column_width_m);

/// Index of the band of a soil body whose centre is at height z_m under a surface at
/// surface_z_m: the deepest band whose top (surface_z_m − top_depth_m) lies above it, −1 above
/// every band.
int band_at(const SoilSpec& s, double z_m, double surface_z_m);

/// Assigns the bands after the bed is made: soil bodies (stones keep theirs) whose centre of
/// mass is deeper than a band's top below `surface_z_m` get its material (a clump as a whole).
/// Returns the number of spheres in bands; `per_band`, when given, gets the count per band.
std::size_t assign_soil_materials(Simulation& sim, const SoilSpec& s, const SoilMaterials& m,
                                  double surface_z_m, std::vector<std::size_t>* per_band = nullptr);

/// Radii of `n` free spheres: lognormal about radius_m with log_sd, truncated (deterministic in
/// `seed`). Exposed for tests.
std::vector<double> lognormal_radii(const SoilSpec& s, std::size_t n, std::uint64_t seed);

}  // namespace auger::dem
