// core/parallel.hpp: every index once, on the calling thread when one thread is asked for, and
// the first failure rethrown with no new index started after it.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include "core/parallel.hpp"

namespace auger {
namespace {

TEST(ForEachIndexParallel, RunsEveryIndexOnce) {
  for (int threads : {1, 2, 4, 64}) {
    std::vector<std::atomic<int>> hits(1000);
    for_each_index_parallel(hits.size(), threads, [&](std::size_t i) { ++hits[i]; });
    for (const auto& h : hits) ASSERT_EQ(h.load(), 1) << threads;
  }
  int calls = 0;
  for_each_index_parallel(0, 4, [&](std::size_t) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(ForEachIndexParallel, OneThreadRunsInOrderOnTheCaller) {
  const auto caller = std::this_thread::get_id();
  std::vector<std::size_t> order;
  for_each_index_parallel(5, 1, [&](std::size_t i) {
    EXPECT_EQ(std::this_thread::get_id(), caller);
    order.push_back(i);
  });
  EXPECT_EQ(order, (std::vector<std::size_t>{0, 1, 2, 3, 4}));
}

TEST(ForEachIndexParallel, RethrowsTheFailureAndStartsNothingAfterIt) {
  for (int threads : {1, 3}) {
    std::atomic<int> started{0};
    EXPECT_THROW(
        for_each_index_parallel(10000, threads,
                                [&](std::size_t i) {
                                  ++started;
                                  if (i == 5) throw std::runtime_error("job 5 failed");
                                  std::this_thread::sleep_for(std::chrono::milliseconds(1));
                                }),
        std::runtime_error);
    // Only jobs the other threads took before they saw the failure start after it (each takes
    // 1 ms, so a few per thread; 10,000 without the stop). Loose bound for a loaded machine.
    EXPECT_LE(started.load(), 200) << threads;
    if (threads == 1) {
      EXPECT_EQ(started.load(), 6);
    }
  }
}

}  // namespace
}  // namespace auger
