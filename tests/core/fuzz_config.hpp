#pragma once
// Fuzz drivers of the config readers (TOML file, --set), shared by test_config_fuzz.cpp (quick)
// and slow_config_fuzz.cpp: mutants of the built-in default as a user file, and of --set lines.
#include <filesystem>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "tests/fuzz/mutation.hpp"

namespace auger::fuzz {

/// The whole schema, mutated, as a user's config file (Config::load, as `auger run FILE`).
inline FuzzCounts fuzz_config_file(int inputs, std::uint64_t seed) {
  const auto file = fuzz_dir("config") / "config.toml";
  const std::string valid(default_config_text());
  return run_fuzz("config_toml", valid, true, inputs, seed, [&](const std::string& bytes) {
    write_bytes(file, bytes);
    const Config c = Config::load(file);
    // Accepted: it is a complete, checked config that round-trips through its TOML text.
    const Config again = Config::from_string(c.to_toml(), "round trip");
    if (again.to_toml() != c.to_toml())
      throw std::logic_error("the accepted config does not round-trip");
  });
}

/// `--set key=value` lines, mutated.
inline FuzzCounts fuzz_config_sets(int inputs, std::uint64_t seed) {
  const std::string valid =
      "drill.speed_rpm=250\nsoil.clump_weights=[1.0, 0.0, 0.5, "
      "0.0]\nauger.tip=\"flat\"\noutput.paraview=false\n"
      "optimize.evaluation.set=[\"drill.depth_m=0.05\"]\nfem.cells_radial=3";
  return run_fuzz("config_set", valid, true, inputs, seed, [&](const std::string& bytes) {
    std::vector<std::string> sets;
    std::size_t start = 0;
    for (std::size_t i = 0; i <= bytes.size(); ++i)
      if (i == bytes.size() || bytes[i] == '\n')
        sets.push_back(bytes.substr(start, i - start)), start = i + 1;
    (void)Config::from_string("", "fuzz", sets);
  });
}

}  // namespace auger::fuzz
