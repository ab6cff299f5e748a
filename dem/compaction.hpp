#pragma once
// Bed preparation shared by the cone and drill scenarios: filling and settling a cylinder bin,
// in one fill or in lifts ([soil.lifts]), and compaction by a surcharge piston.
//
// A soil bin is prepared in lifts: fill a layer, compact it, fill the next. Lift k holds the soil
// of a settled layer soil.lifts.thickness_m[k] thick (dem/soil.hpp SoilSpec::lift), is filled on
// the insertion lattice above the highest sphere of the lifts below, settles for the scenario's
// settle time, and is pressed by the piston to soil.lifts.pressure_pa[k] (0: no piston). The
// lower lifts are pressed again, through the upper ones, by every later piston (their stress is
// then less than the upper lift's pressure plus the overburden: a lift is overconsolidated to the
// largest vertical stress it saw).
//
// The piston (dem/CONE.md): a horizontal plane over the whole bin (normal −z, the wall material)
// starts just above the highest sphere and moves down at a constant speed until the bed pushes
// back with p·A, stays there for hold_s, rises at the same speed until it carries no load, is
// parked above everything, and the bed relaxes for relax_s. Displacement control, not a force
// servo: a stiff granular bed under a fast force loop oscillates (the loop must be slower than a
// contact, ~1 ms here), while a slow constant-speed piston is quasi-static (inertial number ~1e-3
// at 0.05 m/s) and stable. The held pressure relaxes somewhat; its mean is reported.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dem/soil.hpp"

namespace auger::dem {

struct PistonSpec {
  double pressure_pa = 0, speed_m_s = 0.05, hold_s = 0.05, relax_s = 0.05;
  std::string key;  // the config key of the pressure, named when the bed never carries it
};

struct CompactionResult {
  double peak_pressure_pa = 0, hold_pressure_pa = 0, travel_m = 0;
  std::int64_t steps = 0;
};

/// The bin and its walls for bed preparation: the piston covers r < radius_m, is made of
/// `wall_material` and is parked at park_z_m (above every sphere and the insertion columns).
struct BedBin {
  double radius_m = 0;
  int wall_material = 0;
  double park_z_m = 0;
};

/// One piston load–hold–unload–relax cycle (see the file comment). `plane` is the piston's index
/// in sim.planes(): −1 adds one (and sets it), otherwise that plane is moved and reused. A RunError
/// when the piston comes down to the height at which the spheres would fill the bin as a solid
/// (solid fraction 1) without reaching the pressure.
CompactionResult compact_bed(Simulation& sim, const PistonSpec& p, const BedBin& bin,
                             double surface_z_m, double d_max_m, bool quiet, int& plane);

/// What happened to one lift.
struct LiftResult {
  double thickness_m = 0, pressure_pa = 0;
  std::int64_t bodies = 0;
  double surface_settled_m = 0;  // surface after the lift settled
  double surface_m = 0;          // after its piston (= surface_settled_m without one)
  CompactionResult piston;
};

struct BedBuild {
  BedCounts counts;               // bodies placed (over all lifts); column height of the first fill
  std::vector<LiftResult> lifts;  // one per soil.lifts lift, bottom first; empty without lifts
  std::int64_t steps = 0;         // settling and piston steps
  int piston_plane = -1;          // the lifts' piston (−1: none added)
};

/// Surface height of a bed for bed preparation: measure_surface_z inside 0.8 of the bin radius
/// over columns one largest particle diameter wide.
double bed_surface_z(const Simulation& sim, const SoilSpec& s, double bin_radius_m);

/// Fills the bin with the soil of `s` and settles it for settle_s (without lifts: one fill from
/// z = 0 with `seed`, exactly as fill_cylinder then settle); with lifts each lift is filled (seed
/// of lift k: seed + k × a large prime; lift 0 has `seed`), settled for settle_s and compacted.
/// `add_walls` is called once, after the first fill and before any step (a mesh bin's broad
/// phase needs the largest sphere radius). Progress is labelled with `label`.
BedBuild build_bed(Simulation& sim, const SoilSpec& s, const SoilMaterials& m, const BedBin& bin,
                   std::uint64_t seed, double settle_s, bool quiet, const std::string& label,
                   const std::function<void()>& add_walls);

}  // namespace auger::dem
