#include "core/keyed_files.hpp"

#include <fmt/format.h>

#include "core/files.hpp"
#include "core/hash.hpp"

namespace auger {

std::string key_hash_hex(std::string_view key) { return fmt::format("{:016x}", fnv1a64(key)); }

KeyedFiles::KeyedFiles(std::filesystem::path dir, std::string prefix, std::string suffix)
    : dir_(std::move(dir)), prefix_(std::move(prefix)), suffix_(std::move(suffix)) {}

std::filesystem::path KeyedFiles::path(std::string_view key) const {
  if (!enabled()) return {};
  return dir_ / (prefix_ + key_hash_hex(key) + suffix_);
}

std::optional<std::filesystem::path> KeyedFiles::find(std::string_view key) const {
  if (!enabled()) return std::nullopt;
  std::filesystem::path p = path(key);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec)) return std::nullopt;
  return p;
}

std::filesystem::path KeyedFiles::store(std::string_view key, std::string_view content) const {
  if (!enabled()) return {};
  ensure_directory(dir_);
  std::filesystem::path p = path(key);
  write_file_atomic(p, content);
  return p;
}

}  // namespace auger
