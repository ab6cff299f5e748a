#pragma once
// The project's one run cache: a folder of results, one file per key. A file's name is
// `<prefix><16 hex digits of FNV-1a 64 of the key text><suffix>`, so a result made once is found
// again by any later run, process or machine that builds the same key text. The key text must
// hold everything the result depends on (config text, operating point, seed, ...); the reader
// still checks what it can of the file, since two keys may share a hash.
//
// Used by: the drill's settled-bed cache (`bed_*.csv`, dem/scenario_drill.cpp), the gap
// diagnosis's DEM runs (`dem_*.csv`, gap/dem_simulator.cpp), the calibration's virtual tests
// (`<hash>.json`, calibrate/workflow.cpp RunStore) and the optimizer's point folders
// (optimize/drill_chain.cpp, which keeps the last 6 digits in a readable name).
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace auger {

/// 16 lower-case hex digits of fnv1a64(key) (core/hash.hpp).
std::string key_hash_hex(std::string_view key);

class KeyedFiles {
 public:
  /// Disabled: no folder, find() finds nothing and store() stores nothing.
  KeyedFiles() = default;
  KeyedFiles(std::filesystem::path dir, std::string prefix, std::string suffix);

  bool enabled() const { return !dir_.empty(); }
  const std::filesystem::path& dir() const { return dir_; }
  /// Where the result of `key` is (or would be) stored; empty when disabled.
  std::filesystem::path path(std::string_view key) const;
  /// The stored file of `key`, if there is one.
  std::optional<std::filesystem::path> find(std::string_view key) const;
  /// Writes `content` as the file of `key`, atomically (the folder is made when missing), and
  /// returns its path; does nothing and returns an empty path when disabled.
  std::filesystem::path store(std::string_view key, std::string_view content) const;

 private:
  std::filesystem::path dir_;
  std::string prefix_, suffix_;
};

}  // namespace auger
