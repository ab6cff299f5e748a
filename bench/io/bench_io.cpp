// Output cost at the seed paper's drilling scale (140,000 particles): one snapshot to .vtp and to
// HDF5, time-series rows, and reading a CSV table. Files go to the system temp folder.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "io/csv.hpp"
#include "io/hdf5.hpp"
#include "io/vtk.hpp"

namespace fs = std::filesystem;
using namespace auger::io;

namespace {
constexpr std::size_t kPaperParticles = 140000;  // seed paper, drilling bin

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("auger_bench_io_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

/// A bed-like cloud: positions on a jittered lattice, radius, velocity, clump id.
PointCloud bed(std::size_t n) {
  PointCloud c;
  Field radius{"radius_m", 1, {}}, velocity{"velocity_m_s", 3, {}}, clump{"clump_id", 1, {}};
  for (std::size_t i = 0; i < n; ++i) {
    const double s = static_cast<double>(i);
    c.xyz.insert(c.xyz.end(),
                 {0.008 * std::fmod(s, 25.0), 0.008 * std::fmod(std::floor(s / 25.0), 25.0),
                  0.008 * std::floor(s / 625.0) + 1e-4 * std::sin(s)});
    radius.values.push_back(0.004 * (1.0 + 0.05 * std::sin(3.0 * s)));
    velocity.values.insert(velocity.values.end(), {1e-3 * std::sin(s), 1e-3 * std::cos(s), -0.01});
    clump.values.push_back(std::floor(s / 4.0));
  }
  c.fields = {radius, velocity, clump};
  return c;
}

void BM_VtpSnapshot(benchmark::State& state) {
  const PointCloud c = bed(static_cast<std::size_t>(state.range(0)));
  const fs::path p = scratch("p.vtp");
  for (auto _ : state) write_vtp_points(p, c);
  state.counters["MB_per_file"] = static_cast<double>(fs::file_size(p)) / 1e6;
  state.SetItemsProcessed(state.iterations() * state.range(0));
  fs::remove_all(p.parent_path());
}
BENCHMARK(BM_VtpSnapshot)->Arg(kPaperParticles)->Unit(benchmark::kMillisecond);

void BM_Hdf5Snapshot(benchmark::State& state) {
  const PointCloud c = bed(static_cast<std::size_t>(state.range(0)));
  const fs::path p = scratch("r.h5");
  H5Results h5(p, "[run]\nseed = 1\n", 1);
  int index = 0;
  for (auto _ : state) {
    h5.write_snapshot(index, 0.02 * index, c);  // into the open file, as a run does
    ++index;
  }
  h5.close();
  state.counters["MB_per_snapshot"] = static_cast<double>(fs::file_size(p)) / 1e6 / index;
  state.SetItemsProcessed(state.iterations() * state.range(0));
  fs::remove_all(p.parent_path());
}
BENCHMARK(BM_Hdf5Snapshot)->Arg(kPaperParticles)->Unit(benchmark::kMillisecond);

void BM_Hdf5SeriesRows(benchmark::State& state) {
  const fs::path p = scratch("s.h5");
  H5Results h5(p, "", 1);
  h5.define_series("series", {"t_s", "torque_nm", "fx_n", "fy_n", "fz_n", "power_w"});
  double t = 0.0;
  for (auto _ : state) {
    h5.append_row("series", {t, 30.0, 1.0, 2.0, 300.0, 314.0});
    t += 1e-5;
  }
  h5.close();
  state.SetItemsProcessed(state.iterations());
  fs::remove_all(p.parent_path());
}
BENCHMARK(BM_Hdf5SeriesRows);

void BM_ReadCsv(benchmark::State& state) {
  const fs::path p = scratch("t.csv");
  std::vector<std::vector<double>> rows;
  for (int i = 0; i < state.range(0); ++i)
    rows.push_back({1e-3 * i, std::sin(i), std::cos(i), 1.0 * i});
  write_csv(p, {"t_s", "a", "b", "c"}, rows);
  for (auto _ : state) benchmark::DoNotOptimize(read_csv(p).numbers("a"));
  state.SetItemsProcessed(state.iterations() * state.range(0));
  fs::remove_all(p.parent_path());
}
BENCHMARK(BM_ReadCsv)->Arg(10000)->Unit(benchmark::kMillisecond);
}  // namespace
