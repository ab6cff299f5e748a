#pragma once
// Scenarios built on the engine (CLI.md `auger run`): each is a small composition of
// Simulation set-up, hooks and a summary. Each takes its typed settings (dem/settings.hpp), read
// once from the Config by run_scenario; later scenarios (repose, drill, cone) reuse
// DemSettings::engine, make_bed / load_bed_csv and the output helper in the same way.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "dem/settings.hpp"
#include "dem/simulation.hpp"
#include "dem/soil.hpp"

namespace auger {
class Config;
}

namespace auger::dem {

// ---- the soil-bin scenarios (drill, cone): one place for their shared rules
/// The instability guard's box reaches this far beyond the bin's wall, floor and top, m.
inline constexpr double kBinGuardMargin_m = 0.5;
/// Surface height and packing are measured inside this fraction of the bin radius (wall effect).
inline constexpr double kBinInnerFraction = 0.8;
/// Progress is reported every this many steps.
inline constexpr int kProgressEverySteps = 200;

/// The guard box of a bin of radius `bin_radius_m` whose contents reach `top_m`.
inline void set_bin_guard_box(SimulationSettings& s, double bin_radius_m, double top_m) {
  const double r = bin_radius_m + kBinGuardMargin_m;
  s.domain_lo_m = Vector3(-r, -r, -kBinGuardMargin_m);
  s.domain_hi_m = Vector3(r, r, top_m + kBinGuardMargin_m);
}

struct ScenarioOptions {
  int threads = 1;
  std::uint64_t seed = 1;
  bool quiet = false;
  std::filesystem::path out_dir;  // empty: write nothing
};

/// The implemented `scenario.kind` values.
const std::vector<std::string_view>& scenario_kinds();

/// Read a bed from CSV (columns x,y,z,radius and optionally clump: rows with the same clump id
/// ≥ 0 become one rigid clump of those spheres; -1 or no column: free spheres). Returns the
/// number of bodies added. InputError naming the file on bad content.
std::size_t load_bed_csv(Simulation& sim, const std::filesystem::path& path, int material);
/// The soil bed file of the drill's bed cache and of a cone run's `bed.csv`: the engine's columns
/// (x,y,z,radius,clump, readable by load_bed_csv) plus the body state that makes reloading exact
/// and fast: `material` (0 soil, 1 stone), `kind` (spheres in the clump template, 1 for a free
/// sphere), the clump's COM and body → world quaternion. Bodies whose COM is above `level_z` are
/// left out (levelling). Written atomically.
void write_soil_bed(const Simulation& sim, const SoilMaterials& m, double level_z,
                    const std::filesystem::path& path);
/// Loads a bed: the exact path for files written by write_soil_bed (clumps of the seed paper's
/// templates at `spec.radius_m`, stones), load_bed_csv (soil material) for any other CSV of
/// positions and radii. Returns the bodies added; InputError naming the file and row on bad rows.
std::size_t load_soil_bed(Simulation& sim, const SoilSpec& spec, const SoilMaterials& m,
                          const std::filesystem::path& path);
/// The checks every bed file passes before its spheres are added (InputError naming the file and
/// row): finite positions and radii > 0, inside the simulation domain, no two spheres of
/// different bodies overlapping by more than half the smaller radius (clump = −1: a free sphere).
void check_bed_rows(const Simulation& sim, const std::filesystem::path& path,
                    const std::vector<double>& x, const std::vector<double>& y,
                    const std::vector<double>& z, const std::vector<double>& r,
                    const std::vector<double>& clump);

/// The peer soil bed (bench/peers/README.md): lattice with random offsets (or [bed] from_csv),
/// five planar walls, the peer materials and pair properties, Δt = bed.time_step_s.
std::unique_ptr<Simulation> make_bed(const BedSettings& b, std::uint64_t seed);
/// make_bed(read_bed(cfg), seed): a command boundary for tests and verification cases.
std::unique_ptr<Simulation> make_bed(const Config& cfg, std::uint64_t seed);

struct BedResult {
  std::size_t particles = 0;
  std::int64_t settle_steps = 0, timed_steps = 0;
  double settle_wall_s = 0, timed_wall_s = 0;
  double particle_steps_per_s = 0;  // particles × timed steps / wall time of the timed phase
  double bytes_per_particle = 0;
  double mean_contacts = 0;
  double kinetic_energy_j = 0;
  double bed_height_m = 0;  // highest sphere top after the run
  std::int64_t rebuilds = 0;
};
/// Settle then time the bed. `settle_steps`/`timed_steps` < 0: take them from [bed].
BedResult run_bed(const BedSettings& b, const ScenarioOptions& opt, std::int64_t settle_steps = -1,
                  std::int64_t timed_steps = -1);

/// A normal impact: a sphere on a plane, or two equal spheres head-on.
struct ImpactSpec {
  Material sphere, wall;
  PairProperties pair;
  double radius_m = 0.002, speed_m_s = 0.5;
  bool on_wall = true;
  double time_step_fraction = 0.01;  // of T_R
};
struct ImpactResult {
  double contact_time_s = 0;        // from the overlap's zero crossings (interpolated)
  double restitution = 0;           // separation / approach normal speed
  double max_force_n = 0;           // largest normal contact force
  double hertz_contact_time_s = 0;  // closed form (elastic) for comparison
  double dt_s = 0;
  std::int64_t steps = 0;
};
ImpactResult simulate_impact(const ImpactSpec& spec);
ImpactSpec read_impact(const Config& cfg);

/// Run the scenario named by scenario.kind and return its summary (CLI.md keys): the command
/// boundary, where the scenario's settings are read (read_drill, read_cone, ...).
nlohmann::json run_scenario(const Config& cfg, const ScenarioOptions& opt);

}  // namespace auger::dem
