#pragma once
// Small helpers every scenario run uses: wall time since a start, a named stderr logger, and an
// OpenMP thread count that is restored when the run ends (a calibration or study runs several
// scenarios at once, each with its own count).
#include <omp.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <memory>

namespace auger::dem {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct ThreadCountScope {
  int saved;
  explicit ThreadCountScope(int n) : saved(omp_get_max_threads()) {
    if (n > 0) omp_set_num_threads(n);
  }
  ~ThreadCountScope() { omp_set_num_threads(saved); }
  ThreadCountScope(const ThreadCountScope&) = delete;
  ThreadCountScope& operator=(const ThreadCountScope&) = delete;
};

/// A scenario's own logger on stderr (stdout is reserved for --json), created once per name.
inline std::shared_ptr<spdlog::logger> stderr_logger(const std::string& name) {
  auto existing = spdlog::get(name);
  return existing ? existing : spdlog::stderr_color_mt(name);
}

}  // namespace auger::dem
