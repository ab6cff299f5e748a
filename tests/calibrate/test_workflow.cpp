// The calibration workflow on a cheap analytic virtual test whose calls are counted: stages,
// stored runs, resume after a failure part-way (no finished run is repeated), report and keys.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <random>
#include <set>
#include <stdexcept>
#include <thread>

#include "calibrate/workflow.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/files.hpp"

namespace {

using namespace auger;
using namespace auger::calibrate;

/// A smooth repose-like response of the seven factors with a small seed-dependent scatter.
double analytic_angle(const Config& c, std::uint64_t seed) {
  const double g = c.number("pairs.soil_soil.surface_energy_j_m2");
  const double a = c.number("pairs.soil_soil.restitution");
  const double e = c.number("pairs.soil_steel.static_friction");
  const double b = c.number("pairs.soil_soil.static_friction");
  return 29.0 + 10.0 * g + 4.0 * a + 3.0 * e + 0.1 * b - 2.0 * g * g +
         0.02 * std::sin(static_cast<double>(seed));
}

struct Counting {
  std::atomic<int> calls{0};
  int fail_after = -1;  // throw on call number fail_after + 1 (a killed run)
  std::mutex mutex;
  std::multiset<std::string> done;  // hash of every finished run

  VirtualTest test() {
    return [this](const RunRequest& r) {
      const int n = ++calls;
      if (fail_after >= 0 && n > fail_after) throw RunError("killed");
      std::this_thread::sleep_for(std::chrono::milliseconds(1));  // every run takes some wall time
      const double y = analytic_angle(*r.config, r.seed);
      std::map<std::string, double> p;
      for (const char* k : {"pairs.soil_soil.restitution", "pairs.soil_soil.static_friction",
                            "pairs.soil_soil.rolling_friction", "pairs.soil_steel.restitution",
                            "pairs.soil_steel.static_friction", "pairs.soil_steel.rolling_friction",
                            "pairs.soil_soil.surface_energy_j_m2"})
        p[k] = r.config->number(k);
      const std::lock_guard<std::mutex> lock(mutex);
      done.insert(RunStore::hash(p, r.seed));
      return y;
    };
  }
};

std::filesystem::path fresh_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("auger_test_workflow_" + name);
  std::filesystem::remove_all(d);
  return d;
}

// PB12 (working) + PB12 (paper) + 4 path points + BBD 12 + 5 centre + 3 validation.
constexpr int kRunsPerCalibration = 12 + 12 + 4 + 17 + 3;

TEST(Workflow, FindsTheTargetOnAnAnalyticResponse) {
  const Config cfg = Config::defaults();
  const WorkflowSettings s = read_workflow_settings(cfg, 1);
  Counting c;
  const auto dir = fresh_dir("full");
  const WorkflowResult r = run_workflow(cfg, s, c.test(), dir);
  // Every (parameter set, seed) runs once; a run another stage already made (the path start can
  // be the Box–Behnken centre) is read back, not repeated.
  EXPECT_EQ(c.calls.load(), r.runs_executed);
  EXPECT_EQ(r.runs_executed + r.runs_reused, kRunsPerCalibration);
  EXPECT_LE(r.runs_reused, 1);
  for (const auto& h : c.done) EXPECT_EQ(c.done.count(h), 1u) << h;
  // G, A and E carry the largest effects of the analytic response.
  EXPECT_EQ(r.chosen, (std::vector<std::string>{"A", "E", "G"}));
  ASSERT_EQ(r.validation.size(), 3u);
  EXPECT_NEAR(r.predicted, 35.55, 0.05);
  EXPECT_NEAR(r.validation_mean, 35.55, 0.1);
  EXPECT_LT(r.relative_error_pct, 0.3);
  // Non-chosen factors stay at their hold values (Table 10).
  EXPECT_DOUBLE_EQ(r.calibrated.at("B"), 0.36);
  EXPECT_TRUE(r.surface_significant);  // a smooth quadratic response: the surface holds
  EXPECT_TRUE(std::filesystem::exists(dir / "report.md"));
  EXPECT_TRUE(std::filesystem::exists(dir / "pareto_screening.svg"));
  EXPECT_TRUE(std::filesystem::exists(dir / "surface_slices.svg"));
  // One response-surface picture per pair of chosen factors, linked from the report.
  EXPECT_EQ(r.surface_plots,
            (std::vector<std::string>{"surface_A_E.svg", "surface_A_G.svg", "surface_E_G.svg"}));
  for (const auto& f : r.surface_plots) EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  // The validation spread: sample sd of the three runs (the analytic test's seed scatter).
  EXPECT_GT(r.validation_sd, 0.0);
  EXPECT_LT(r.validation_sd, 0.05);
  const auto j = workflow_json(s, r);
  for (const char* key : {"calibrated", "predicted_angle_deg", "validation_angles_deg",
                          "relative_error_pct", "validation_sd_deg"})
    EXPECT_TRUE(j.contains(key)) << key;
  const std::string md = read_file(dir / "report.md");
  EXPECT_NE(md.find("Box–Behnken"), std::string::npos);
  EXPECT_NE(md.find("screening_paper_ranges"), std::string::npos);
  EXPECT_NE(md.find("](surface_E_G.svg)"), std::string::npos);
}

