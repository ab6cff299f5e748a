#pragma once
// The virtual repose-angle test (`scenario.kind = "repose"`): the seed paper's lifting-plate test
// (§2.4.3). A cube of side `box_m` whose +x side is a steel plate; the back (x = 0), the two side
// walls and the floor are steel planes. The side planes and the floor are infinite, so the soil
// that flows out under the lifted plate runs out onto a floor that extends beyond the box, in a
// channel as wide as the box. Particles: `bodies` clumps of one to four equal spheres
// (dem/clump.hpp seed_paper_templates: centres one radius apart, in a line, a triangle and a
// tetrahedron; mixed by `clump_weights`), generated at `rate_per_s` in the box footprint up to
// `fill_height_m`. Δt = dem.time_step_fraction of the Rayleigh step of one sphere.
//
// Sequence: generation (bodies / rate), `settle_s`, then the plate rises at `lift_speed_m_s`
// until its bottom edge is `lift_height_m` above the floor, then `after_lift_s` more.
//
// Which heap: the one that stays in the box against the back wall, measured from the back wall
// (its crest) down to the toe of the run-out outside the box (s from 0 to box_m + runout_m).
// That is the slope the paper's tilt gauge reads on Figure 3: the back wall holds its crest, so
// it is a single straight face; the outer heap has no wall behind it and its shape depends on
// how far the flow ran, which the paper does not give. The paper poured soil "until the cube was
// completely filled"; with this clump mix (1.9 sphere volumes per body on average) 2000 bodies
// fill the 100 mm cube to about 190 mm and only ~1700 find room in the factory region, so the run
// reports `bodies_requested` against `bodies`, and `overfilled` when the fill is above the plate.
// The flow is one-sided, so only one side exists. A run is flagged `standing_face` when fewer than
// `standing_outflow_fraction` of the particles left the box (the soil did not flow) or when the
// angle measurement found no slope.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "dem/repose_angle.hpp"
#include "dem/scenarios.hpp"
#include "dem/settings.hpp"

namespace auger::dem {

struct ReposeRun {
  std::uint64_t seed = 0;
  ReposeMeasurement angle;
  bool standing_face = false;   // no flow, or no slope found
  double outflow_fraction = 0;  // particles (bodies) with their centre of mass beyond the box
  double fill_height_m = 0;     // highest sphere top before the lift
  bool overfilled = false;      // fill_height_m above the plate: soil above the plate top is
                                // unsupported from the start (the paper filled the cube to its top)
  std::size_t bodies = 0, spheres = 0;
  std::size_t bodies_requested = 0;  // repose.bodies; more than `bodies` when the factory region
                                     // was full (a skipped body is logged as a warning)
  std::int64_t steps = 0;
  double time_step_s = 0;
  std::string step_constraint;  // what set Δt (ChosenStep::constraint)
  double wall_s = 0;
  double particle_steps_per_s = 0;  // spheres × steps / wall time
  bool healing = false;             // [bonds.healing] on in the heap ("repose" in bonds.scenarios)
  std::int64_t bonds_healed =
      0;  // heals in the heap (a heal stops the run: its step is the contacts')
  std::size_t heal_candidates =
      0;  // pairs pressed above the healing stress at the end, not yet healed
};

/// One repose run (settings from read_repose, dem/settings.hpp) with insertion seed `seed`;
/// writes HDF5/ParaView into `out_dir` unless empty. `threads`: OpenMP threads of this run (the
/// caller's setting is restored afterwards).
ReposeRun simulate_repose(const ReposeSettings& s, std::uint64_t seed, int threads, bool quiet,
                          const std::filesystem::path& out_dir = {});

/// `repose.seeds` runs (seeds opt.seed, opt.seed + 1, ...) and their summary: `repose_angle_deg`
/// (mean), `repose_angle_sd_deg`, `seeds`, `per_seed` (angle, r2, standing_face, outflow...),
/// `standing_face` (any run), plus the common `auger run` keys. Per-seed output goes to
/// opt.out_dir/seed_<seed>/.
nlohmann::json run_repose(const ReposeSettings& settings, const ScenarioOptions& opt);

}  // namespace auger::dem
