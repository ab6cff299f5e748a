#include "dem/neighbor_list.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>

namespace auger::dem {

namespace {
/// Upper bound on the number of cells per sphere, so one sphere far from the others (before the
/// instability guard catches it) cannot make the grid huge: the cells are enlarged instead.
constexpr double kMaxCellsPerSphere = 8.0;
}  // namespace

void CellGrid::build(const std::vector<Vector3>& x, double min_cell_m) {
  const std::size_t n = x.size();
  Vector3 lo = Vector3::Constant(0), hi = Vector3::Constant(0);
  if (n > 0) {
    lo = x[0];
    hi = x[0];
    for (const auto& p : x) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  cell_m = min_cell_m;
  const Vector3 extent = hi - lo;
  const double max_cells = std::max(27.0, kMaxCellsPerSphere * static_cast<double>(n));
  for (;;) {
    const double cells = (std::floor(extent.x() / cell_m) + 1) *
                         (std::floor(extent.y() / cell_m) + 1) *
                         (std::floor(extent.z() / cell_m) + 1);
    if (cells <= max_cells) break;
    cell_m *= 1.25;
  }
  origin = lo;
  nx = static_cast<int>(extent.x() / cell_m) + 1;
  ny = static_cast<int>(extent.y() / cell_m) + 1;
  nz = static_cast<int>(extent.z() / cell_m) + 1;
  const int ncell = nx * ny * nz;
  cell_of.resize(n);
  const double inv = 1.0 / cell_m;
  for (std::size_t i = 0; i < n; ++i) {
    const Vector3 r = (x[i] - origin) * inv;
    // Clamped both ways: a sphere gone NaN (the guard stops the run after this step) must not
    // index outside the grid.
    const int ix = std::clamp(static_cast<int>(r.x()), 0, nx - 1);
    const int iy = std::clamp(static_cast<int>(r.y()), 0, ny - 1);
    const int iz = std::clamp(static_cast<int>(r.z()), 0, nz - 1);
    cell_of[i] = index(ix, iy, iz);
  }
  cell_start.assign(ncell + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++cell_start[cell_of[i] + 1];
  for (int c = 0; c < ncell; ++c) cell_start[c + 1] += cell_start[c];
  sorted.resize(n);
  std::vector<int> fill(cell_start.begin(), cell_start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) sorted[fill[cell_of[i]]++] = static_cast<int>(i);
}

void NeighborList::build(const SphereArrays& s, const CellGrid& grid, double extra_m) {
  const int n = static_cast<int>(s.size());
  offsets.assign(n + 1, 0);
  std::vector<int> count(n, 0);
  // Two passes (count, then fill) so the CSR layout is the same for any thread count.
  auto visit = [&](int i, auto&& emit) {
    const int c = grid.cell_of[i];
    const int iz = c / (grid.nx * grid.ny), iy = (c / grid.nx) % grid.ny, ix = c % grid.nx;
    const Vector3 xi = s.x[i];
    const double ri = s.radius[i];
    const int ci = s.clump[i];
    for (int dz = -1; dz <= 1; ++dz) {
      const int z = iz + dz;
      if (z < 0 || z >= grid.nz) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        const int y = iy + dy;
        if (y < 0 || y >= grid.ny) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = ix + dx;
          if (xx < 0 || xx >= grid.nx) continue;
          const int cell = grid.index(xx, y, z);
          const int first = grid.cell_start[cell], end = grid.cell_start[cell + 1];
          // A cell lists its spheres in ascending index: one whose last is not above i holds no
          // partner of row i (after a re-sort, about half of the 27 cells).
          if (end == first || grid.sorted[end - 1] <= i) continue;
          for (int k = first; k < end; ++k) {
            const int j = grid.sorted[k];
            if (j <= i) continue;
            if (ci >= 0 && s.clump[j] == ci) continue;  // no contacts inside one clump
            const double cut = ri + s.radius[j] + extra_m;
            if ((xi - s.x[j]).squaredNorm() < cut * cut) emit(j);
          }
        }
      }
    }
  };
  // One search pass: each thread lists the partners of its contiguous rows into its own buffer
  // (each row sorted by j), then the rows are laid out by their counts and copied into place.
  // The layout is the same for any thread count.
  const int nthreads = n >= 2048 ? omp_get_max_threads() : 1;
  std::vector<std::vector<int>> found(nthreads);
#pragma omp parallel num_threads(nthreads)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    const int lo = static_cast<int>(static_cast<long>(n) * t / nt),
              hi = static_cast<int>(static_cast<long>(n) * (t + 1) / nt);
    std::vector<int>& mine = found[t];
    mine.reserve(static_cast<std::size_t>(hi - lo) * 8);  // about twice a dense bed's pairs per row
    for (int i = lo; i < hi; ++i) {
      const std::size_t start = mine.size();
      visit(i, [&](int j) { mine.push_back(j); });
      std::sort(mine.begin() + static_cast<std::ptrdiff_t>(start), mine.end());
      count[i] = static_cast<int>(mine.size() - start);
    }
#pragma omp barrier
#pragma omp single
    {
      for (int i = 0; i < n; ++i) offsets[i + 1] = offsets[i] + count[i];
      partner.resize(offsets[n]);
    }
    if (lo < hi) std::copy(mine.begin(), mine.end(), partner.begin() + offsets[lo]);
  }
  history.assign(partner.size(), ContactHistory{});
  touching.assign(partner.size(), 0);
}

