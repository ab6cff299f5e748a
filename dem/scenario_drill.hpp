#pragma once
// The soil-bin drilling simulation (`scenario.kind = "drill"`, [drill] and [soil]): the seed
// paper's §3.2 virtual test. A Ø200 mm cylinder bin (triangle mesh) is filled with the soil of
// [soil] on the insertion lattice and settles for drill.settle_s (or is made in lifts,
// [soil.lifts]: each lift filled, settled for drill.settle_s and pressed by a piston;
// dem/compaction.hpp); bodies above soil.bed_depth_m are removed (levelling) and the bed is saved
// as CSV in the bed cache, keyed by a hash of every bed-relevant setting, so that a study makes
// each bed once and drills it many times. A drilling run loads the bed, measures its surface, puts
// the [auger] tip drill.start_clearance_m above it and turns it clockwise seen from above (−ω e_z,
// the flight lifts the soil) at drill.speed_rpm while feeding it down at drill.feed_m_s until the
// tip is drill.depth_m below the surface; then it may turn there for drill.dwell_s and withdraw at
// drill.withdraw_m_s to its start height. Samples never span two phases (DrillPhase).
//
// Loads (dem/auger_loads.hpp, PHYSICS.md signs): M is the drive torque on the whole auger (the
// exact Σ (x_c − p) × F of its contacts about the axis); Fx, Fy, Fz are the blade's (flight
// triangles, each triangle's force of the step at its centroid) in the frame turning with the
// blade: Fx > 0 opposes the rotation, Fy > 0 opposes the feed, Fz > 0 inward. Samples are means
// over drill.sample_interval_s (a data logger's box filter); the time before the first contact
// has exactly zero load.
#include <array>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "dem/auger_loads.hpp"
#include "dem/scenarios.hpp"
#include "dem/settings.hpp"
#include "dem/soil.hpp"

namespace auger::dem {

/// Phases of a run: the tip above the mean surface while feeding (approach), feeding in the soil
/// (cutting), turning at depth without feed (drill.dwell_s), moving up at drill.withdraw_m_s until
/// the tip is back at its start height.
enum class DrillPhase : int { kApproach = 0, kCutting = 1, kDwell = 2, kWithdraw = 3 };
constexpr int kDrillPhases = 4;
const char* drill_phase_name(DrillPhase p);

struct PhaseTiming {
  std::int64_t steps = 0;
  double wall_s = 0;
};

struct DrillSample {
  double t_s = 0;
  double depth_m = 0;     // tip below the surface (negative above it)
  double torque_nm = 0;   // M of the whole auger (drive torque)
  AugerLoads blade;       // flight: M (centroid lever arms), Fx, Fy, Fz
  double auger_fy_n = 0;  // axial resistance of the whole auger (flight + tip + shaft)
  double power_w =
      0;  // M ω + Fy v (blade Fy, v the feed speed of the phase: 0 in dwell, < 0 withdrawing)
  DrillPhase phase = DrillPhase::kApproach;
  double power_paper_kw = 0;  // M n / 9550
};

struct DrillResult {
  std::vector<DrillSample> samples;
  double surface_z_m = 0;
  std::size_t particles = 0, spheres = 0, stones = 0, layer_spheres = 0;
  std::int64_t steps = 0;
  double time_step_s = 0, wall_s = 0, particle_steps_per_s = 0;
  double max_step_torque_nm = 0;  // largest single-step M
  double bed_wall_s = 0;          // making the bed (0 when it came from the cache or a CSV)
  bool bed_from_cache = false;
  std::filesystem::path bed_csv;
  double first_contact_depth_m = 0;  // tip depth at the first sample with a load (NaN if none)
  std::array<PhaseTiming, kDrillPhases> phases{};  // steps and wall time per DrillPhase
  nlohmann::json
      bonds;  // [bonds] summary (dem/bonded_bed.hpp): formed, broken by depth, Δt constraint
};

/// Δt of a drilling run (choose_time_step): drill.time_step_s, or dem.time_step_fraction × the
/// smallest Rayleigh step over the soil spheres (and stones), capped by the JKR adhesion limit
/// (dem.jkr_adhesion_steps) of the soil's cohesive pairs. Warns (or refuses) by the contact time
/// at the auger's tip speed.
ChosenStep drill_time_step(const DrillSettings& d);

/// The bed for these settings: drill.bed_csv, else the cache entry, else made now (and cached).
/// Returns the CSV path; `made_wall_s` gets the time spent making it (0 if reused).
std::filesystem::path prepare_bed(const DrillSettings& d, std::uint64_t seed, int threads,
                                  bool quiet, double& made_wall_s, bool& from_cache);

/// One drilling run (settings from read_drill, dem/settings.hpp); writes series CSV,
/// drill_loads.h5, plots and the ParaView series into opt.out_dir unless it is empty.
DrillResult simulate_drill(const DrillSettings& d, const ScenarioOptions& opt);

/// Summary keys of CLI.md from a result (max/mean over the samples with the tip in the soil).
nlohmann::json drill_summary(const DrillSettings& d, const DrillResult& r);

/// simulate_drill + drill_summary (the `auger run` entry).
nlohmann::json run_drill(const DrillSettings& d, const ScenarioOptions& opt);

}  // namespace auger::dem