TEST(Workflow, ResumesWithoutRepeatingFinishedRuns) {
  const Config cfg = Config::defaults();
  const WorkflowSettings s = read_workflow_settings(cfg, 1);
  Counting reference;
  const WorkflowResult clean =
      run_workflow(cfg, s, reference.test(), fresh_dir("resume_reference"));
  const auto dir = fresh_dir("resume");
  Counting first;
  constexpr int kKilledAfter = 17;  // inside the paper-range screening
  first.fail_after = kKilledAfter;
  EXPECT_THROW(run_workflow(cfg, s, first.test(), dir), RunError);
  EXPECT_EQ(first.done.size(), static_cast<std::size_t>(kKilledAfter));
  Counting second;
  const WorkflowResult r = run_workflow(cfg, s, second.test(), dir);
  EXPECT_EQ(r.runs_reused, clean.runs_reused + kKilledAfter);
  EXPECT_EQ(r.runs_executed, clean.runs_executed - kKilledAfter);
  // No finished run ran again: the two sets of runs are disjoint and together the clean run's.
  for (const auto& h : second.done) EXPECT_EQ(first.done.count(h), 0u) << h;
  EXPECT_EQ(first.done.size() + second.done.size(), reference.done.size());
  EXPECT_DOUBLE_EQ(r.validation_mean, clean.validation_mean);
  // A third start has everything stored and runs nothing.
  Counting third;
  const WorkflowResult again = run_workflow(cfg, s, third.test(), dir);
  EXPECT_EQ(third.calls.load(), 0);
  EXPECT_DOUBLE_EQ(again.validation_mean, r.validation_mean);
  // Its report gives the runs' own wall time read back from the store, not the ~0 s it took.
  double stored_wall = 0;
  for (const auto& f : std::filesystem::directory_iterator(dir / "runs"))
    stored_wall += nlohmann::json::parse(read_file(f.path()))["wall_s"].get<double>();
  EXPECT_GT(stored_wall, 0.04);  // 48 runs of at least 1 ms
  EXPECT_GE(again.runs_wall_s, stored_wall * (1 - 1e-12));
}

TEST(Workflow, StoreMatchesParametersAndSeed) {
  const auto dir = fresh_dir("store");
  const RunStore store(dir);
  const std::map<std::string, double> p{{"a.x", 0.5}, {"a.y", 2.0}};
  EXPECT_FALSE(store.find(p, 3).has_value());
  store.put(p, 3, 31.5, 1.0);
  ASSERT_TRUE(store.find(p, 3).has_value());
  EXPECT_DOUBLE_EQ(*store.find(p, 3), 31.5);
  EXPECT_FALSE(store.find(p, 4).has_value());
  EXPECT_FALSE(store.find({{"a.x", 0.5}, {"a.y", 2.0000001}}, 3).has_value());
  EXPECT_DOUBLE_EQ(*store.find_wall_s(p, 3), 1.0);
  EXPECT_FALSE(store.find_wall_s(p, 4).has_value());
  EXPECT_NE(RunStore::hash(p, 3), RunStore::hash(p, 4));
  EXPECT_EQ(RunStore::hash(p, 3).size(), 16u);
}

