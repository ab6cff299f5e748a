// Run under `mpirun -np 2`: a small trust-region study whose points rank 0 sends to rank 1.
// Every evaluation records the rank that computed it; rank 0 prints one JSON line with the
// study's summary and the ranks seen, which tests/optimize/test_mpi_batch.cpp checks.
#include <mpi.h>

#include <cstdio>
#include <set>

#include "optimize/batch.hpp"
#include "optimize/study.hpp"
#include "optimize/trust_region.hpp"

namespace {
using namespace auger::optimize;

/// f = (u0 - 0.3)^2 + (u1 - 0.6)^2 on [0,1]^2, constraint u0 + u1 <= 2 (inactive).
class RankRecordingEvaluator final : public Evaluator {
 public:
  Evaluation evaluate(const Eigen::VectorXd& x) override {
    Evaluation e;
    e.x = x;
    e.objective = 1.0 + (x(0) - 0.3) * (x(0) - 0.3) + (x(1) - 0.6) * (x(1) - 0.6);
    e.constraints = Eigen::VectorXd::Constant(1, x(0) + x(1));
    e.ok = true;
    e.extra["rank"] = mpi_rank();
    return e;
  }
  std::vector<ConstraintSpec> constraints() const override { return {{"sum", 2.0, 1.0}}; }
};
}  // namespace

int main() {
  const int rank = mpi_rank(), size = mpi_size();  // initialises MPI under mpirun
  RankRecordingEvaluator ev;
  DesignSpace space;
  space.names = {"a", "b"};
  space.lower = Eigen::Vector2d(0, 0);
  space.upper = Eigen::Vector2d(1, 1);
  space.fixed = {false, false};
  space.fixed_value = Eigen::Vector2d(0.5, 0.5);
  if (rank != 0) {
    const std::size_t served = serve_evaluations(ev);
    std::fprintf(stderr, "rank %d served %zu evaluations\n", rank, served);
    return served > 0 ? 0 : 3;
  }
  TrustRegionSettings s;
  s.budget = 16;
  s.batch_size = 2;
  StudyOptions o;
  const StudyResult r = run_trust_region(space, ev, s, o);
  // Check the ranks through a batch of our own as well.
  std::vector<Eigen::VectorXd> pts{Eigen::Vector2d(0.1, 0.2), Eigen::Vector2d(0.4, 0.5)};
  const auto evals = evaluate_batch(ev, pts, 1);
  stop_workers();
  std::set<int> ranks;
  for (const auto& e : evals) ranks.insert(e.extra.value("rank", -1));
  nlohmann::json out;
  out["size"] = size;
  out["evaluations"] = r.evaluations;
  out["optimum"] = {r.optimum.x(0), r.optimum.x(1)};
  out["ranks"] = ranks;
  std::printf("%s\n", out.dump().c_str());
  return 0;
}
