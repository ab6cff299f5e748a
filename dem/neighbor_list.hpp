#pragma once
// Neighbour search: a cell grid and a Verlet half list with a skin (ARCHITECTURE.md "What makes
// the fastest CPU DEM codes fast").
//
// Row i (offsets[i] .. offsets[i+1]) holds the partners j > i whose centres are closer than
// r_i + r_j + range + skin, sorted by j, with the contact history of each pair beside it. At a
// rebuild the history of every touching pair is carried to the new list by a sorted merge
// (LAMMPS fix neigh/history), also across a re-sort of the spheres by cell.
#include <cstdint>
#include <utility>
#include <vector>

#include "dem/contact.hpp"
#include "dem/particles.hpp"

namespace auger::dem {

/// A uniform grid of cubic cells over the bounding box of the spheres; cell lists are
/// contiguous ranges of `sorted` (a counting sort, stable in sphere order).
struct CellGrid {
  Vector3 origin = Vector3::Zero();
  double cell_m = 1;
  int nx = 1, ny = 1, nz = 1;
  std::vector<int> cell_of;     // per sphere
  std::vector<int> cell_start;  // nx·ny·nz + 1
  std::vector<int> sorted;      // sphere indices ordered by cell

  /// `min_cell_m`: at least the largest cutoff, so the 27 surrounding cells hold every partner.
  void build(const std::vector<Vector3>& x, double min_cell_m);
  int index(int ix, int iy, int iz) const { return (iz * ny + iy) * nx + ix; }
};

class NeighborList {
 public:
  std::vector<int> offsets;  // n + 1
  std::vector<int> partner;  // j of each pair
  std::vector<ContactHistory> history;
  /// history[k].touching of each pair, kept beside it (the pair loop keeps both equal), so
  /// that a pair only within the skin is skipped without reading its 72-byte history.
  std::vector<std::uint8_t> touching;

  std::size_t pairs() const { return partner.size(); }
  /// Build from scratch (history all fresh). Pairs inside one clump are left out (no self
  /// contacts). `extra_m` = interaction range + skin.
  void build(const SphereArrays& s, const CellGrid& grid, double extra_m);
  /// Copy the history of every touching pair of `old` into this list. `new_index[o]` is the new
  /// slot of old sphere o (identity when nothing was re-sorted; new spheres simply have no
  /// history). A touching pair missing from the new list is beyond the interaction range: its
  /// history is dropped.
  void carry_history(const NeighborList& old, const std::vector<int>& new_index);
  /// Bytes of list storage per sphere (benchmark memory figure).
  double bytes_per_sphere() const;
  /// `touching` from the history (after the history was read from a checkpoint).
  void sync_touching();
};

/// Every pair closer than r_i + r_j + extra_m, by brute force, sorted (tests and `auger verify`).
std::vector<std::pair<int, int>> brute_force_pairs(const SphereArrays& s, double extra_m);
/// The same pairs as the engine's search finds them: a cell grid (cells of 2 r_max + extra_m)
/// and a list built from the current positions, sorted (compared with brute_force_pairs).
std::vector<std::pair<int, int>> cell_list_pairs(const SphereArrays& s, double extra_m);

}  // namespace auger::dem
