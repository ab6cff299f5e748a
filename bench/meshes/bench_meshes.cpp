// Mesh construction costs: the default parametric auger, and conforming refinement of a bin.
#include <benchmark/benchmark.h>

#include "core/config.hpp"
#include "meshes/auger.hpp"
#include "meshes/trimesh.hpp"

namespace {
void BM_DefaultAuger(benchmark::State& state) {
  const auger::meshes::AugerGeometry g = auger::meshes::read_auger(auger::Config::defaults());
  for (auto _ : state) {
    auto a = auger::meshes::make_auger(g);
    benchmark::DoNotOptimize(a.mesh.triangles.data());
    state.counters["triangles"] = static_cast<double>(a.mesh.size());
  }
}
BENCHMARK(BM_DefaultAuger)->Unit(benchmark::kMillisecond);

void BM_RefineBox(benchmark::State& state) {
  const double max_edge = 1.0 / static_cast<double>(state.range(0));
  for (auto _ : state) {
    auto box = auger::meshes::make_box({0, 0, 0}, {1, 1, 1}, false, false, 0);
    box.refine_to(max_edge);
    benchmark::DoNotOptimize(box.triangles.data());
    state.counters["triangles"] = static_cast<double>(box.size());
  }
}
BENCHMARK(BM_RefineBox)->Arg(10)->Arg(40)->Unit(benchmark::kMillisecond);
}  // namespace
