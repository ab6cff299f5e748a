#include "optimize/batch.hpp"

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>

#include "core/parallel.hpp"

namespace auger::optimize {

Evaluation evaluate_safely(Evaluator& evaluator, const Eigen::VectorXd& x) {
  Evaluation e;
  try {
    e = evaluator.evaluate(x);
  } catch (const std::exception& ex) {
    e = Evaluation{};
    e.ok = false;
    e.error = ex.what();
  }
  e.x = x;  // the key is the requested point, whatever the evaluator echoed
  if (e.ok && (!std::isfinite(e.objective) || !e.constraints.allFinite())) {
    e.ok = false;
    e.error = "evaluator returned a non-finite objective or constraint";
  }
  if (!e.ok) {
    e.objective = std::nan("");
    const auto m = static_cast<Eigen::Index>(evaluator.constraints().size());
    if (e.constraints.size() != m) e.constraints = Eigen::VectorXd::Constant(m, std::nan(""));
  }
  return e;
}

std::vector<Evaluation> evaluate_batch_threads(Evaluator& evaluator,
                                               const std::vector<Eigen::VectorXd>& points,
                                               int threads, const Completion& done) {
  std::vector<Evaluation> out(points.size());
  std::mutex done_mutex;
  for_each_index_parallel(points.size(), threads, [&](std::size_t i) {
    out[i] = evaluate_safely(evaluator, points[i]);
    if (done) {
      std::lock_guard lock(done_mutex);
      done(i, out[i]);
    }
  });
  return out;
}

// ---------------------------------------------------------------- MPI

namespace {
constexpr int kTagWork = 1, kTagResult = 2, kTagStop = 3;

bool launched_by_mpi() {
  // Open MPI's mpirun, MPICH/Hydra and PMIx launchers set these in every rank.
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(v) != nullptr) return true;
  return false;
}

void finalize_mpi_at_exit() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}

bool mpi_ready() {
  static const bool ready = [] {
    int initialized = 0;
    MPI_Initialized(&initialized);
    if (initialized) return true;
    if (!launched_by_mpi()) return false;
    int provided = 0;
    // Only the thread that calls the study talks to MPI.
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    std::atexit(finalize_mpi_at_exit);
    return true;
  }();
  return ready;
}

bool workers_stopped = false;
}  // namespace

int mpi_rank() {
  if (!mpi_ready()) return 0;
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int mpi_size() {
  if (!mpi_ready()) return 1;
  int s = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}

std::vector<Evaluation> evaluate_batch(Evaluator& evaluator,
                                       const std::vector<Eigen::VectorXd>& points, int threads,
                                       const Completion& done) {
  const int size = mpi_size();
  if (size <= 1 || mpi_rank() != 0) return evaluate_batch_threads(evaluator, points, threads, done);
  if (workers_stopped)
    throw std::logic_error("evaluate_batch: the MPI workers were already stopped");
  std::vector<Evaluation> out(points.size());
  std::size_t next = 0, finished = 0;
  // A work message: [index, x_0 .. x_{n-1}].
  auto send = [&](int worker) {
    std::vector<double> msg{static_cast<double>(next)};
    msg.insert(msg.end(), points[next].data(), points[next].data() + points[next].size());
    MPI_Send(msg.data(), static_cast<int>(msg.size()), MPI_DOUBLE, worker, kTagWork,
             MPI_COMM_WORLD);
    ++next;
  };
  for (int w = 1; w < size && next < points.size(); ++w) send(w);
  while (finished < points.size()) {
    MPI_Status status;
    MPI_Probe(MPI_ANY_SOURCE, kTagResult, MPI_COMM_WORLD, &status);
    int length = 0;
    MPI_Get_count(&status, MPI_CHAR, &length);
    std::string text(static_cast<std::size_t>(length), '\0');
    MPI_Recv(text.data(), length, MPI_CHAR, status.MPI_SOURCE, kTagResult, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    const auto j = nlohmann::json::parse(text);
    const auto index = j.at("index").get<std::size_t>();
    out[index] = evaluation_from_json(j.at("evaluation"));
    out[index].x = points[index];
    ++finished;
    if (done) done(index, out[index]);
    if (next < points.size()) send(status.MPI_SOURCE);
  }
  return out;
}

std::size_t serve_evaluations(Evaluator& evaluator) {
  if (mpi_size() <= 1 || mpi_rank() == 0) return 0;
  std::size_t count = 0;
  for (;;) {
    MPI_Status status;
    MPI_Probe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &status);
    if (status.MPI_TAG == kTagStop) {
      MPI_Recv(nullptr, 0, MPI_DOUBLE, 0, kTagStop, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      return count;
    }
    int length = 0;
    MPI_Get_count(&status, MPI_DOUBLE, &length);
    std::vector<double> msg(static_cast<std::size_t>(length));
    MPI_Recv(msg.data(), length, MPI_DOUBLE, 0, kTagWork, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    const Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(msg.data() + 1, length - 1);
    nlohmann::json reply;
    reply["index"] = static_cast<std::size_t>(msg[0]);
    reply["rank"] = mpi_rank();
    reply["evaluation"] = to_json(evaluate_safely(evaluator, x));
    const std::string text = reply.dump();
    MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, 0, kTagResult, MPI_COMM_WORLD);
    ++count;
  }
}

void stop_workers() {
  if (workers_stopped || mpi_size() <= 1 || mpi_rank() != 0) return;
  for (int w = 1; w < mpi_size(); ++w)
    MPI_Send(nullptr, 0, MPI_DOUBLE, w, kTagStop, MPI_COMM_WORLD);
  workers_stopped = true;
}

}  // namespace auger::optimize
