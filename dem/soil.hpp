#pragma once
// The soil of a bin as first-class config ([soil] of examples/default.toml): the particle shape
// (the seed paper's 1–4-sphere clumps of one radius, or single spheres with a lognormal size
// distribution), stones as stiffer, larger spheres of a second material at a volume fraction, a
// compacted layer below a depth (stiffer, more cohesive), and soil–steel adhesion.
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

namespace auger {
class Config;
}

namespace auger::dem {
class Simulation;

struct SoilSpec {
  Material soil, stone, layer;     // layer: the soil with the layer's stiffness
  PairProperties soil_pair;        // soil–soil (and soil–stone, stone–stone)
  PairProperties layer_pair;       // contacts with a layer particle (γ scaled)
  double radius_m = 0.004;         // sphere radius (median with a size distribution)
  std::vector<double> clump_weights;  // 1..4-sphere clumps
  double log_sd = 0, truncate_sd = 2;
  double stone_fraction = 0, stone_radius_m = 0.0075;
  double layer_top_depth_m = 0;    // 0: no layer
  double bed_depth_m = 0.12;
  bool level = true;
  double settled_packing = 0.55, insertion_packing = 0.25;
  double adhesion_j_m2 = 0;        // soil–steel γ override (0: keep the wall pair's)

  bool has_psd() const { return log_sd > 0; }
  bool has_stones() const { return stone_fraction > 0; }
  bool has_layer() const { return layer_top_depth_m > 0; }
  /// Largest soil sphere radius (truncated lognormal), m.
  double max_soil_radius_m() const;
  double min_soil_radius_m() const;
};

/// [soil] with range checks; InputError naming the key.
SoilSpec read_soil(const Config& cfg);

/// Material indices of a soil in a simulation.
struct SoilMaterials {
  int soil = 0, stone = 0, layer = 0;
};
/// Adds the soil, stone and layer materials and their pairs among themselves and with `wall`
/// (wall_pair, with the adhesion override).
SoilMaterials add_soil_materials(Simulation& sim, const SoilSpec& s, int wall, PairProperties wall_pair);

/// Bodies to insert for a bed of `bed_depth_m` in a bin of radius `bin_radius_m`.
struct BedCounts {
  std::int64_t soil_bodies = 0, stones = 0;
  double column_height_m = 0;  // insertion column height (lattice layers needed, with the sites stones block)
};
BedCounts bed_counts(const SoilSpec& s, double bin_radius_m);

/// Fills the cylinder r < bin_radius_m from z = 0: the stones first by RSA over the column, then
/// the soil bodies on the fcc lattice (sites a stone blocks are skipped). Returns the counts
/// placed and the column's top (an InputError only when the stones find no room).
BedCounts fill_cylinder(Simulation& sim, const SoilSpec& s, const SoilMaterials& m, double bin_radius_m,
                        std::uint64_t seed);

/// Surface height of a bed: the mean over square columns of width 2 r_max inside
/// `inner_radius_m` of the highest sphere top in each column, m.
double measure_surface_z(const SphereArrays& s, double inner_radius_m, double column_width_m);

/// Re-tags spheres after loading a bed: free spheres with radius ≥ the stone radius become
/// stones; soil bodies whose centre of mass is deeper than the layer top (below `surface_z_m`)
/// get the layer material (a clump as a whole). Returns the number of layer spheres.
std::size_t assign_soil_materials(Simulation& sim, const SoilSpec& s, const SoilMaterials& m, double surface_z_m);

/// Radii of `n` free spheres: lognormal about radius_m with log_sd, truncated (deterministic in
/// `seed`). Exposed for tests.
std::vector<double> lognormal_radii(const SoilSpec& s, std::size_t n, std::uint64_t seed);

}  // namespace auger::dem
