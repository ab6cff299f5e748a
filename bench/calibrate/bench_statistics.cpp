// Cost of the statistics on the sizes the calibration workflow uses: a 17-run Box–Behnken
// quadratic (analysis with 9 partial-SS refits) and the multi-start target search.
#include <benchmark/benchmark.h>

#include <cmath>

#include "calibrate/design.hpp"
#include "calibrate/desirability.hpp"
#include "calibrate/regression.hpp"

namespace {

using namespace auger::calibrate;

Dataset bbd_dataset(int factors) {
  const Design d = box_behnken(letter_factors(static_cast<std::size_t>(factors)), 5);
  Dataset data;
  for (const auto& f : d.factors) data.factor_names.push_back(f.name);
  data.x = d.actual();
  data.y.resize(static_cast<Eigen::Index>(d.runs()));
  for (Eigen::Index i = 0; i < data.x.rows(); ++i)
    data.y(i) =
        35 + data.x.row(i).sum() + 0.5 * data.x.row(i).squaredNorm() + 0.1 * std::sin(3.0 * i);
  return data;
}

void BM_AnalyzeBoxBehnkenQuadratic(benchmark::State& state) {
  const Dataset d = bbd_dataset(static_cast<int>(state.range(0)));
  const auto ranges = ranges_from_data(d);
  for (auto _ : state) benchmark::DoNotOptimize(analyze(d, ModelKind::quadratic, ranges));
}
BENCHMARK(BM_AnalyzeBoxBehnkenQuadratic)->Arg(3)->Arg(5);

void BM_TargetSearch200Starts(benchmark::State& state) {
  const Dataset d = bbd_dataset(3);
  const Analysis a = analyze(d, ModelKind::quadratic, ranges_from_data(d));
  ResponseGoal g{Goal::target, 35.8, a.y.minCoeff(), a.y.maxCoeff(), 1, 1};
  for (auto _ : state) benchmark::DoNotOptimize(optimise_target(a, g));
}
BENCHMARK(BM_TargetSearch200Starts);

}  // namespace
