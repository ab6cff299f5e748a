#pragma once
// Run output of a scenario (ARCHITECTURE.md io/): HDF5 results (config stored, per-step series,
// snapshots), ParaView .pvd series of .vtp particles (radius, velocity, clump id, contact count)
// and meshes (cell data per triangle and snapshot: load of the last step, impulses, sliding
// distance, wear depth and volume, mean normal pressure since the previous snapshot), checkpoints.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "dem/run_settings.hpp"
#include "dem/simulation.hpp"

namespace auger::io {
class H5Results;
class PvdSeries;
}  // namespace auger::io

namespace auger::dem {

class RunOutput {
 public:
  /// [output] (snapshot and series intervals, paraview, hdf5) and dem.checkpoint_interval_steps
  /// of `run`; the HDF5 file stores run.config_toml.
  RunOutput(const RunSettings& run, std::filesystem::path out_dir, std::uint64_t seed,
            const Simulation& sim);
  ~RunOutput();
  /// Call after every step: writes what is due.
  void after_step(const Simulation& sim);
  /// Final snapshot, per-triangle arrays, checkpoint; closes the HDF5 file (renamed into place).
  void finish(const Simulation& sim);

 private:
  void snapshot(const Simulation& sim);
  void sample(const Simulation& sim);

  std::filesystem::path dir_;
  double snapshot_interval_s_, series_interval_s_;
  double next_snapshot_s_ = 0, next_sample_s_ = 0;
  std::int64_t checkpoint_interval_ = 0;
  int snapshots_ = 0;
  std::unique_ptr<io::H5Results> h5_;
  std::unique_ptr<io::PvdSeries> particles_pvd_;
  std::vector<std::unique_ptr<io::PvdSeries>> mesh_pvd_;
  std::vector<std::vector<double>>
      last_impulse_ns_;  // per mesh: normal impulses at the previous snapshot
  double last_snapshot_s_ = 0;
};

}  // namespace auger::dem
