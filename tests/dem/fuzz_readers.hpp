#pragma once
// Fuzz drivers of the DEM readers, shared by test_readers_fuzz.cpp (quick) and
// slow_readers_fuzz.cpp: the bed CSV ([bed] from_csv, load_bed_csv) and the checkpoint
// (Simulation::load_checkpoint), from mutants of files a small peer bed writes. An accepted
// input must also run a few steps.
#include <filesystem>
#include <stdexcept>
#include <string>

#include "core/config.hpp"
#include "dem/scenarios.hpp"
#include "dem/simulation.hpp"
#include "tests/fuzz/mutation.hpp"

namespace auger::fuzz {

/// The small bed of tests/dem/test_engine.cpp: 5 × 5 × 2 spheres of the peer case.
inline Config fuzz_bed_config(const std::string& from_csv = "") {
  std::vector<std::string> sets{"bed.box_m=[0.03, 0.03, 0.2]",
                                "bed.fill_hi_m=[0.0275, 0.0275, 0.01]"};
  if (!from_csv.empty()) sets.push_back("bed.from_csv=\"" + from_csv + "\"");
  return Config::from_string("", "fuzz", sets);
}

inline FuzzCounts fuzz_bed_csv(int inputs, std::uint64_t seed) {
  const auto dir = fuzz_dir("bed_csv");
  const auto valid_file = dir / "valid_bed.csv", file = dir / "bed.csv";
  {
    auto sim = dem::make_bed(fuzz_bed_config(), 1);
    sim->run(20);
    sim->write_bed_csv(valid_file);
  }
  const std::string valid = read_bytes(valid_file);
  const Config cfg = fuzz_bed_config(file.string());
  return run_fuzz("bed_csv", valid, true, inputs, seed, [&](const std::string& bytes) {
    write_bytes(file, bytes);
    auto sim = dem::make_bed(cfg, 1);
    sim->run(3);
  });
}

inline FuzzCounts fuzz_checkpoint(int inputs, std::uint64_t seed) {
  const auto file = fuzz_dir("checkpoint") / "checkpoint.bin";
  const Config cfg = fuzz_bed_config();
  {
    auto sim = dem::make_bed(cfg, 1);
    sim->run(30);
    sim->save_checkpoint(file);
  }
  const std::string valid = read_bytes(file);
  return run_fuzz("checkpoint", valid, false, inputs, seed, [&](const std::string& bytes) {
    write_bytes(file, bytes);
    auto sim = dem::make_bed(cfg, 2);
    sim->load_checkpoint(file);
    if (bytes != valid)
      throw std::logic_error("a changed checkpoint was loaded (its checksum should refuse it)");
    sim->run(3);
  });
}

}  // namespace auger::fuzz
