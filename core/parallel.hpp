#pragma once
// The project's one pool of worker threads for independent jobs (a study's evaluations, a
// calibration's virtual tests). The DEM's own loops use OpenMP; this is for whole runs.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace auger {

/// Calls job(i) once for every i in [0, n), on up to `threads` threads (on the calling thread
/// alone when threads ≤ 1 or n ≤ 1). Indices are handed out in increasing order as threads become
/// free. If a job throws, no further index is started, the running ones finish, and the first
/// exception is rethrown on the calling thread.
template <class Job>
void for_each_index_parallel(std::size_t n, int threads, Job&& job) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto worker = [&] {
    while (!failed.load()) {
      const std::size_t i = next.fetch_add(1);
      if (i >= n) return;
      try {
        job(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        failed = true;
      }
    }
  };
  const std::size_t workers =
      std::min<std::size_t>(static_cast<std::size_t>(std::max(1, threads)), n);
  if (workers <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(workers);
    for (std::size_t t = 0; t < workers; ++t) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  if (failure) std::rethrow_exception(failure);
}

}  // namespace auger
