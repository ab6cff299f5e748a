#pragma once
// A portable 64-bit string hash for cache names and per-case seeds (std::hash differs between
// standard libraries, so it cannot name files that outlive one build).
//
// FNV-1a (Fowler, Noll, Vo) with the prime 1099511628211 and the offset basis
// 1469598103934665603. The published 64-bit basis is 14695981039346656037; this project has used
// the shorter one since its first bed cache, and keeps it so that cached beds, DEM caches and
// the seeds of the gap self-test stay the same. Any odd basis gives an equally good hash.
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace auger {

inline constexpr std::uint64_t kFnv1a64Basis = 1469598103934665603ull;

/// The hash `h` continued over `n` more bytes (a file hashed as it is written or read).
inline std::uint64_t fnv1a64_update(std::uint64_t h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

inline std::uint64_t fnv1a64(std::string_view s) {
  return fnv1a64_update(kFnv1a64Basis, s.data(), s.size());
}

}  // namespace auger
