// Conservative force mapping: 3,000 DEM loads onto a 2.5-turn helicoid FE surface.
#include <benchmark/benchmark.h>

#include <random>

#include "coupling/force_map.hpp"
#include "meshes/helicoid.hpp"

namespace {
void BM_MapForces(benchmark::State& state) {
  auger::meshes::HelicoidParam h;
  h.r_inner_m = 0.0125;
  h.r_outer_m = 0.04;
  h.pitch_m = 0.06;
  h.thickness_m = 0.003;
  h.turns = 2.5;
  const int nr = 8, nt = static_cast<int>(state.range(0));
  auger::coupling::FeSurface s;
  for (int j = 0; j <= nt; ++j)
    for (int i = 0; i <= nr; ++i)
      s.nodes.push_back(
          h.point(h.r_inner_m + (h.r_outer_m - h.r_inner_m) * i / nr, h.theta_end() * j / nt, 1.0));
  for (int j = 0; j < nt; ++j)
    for (int i = 0; i < nr; ++i)
      s.quads.push_back({j * (nr + 1) + i, j * (nr + 1) + i + 1, (j + 1) * (nr + 1) + i + 1,
                         (j + 1) * (nr + 1) + i});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1), f(-5, 5), off(-0.001, 0.001);
  auger::coupling::TriangleLoads loads;
  for (int i = 0; i < 3000; ++i) {
    const double r = h.r_inner_m + (h.r_outer_m - h.r_inner_m) * u(rng),
                 th = h.theta_end() * u(rng);
    loads.centroid.push_back(h.point(r, th, 1.0) + Eigen::Vector3d(off(rng), off(rng), off(rng)));
    loads.force.emplace_back(f(rng), f(rng), f(rng));
    loads.area_m2.push_back(1e-5);
  }
  for (auto _ : state) {
    auto m = auger::coupling::map_forces_conservative(loads, s, {0, 0, 0}, {0, 0, 1});
    benchmark::DoNotOptimize(m.data());
  }
  state.counters["quads"] = static_cast<double>(s.quads.size());
}
BENCHMARK(BM_MapForces)->Arg(120)->Arg(480)->Unit(benchmark::kMillisecond);
}  // namespace
