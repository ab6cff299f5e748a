// Batch evaluation: threads run points at the same time, results keep the input order,
// exceptions become failed evaluations; MPI with two ranks (mpirun) through optimize_mpi_probe.
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>

#include "optimize/batch.hpp"
#include "support_analytic_drill.hpp"

namespace {
using namespace auger::optimize;
using auger::optimize::testing::AnalyticDrill;

/// Each evaluation waits until `width` evaluations are running at once (or a generous
/// deadline passes), so a serial pool shows up as a recorded overlap below `width`.
class RendezvousEvaluator final : public Evaluator {
 public:
  explicit RendezvousEvaluator(int width) : width_(width) {}
  Evaluation evaluate(const Eigen::VectorXd& x) override {
    if (x(0) < 0.0) throw std::runtime_error("negative speed");
    {
      std::unique_lock lock(m_);
      ++running_;
      max_running_ = std::max(max_running_, running_);
      cv_.notify_all();
      cv_.wait_for(lock, std::chrono::seconds(20), [&] { return max_running_ >= width_; });
      --running_;
    }
    Evaluation e;
    e.x = x;
    e.objective = 2.0 * x(0);
    e.constraints = Eigen::VectorXd::Constant(1, x(0));
    e.ok = true;
    return e;
  }
  std::vector<ConstraintSpec> constraints() const override { return {{"c", 1.0, 1.0}}; }
  int max_running() const { return max_running_; }

 private:
  int width_;
  std::mutex m_;
  std::condition_variable cv_;
  int running_ = 0, max_running_ = 0;
};

TEST(Batch, ThreadsEvaluateConcurrentlyAndKeepInputOrder) {
  RendezvousEvaluator ev(2);
  std::vector<Eigen::VectorXd> pts;
  for (int i = 0; i < 6; ++i) pts.push_back(Eigen::VectorXd::Constant(1, i + 1.0));
  int done = 0;
  const auto out =
      evaluate_batch_threads(ev, pts, 2, [&](std::size_t, const Evaluation&) { ++done; });
  EXPECT_EQ(ev.max_running(), 2);
  EXPECT_EQ(done, 6);
  for (int i = 0; i < 6; ++i) {
    EXPECT_TRUE(out[static_cast<std::size_t>(i)].ok);
    EXPECT_DOUBLE_EQ(out[static_cast<std::size_t>(i)].objective, 2.0 * (i + 1));
  }
}

TEST(Batch, AnExceptionBecomesAFailedEvaluation) {
  RendezvousEvaluator ev(1);
  const auto out = evaluate_batch(
      ev, {Eigen::VectorXd::Constant(1, -1.0), Eigen::VectorXd::Constant(1, 3.0)}, 1);
  EXPECT_FALSE(out[0].ok);
  EXPECT_EQ(out[0].error, "negative speed");
  EXPECT_TRUE(std::isnan(out[0].objective));
  EXPECT_EQ(out[0].constraints.size(), 1);
  EXPECT_TRUE(out[1].ok);
}

TEST(Batch, WithoutALauncherThereIsOneRank) {
  EXPECT_EQ(mpi_rank(), 0);
  EXPECT_EQ(mpi_size(), 1);
}

TEST(Batch, TwoMpiRanksRankZeroCoordinatesRankOneEvaluates) {
  // optimize_mpi_probe (tests/optimize/mpi_probe_main.cpp: run_study on the analytic drill)
  // is built next to this executable (bin/).
  const auto probe =
      std::filesystem::read_symlink("/proc/self/exe").parent_path() / "optimize_mpi_probe";
  ASSERT_TRUE(std::filesystem::exists(probe)) << probe;
  const std::string cmd =
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
      "OMPI_MCA_rmaps_base_oversubscribe=1 "
      // Under the asan preset: Open MPI's own allocations (its dlopen'ed plugins, op tables)
      // are never freed and LeakSanitizer cannot attribute them; the probe's study code is
      // leak-checked by the single-process tests.
      "ASAN_OPTIONS=detect_leaks=0 "
      "timeout 120 mpirun --oversubscribe -np 2 " +
      probe.string() + " 2>/dev/null";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  ASSERT_TRUE(pipe);
  std::string text;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe.get()) != nullptr) text += buf.data();
  const int status = pclose(pipe.release());
  ASSERT_EQ(status, 0) << text;
  const auto j = nlohmann::json::parse(text.substr(text.find('{')));
  EXPECT_EQ(j.at("size"), 2);
  // Rank 0 only coordinated: every stored evaluation came from rank 1.
  EXPECT_EQ(j.at("rank0_evaluations"), 0);
  EXPECT_EQ(j.at("ranks"), nlohmann::json::array({1}));
  const auto& s = j.at("summary");
  EXPECT_EQ(j.at("stored"), s.at("evaluations"));
  // The study run through the worker found the analytic optimum.
  EXPECT_NEAR(s.at("optimum").at("speed_rpm").get<double>() / AnalyticDrill::speed_opt(), 1.0,
              0.05);
  EXPECT_NEAR(s.at("optimum").at("feed_m_s").get<double>() / AnalyticDrill::feed_opt(), 1.0, 0.05);
}

}  // namespace