void NeighborList::sync_touching() {
  touching.resize(history.size());
  for (std::size_t k = 0; k < history.size(); ++k) touching[k] = history[k].touching ? 1 : 0;
}

void NeighborList::carry_history(const NeighborList& old, const std::vector<int>& new_index) {
  const int n_old = static_cast<int>(old.offsets.size()) - 1;
  const int rows = std::min(n_old, static_cast<int>(offsets.size()) - 1);
  bool same_slots = rows == n_old;
  for (int i = 0; i < n_old && same_slots; ++i) same_slots = new_index[i] == i;
  if (same_slots) {
    // Nothing re-sorted: old row i becomes new row i, both sorted by partner. Merge row by row,
    // in parallel (each row writes only its own pairs).
#pragma omp parallel for schedule(static) if (n_old >= 2048)
    for (int i = 0; i < n_old; ++i) {
      int k = offsets[i];
      const int end = offsets[i + 1];
      for (int q = old.offsets[i]; q < old.offsets[i + 1]; ++q) {
        if (!old.touching[q] && old.history[q].xi.squaredNorm() == 0.0) continue;
        const int j = old.partner[q];
        while (k < end && partner[k] < j) ++k;
        if (k < end && partner[k] == j) {
          history[k] = old.history[q];
          touching[k] = old.touching[q];
        }
      }
    }
    return;
  }
  struct Carried {
    int i, j;
    int source;  // index into old.history
  };
  std::vector<Carried> carried;
  for (int i = 0; i < n_old; ++i) {
    for (int k = old.offsets[i]; k < old.offsets[i + 1]; ++k) {
      if (!old.touching[k] && old.history[k].xi.squaredNorm() == 0.0) continue;
      int a = new_index[i], b = new_index[old.partner[k]];
      if (a > b) std::swap(a, b);
      carried.push_back({a, b, k});
    }
  }
  std::sort(carried.begin(), carried.end(),
            [](const Carried& p, const Carried& q) { return p.i != q.i ? p.i < q.i : p.j < q.j; });
  // Sorted merge: both sequences are ordered by (i, j). A carried pair missing from the new
  // list is farther apart than r_i + r_j + range + skin, i.e. beyond the interaction range: the
  // contact has broken and its history is dropped (only a step far too large gets there).
  std::size_t c = 0;
  const int n = static_cast<int>(offsets.size()) - 1;
  for (int i = 0; i < n && c < carried.size(); ++i) {
    int k = offsets[i];
    const int end = offsets[i + 1];
    while (c < carried.size() && carried[c].i == i) {
      while (k < end && partner[k] < carried[c].j) ++k;
      if (k < end && partner[k] == carried[c].j) {
        history[k] = old.history[carried[c].source];
        touching[k] = old.touching[carried[c].source];
      }
      ++c;
    }
  }
}

double NeighborList::bytes_per_sphere() const {
  const double n = std::max<double>(1.0, static_cast<double>(offsets.size()) - 1);
  return (offsets.size() * sizeof(int) +
          partner.size() * (sizeof(int) + sizeof(ContactHistory) + sizeof(std::uint8_t))) /
         n;
}

std::vector<std::pair<int, int>> brute_force_pairs(const SphereArrays& s, double extra_m) {
  std::vector<std::pair<int, int>> out;
  const int n = static_cast<int>(s.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      if (s.clump[i] >= 0 && s.clump[i] == s.clump[j]) continue;
      const double cut = s.radius[i] + s.radius[j] + extra_m;
      if ((s.x[i] - s.x[j]).squaredNorm() < cut * cut) out.emplace_back(i, j);
    }
  return out;  // (i, j) ascending
}

std::vector<std::pair<int, int>> cell_list_pairs(const SphereArrays& s, double extra_m) {
  double r_max = 0;
  for (const double r : s.radius) r_max = std::max(r_max, r);
  CellGrid grid;
  grid.build(s.x, 2 * r_max + extra_m);
  NeighborList list;
  list.build(s, grid, extra_m);
  std::vector<std::pair<int, int>> out;
  for (std::size_t i = 0; i + 1 < list.offsets.size(); ++i)
    for (int k = list.offsets[i]; k < list.offsets[i + 1]; ++k)
      out.emplace_back(static_cast<int>(i), list.partner[k]);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace auger::dem
