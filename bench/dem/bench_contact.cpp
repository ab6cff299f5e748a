// ns per contact of evaluate() for Hertz–Mindlin and Hertz–Mindlin–JKR on a stream of
// randomised contacts (overlaps, normals and velocities of a settled-to-agitated soil bed).
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "dem/contact.hpp"
#include "dem/mesh_contact.hpp"

namespace {

using auger::dem::ContactGeometry;
using auger::dem::ContactHistory;
using auger::dem::Vec3;

constexpr int kContacts = 4096;  // fits in L2 with histories, like one cell block of a bed
constexpr double kRadius_m = 0.002, kDt_s = 6e-5;

struct Stream {
  std::vector<ContactGeometry> geometry;
  std::vector<ContactHistory> history;
};

Stream make_stream(double min_overlap_m, double max_overlap_m) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(-1, 1), ov(min_overlap_m, max_overlap_m);
  Stream s;
  const double m = 1570 * 4.0 / 3.0 * std::numbers::pi * kRadius_m * kRadius_m * kRadius_m;
  for (int i = 0; i < kContacts; ++i) {
    Vec3 n(u(rng), u(rng), u(rng));
    n.normalize();
    s.geometry.push_back({n, ov(rng), kRadius_m / 2, m / 2, Vec3(u(rng), u(rng), u(rng)) * 0.05});
    ContactHistory h;
    h.xi = Vec3(u(rng), u(rng), u(rng)) * 1e-7;
    s.history.push_back(h);
  }
  return s;
}

template <class Model>
void run(benchmark::State& state, const auger::dem::PairProperties& props, double lo, double hi) {
  const auger::dem::Material soil{"soil", 1.0e6, 0.35, 1570};
  const auto pc = auger::dem::make_pair_constants(soil, soil, props);
  Stream s = make_stream(lo, hi);
  const Model model{};
  Vec3 sum = Vec3::Zero();
  // Warm up the JKR histories (contact formed, radius carried) as in a running simulation.
  for (int i = 0; i < kContacts; ++i) s.history[i].touching = true;
  for (auto _ : state) {
    for (int i = 0; i < kContacts; ++i) {
      const auto r = auger::dem::evaluate(model, pc, s.geometry[i], s.history[i], kDt_s);
      sum += r.force_on_i;
    }
    benchmark::DoNotOptimize(sum);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kContacts);
  // seconds per contact, printed with an SI prefix ("25n" = 25 ns)
  state.counters["s_per_contact"] = benchmark::Counter(
      kContacts, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_HertzMindlin(benchmark::State& state) {
  run<auger::dem::HertzMindlin>(state, {0.2, 0.5, 0.05, 0.0}, 1e-7, 4e-5);
}
void BM_HertzMindlinJKR(benchmark::State& state) {
  // overlaps from δ_c (−39 µm for 2 mm spheres) to 40 µm: tension and compression
  run<auger::dem::HertzMindlinJKR>(state, {0.65, 0.36, 0.2, 5.85}, -3.5e-5, 4e-5);
}
// Sphere against 16 candidate triangles of a flat mesh: closest points and de-duplication.
void BM_ResolveMeshContacts(benchmark::State& state) {
  auger::meshes::TriMesh mesh;
  const int k = 3;
  for (int j = 0; j <= k; ++j)
    for (int i = 0; i <= k; ++i) mesh.vertices.emplace_back(0.002 * i, 0.002 * j, 0.0);
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < k; ++i) {
      const int v = j * (k + 1) + i;
      mesh.triangles.push_back({v, v + 1, v + k + 2});
      mesh.triangles.push_back({v, v + k + 2, v + k + 1});
    }
  std::vector<int> cand(mesh.triangles.size());
  for (std::size_t i = 0; i < cand.size(); ++i) cand[i] = static_cast<int>(i);
  std::vector<auger::dem::MeshContactPoint> out;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.001, 0.005);
  std::vector<Vec3> centres;
  for (int i = 0; i < 1024; ++i) centres.emplace_back(u(rng), u(rng), 0.00195);
  std::size_t total = 0;
  for (auto _ : state) {
    for (const Vec3& c : centres) {
      auger::dem::resolve_mesh_contacts(c, 0.002, 0.0, cand, mesh, out);
      total += out.size();
    }
    benchmark::DoNotOptimize(total);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(centres.size()));
}

}  // namespace

BENCHMARK(BM_HertzMindlin);
BENCHMARK(BM_HertzMindlinJKR);
BENCHMARK(BM_ResolveMeshContacts);
