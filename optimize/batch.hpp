#pragma once
// Batch evaluation: the points of one round run in parallel.
//
// On one machine a pool of `threads` std::threads pulls points from a shared counter. Under
// `mpirun -np K` (K > 1), rank 0 coordinates and ranks 1..K-1 evaluate, one point at a time
// each, with their own Evaluator (every rank builds the same one): rank 0 sends a point, the
// worker answers with the evaluation as JSON text, rank 0 sends it the next point. MPI is
// initialised only when the process was started by an MPI launcher and MPI is not initialised
// yet; otherwise (and with one rank) evaluation stays on this process.
#include <cstddef>
#include <functional>
#include <vector>

#include "optimize/design.hpp"

namespace auger::optimize {

/// Evaluate, turning an exception into a failed evaluation (ok = false, error = what()).
Evaluation evaluate_safely(Evaluator& evaluator, const Eigen::VectorXd& x);

/// Called once per finished point, one call at a time (serialised), in completion order.
using Completion = std::function<void(std::size_t index, const Evaluation&)>;

/// Evaluate `points` with `threads` threads (1: serially, in order); results in input order.
std::vector<Evaluation> evaluate_batch_threads(Evaluator& evaluator,
                                               const std::vector<Eigen::VectorXd>& points,
                                               int threads, const Completion& done = {});

/// MPI rank and size of this process (0 and 1 when not launched by mpirun); initialises MPI on
/// first use when launched by an MPI launcher (and finalises it at exit).
int mpi_rank();
int mpi_size();

/// On rank 0 with more than one rank: evaluate on the worker ranks. Otherwise: threads.
std::vector<Evaluation> evaluate_batch(Evaluator& evaluator,
                                       const std::vector<Eigen::VectorXd>& points, int threads,
                                       const Completion& done = {});

/// Worker ranks: evaluate what rank 0 sends until it says stop. Returns the number evaluated.
std::size_t serve_evaluations(Evaluator& evaluator);

/// Rank 0: tell every worker rank to return from serve_evaluations. Safe to call more than once
/// and without MPI.
void stop_workers();

}  // namespace auger::optimize
