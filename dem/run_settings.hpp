#pragma once
// The settings every DEM scenario shares, read once from the configuration (dem/settings.hpp
// reads each scenario's own sections): [dem] as DemSettings, [output] as OutputSettings, and the
// merged configuration's text that result files store. The scenarios take these structs, never
// the raw Config (STYLE.md: read the configuration once, at the command's boundary).
#include <cstdint>
#include <string>

#include "dem/simulation.hpp"
#include "dem/time_step.hpp"

namespace auger {
class Config;
}

namespace auger::dem {

/// [dem]: the engine's settings, the time-step rule and the checkpoint interval.
struct DemSettings {
  Vector3 gravity_m_s2 = Vector3(0, 0, -9.81);  // dem.gravity_m_s2
  double skin_m = 0.0008;                       // dem.skin_m
  int sort_interval_steps = 1000;               // dem.sort_interval_steps
  bool contact_lanes = true;                    // dem.contact_lanes
  double max_speed_m_s = 100.0;                 // dem.max_speed_m_s
  double wear_coefficient = 0;                  // dem.wear_coefficient (Archard K)
  double blade_hardness_pa = 1;                 // dem.blade_hardness_pa (Archard H)
  StepSettings step;                            // dem.time_step_fraction, dem.jkr_adhesion_steps
  std::int64_t checkpoint_interval_steps = 0;   // dem.checkpoint_interval_steps (0: none)

  /// The engine's settings with time step `dt_s` (the scenario sets the guard domain).
  SimulationSettings engine(double dt_s) const;
};

/// [dem] with range checks (InputError: file, key, value, what was expected).
DemSettings read_dem(const Config& cfg);

/// [output]: what a scenario writes into its output folder (dem/output.hpp RunOutput).
struct OutputSettings {
  double snapshot_interval_s = 0.02;  // output.snapshot_interval_s
  double series_interval_s = 0.02;    // output.series_interval_s
  bool paraview = true;               // output.paraview
  bool hdf5 = true;                   // output.hdf5
};

/// [output] with range checks.
OutputSettings read_output(const Config& cfg);

/// What every scenario run carries besides its own sections.
struct RunSettings {
  DemSettings dem;
  OutputSettings output;
  std::string config_toml;  // the merged configuration (Config::to_toml), stored in result files
};

/// [dem], [output] and the configuration's text.
RunSettings read_run_settings(const Config& cfg);

}  // namespace auger::dem
