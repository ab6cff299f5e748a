#pragma once
// Atomic result files: everything is written under a temporary name in the same folder and
// renamed into place, so a killed run never leaves a half-written result.
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string_view>

namespace auger {

/// Write `text` to `path` atomically (temporary file + fsync + rename). Throws RunError.
void write_file_atomic(const std::filesystem::path& path, std::string_view text);

/// Let `writer` produce the file at a temporary path, then rename it onto `path`.
/// For libraries that write files themselves (HDF5, VTK, deal.II).
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& tmp)>& writer);

/// Write a JSON object (pretty, 2 spaces) atomically.
void write_json_atomic(const std::filesystem::path& path, const nlohmann::json& j);

/// Read a whole file; InputError naming the file when it cannot be read.
std::string read_file(const std::filesystem::path& path);

/// Create `dir` (and parents); RunError when impossible.
void ensure_directory(const std::filesystem::path& dir);

}  // namespace auger