// The runs of a stage go out in parallel batches of `parallel_runs` (3 here): a call waits (up
// to 200 ms, so a serial runner fails instead of hanging) until three calls are in flight, which
// releases them together; the most calls ever in flight and the calls that waited in vain count.
TEST(Workflow, RunsOfAStageRunInParallelBatches) {
  const Config cfg = Config::defaults();
  WorkflowSettings s = read_workflow_settings(cfg, 1);
  s.parallel_runs = 3;
  s.screen_paper_ranges = false;
  std::mutex m;
  std::condition_variable cv;
  int in_flight = 0, most = 0, waited_out = 0, batch = 0;
  const VirtualTest test = [&](const RunRequest& r) {
    std::unique_lock<std::mutex> lock(m);
    const int mine = batch;
    most = std::max(most, ++in_flight);
    if (in_flight == 3) {  // a full batch: release it
      ++batch;
      in_flight = 0;
      cv.notify_all();
    } else if (!cv.wait_for(lock, std::chrono::milliseconds(200), [&] { return batch != mine; })) {
      ++waited_out;  // the tail of a stage (fewer than three runs left), or a serial runner
      --in_flight;
    }
    return analytic_angle(*r.config, r.seed);
  };
  const WorkflowResult r = run_workflow(cfg, s, test, fresh_dir("parallel"));
  EXPECT_EQ(most, 3);
  // A serial runner would wait out every call (12 + 4 + 17 + 3 of them); batches of three wait
  // out only the stragglers at the end of a stage.
  EXPECT_LT(waited_out, 12) << r.runs_executed << " runs";
}

// A response that is noise (as the real 600-body repose runs were: flowing heaps and standing
// faces from seed to seed): the Box–Behnken model is not significant, and the report says so
// above the target search instead of presenting its solutions as a calibration.
TEST(Workflow, WarnsWhenTheSurfaceDoesNotDescribeTheResponse) {
  const Config cfg = Config::defaults();
  WorkflowSettings s = read_workflow_settings(cfg, 1);
  s.screen_paper_ranges = false;
  const VirtualTest noise = [](const RunRequest& r) {
    std::uint64_t h = r.seed;
    for (const char* k :
         {"pairs.soil_soil.restitution", "pairs.soil_soil.rolling_friction",
          "pairs.soil_soil.surface_energy_j_m2", "pairs.soil_steel.static_friction"})
      h = h * 1000003u + static_cast<std::uint64_t>(std::llround(r.config->number(k) * 1e6));
    std::mt19937_64 rng(h);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    // A flowing heap of 30-40°, or (one time in three) a standing face near 75°.
    const double flowing = 30.0 + 10.0 * u(rng);
    return u(rng) < 1.0 / 3.0 ? 75.0 + u(rng) : flowing;
  };
  const auto dir = fresh_dir("noise");
  const WorkflowResult r = run_workflow(cfg, s, noise, dir);
  ASSERT_TRUE(r.box_behnken.responses[0].analysis.has_value());
  const Analysis& a = *r.box_behnken.responses[0].analysis;
  EXPECT_FALSE(r.surface_significant) << "model p " << a.model.p.value_or(-1) << ", lack of fit p "
                                      << (a.lack_of_fit ? a.lack_of_fit->p.value_or(-1) : -1);
  EXPECT_NE(read_file(dir / "report.md").find("does not describe the response"), std::string::npos);
  EXPECT_FALSE(workflow_json(s, r)["surface_significant"].get<bool>());
}

TEST(Workflow, RefusesAFactorKeyThatIsNotInTheConfig) {
  // The whole config is checked at load (core/config_rules), so the unknown factor key is refused
  // there, before the workflow reads its settings.
  try {
    const Config cfg = Config::from_string(R"(
[[calibrate.factors]]
name = "X"
key = "pairs.soil_soil.nonsense"
[[calibrate.factors]]
name = "Y"
key = "pairs.soil_soil.restitution"
[[calibrate.factors]]
name = "Z"
key = "pairs.soil_soil.static_friction"
)",
                                           "test.toml");
    read_workflow_settings(cfg, 1);
    FAIL() << "accepted an unknown key";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nonsense"), std::string::npos) << e.what();
  }
}

}  // namespace
