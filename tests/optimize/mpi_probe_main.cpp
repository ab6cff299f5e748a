// Run under `mpirun -np 2`: the design study of run_study on the analytic drill, with rank 0
// coordinating and rank 1 evaluating. Every evaluation records the rank that computed it in
// the store; rank 0 prints one JSON line (summary keys and the ranks seen), which
// tests/optimize/test_batch.cpp checks.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <set>

#include "core/config.hpp"
#include "optimize/batch.hpp"
#include "optimize/store.hpp"
#include "optimize/study.hpp"
#include "support_analytic_drill.hpp"

namespace {
using namespace auger::optimize;

class RankRecordingDrill final : public testing::AnalyticDrillEvaluator {
 public:
  using AnalyticDrillEvaluator::AnalyticDrillEvaluator;
  Evaluation evaluate(const Eigen::VectorXd& x) override {
    Evaluation e = AnalyticDrillEvaluator::evaluate(x);
    e.extra["rank"] = mpi_rank();
    return e;
  }
};
}  // namespace

int main() {
  const int rank = mpi_rank();  // initialises MPI under mpirun
  const auto cfg = auger::Config::from_string(
      "[optimize]\nbudget = 30\n[optimize.pitch_m]\nfixed = true\n[optimize.blade_thickness_m]\n"
      "fixed = true\n[optimize.outer_diameter_m]\nfixed = true\n",
      "mpi probe");
  RankRecordingDrill ev(0.002);
  StudyOptions o;
  o.seed = 2;
  // Rank 0 alone writes the store; the name is unique per run (rank 0's process id).
  o.store = std::filesystem::temp_directory_path() /
            ("auger_mpi_probe_" + std::to_string(getpid()) + ".json");
  const nlohmann::json summary = run_study(cfg, ev, o);
  if (rank != 0) {
    std::fprintf(stderr, "rank %d evaluated %d points\n", rank, ev.calls());
    return summary.is_null() && ev.calls() > 0 ? 0 : 3;
  }
  const EvaluationStore store(o.store, design_space_from_config(cfg), ev.constraints());
  std::set<int> ranks;
  for (const auto& e : store.all()) ranks.insert(e.extra.value("rank", -1));
  std::filesystem::remove(o.store);
  nlohmann::json out;
  out["size"] = mpi_size();
  out["rank0_evaluations"] = ev.calls();
  out["stored"] = store.size();
  out["ranks"] = ranks;
  out["summary"] = summary;
  out["summary"].erase("history");
  std::printf("%s\n", out.dump().c_str());
  return 0;
}
