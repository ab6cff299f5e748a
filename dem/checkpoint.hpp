#pragma once
// The checkpoint file of the DEM engine (Simulation::save_checkpoint / load_checkpoint), format
// AUGDEM07:
//
//   magic    8 bytes "AUGDEM07": "AUGDEM" names the file kind, the last two digits the format
//            version (kCheckpointVersion)
//   fields   in a fixed order, each: tag length (1 byte), tag (ASCII, e.g. "spheres.x"),
//            element type (1 byte: 'd' f64, 'l' i64, 'i' i32, 'b' u8, 'c' char), element size
//            in bytes (u32; e.g. 24 for a Vector3 of 3 f64), element count (u64), then the
//            elements (little-endian, as the machine writes them)
//   checksum FNV-1a (core/hash.hpp) of every byte after the magic, 8 bytes
//
// The reader checks each field's tag, type and element size against what it expects, so a file
// of another version, a foreign file or a changed layout is refused with one line naming the
// file, what was found and what was expected, instead of being read as raw memory.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace auger::dem {

/// The format version written into the magic ("AUGDEM07"). History: 03 checksum and rolling
/// history; 04 cylinder walls; 05 parallel bonds; 06 named, typed, sized fields; 07 per-bond
/// strength, heal and break counts and the healing state (this layout).
inline constexpr int kCheckpointVersion = 7;

/// One field of a checkpoint file as stored (for tests and tools that inspect a file).
struct CheckpointField {
  std::string tag;
  char type = 0;  // 'd', 'l', 'i', 'b' or 'c'
  std::uint32_t element_bytes = 0;
  std::uint64_t count = 0;
  std::uint64_t offset = 0;  // file offset of the field's first byte (its tag length)
};

/// The fields of a checkpoint file in order, without checking the checksum. InputError when the
/// file is not an AUGDEM07 checkpoint or a field runs past its end.
std::vector<CheckpointField> checkpoint_fields(const std::filesystem::path& path);

}  // namespace auger::dem
