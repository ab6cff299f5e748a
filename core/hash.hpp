#pragma once
// A portable 64-bit string hash for cache names and per-case seeds (std::hash differs between
// standard libraries, so it cannot name files that outlive one build).
//
// FNV-1a (Fowler, Noll, Vo) with the prime 1099511628211 and the offset basis
// 1469598103934665603. The published 64-bit basis is 14695981039346656037; this project has used
// the shorter one since its first bed cache, and keeps it so that cached beds, DEM caches and
// the seeds of the gap self-test stay the same. Any odd basis gives an equally good hash.
#include <cstdint>
#include <string_view>

namespace auger {

inline std::uint64_t fnv1a64(std::string_view s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace auger
