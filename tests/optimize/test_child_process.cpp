// run_child's children die with their parent, however it ends: a helper process starts a child
// (from a worker thread, as the study does) and is killed with SIGKILL; the test, made the
// orphan's reaper (PR_SET_CHILD_SUBREAPER), then sees the child end by SIGKILL instead of living
// on for its minute of sleep.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "optimize/child_process.hpp"

using namespace auger::optimize;
namespace fs = std::filesystem;

namespace {

/// Fork a helper that runs `sh -c 'echo $$ > pid_file; exec sleep 60'` through run_child (on a
/// std::thread when `from_thread`), wait for the child's pid, SIGKILL the helper, and return how
/// the child ended (its wait status), as the reaper of the orphan.
int status_of_orphan(bool from_thread) {
  const fs::path dir =
      fs::temp_directory_path() / ("auger_child_death_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path pid_file = dir / "child.pid", log = dir / "child.log";
  fs::remove(pid_file);
  EXPECT_EQ(::prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
  const pid_t helper = ::fork();
  if (helper == 0) {
    const std::vector<std::string> argv{"/bin/sh", "-c",
                                        "echo $$ > " + pid_file.string() + ".tmp && mv " +
                                            pid_file.string() + ".tmp " + pid_file.string() +
                                            " && exec sleep 60"};
    if (from_thread) {
      std::thread t([&] { (void)run_child(argv, log); });
      t.join();
    } else {
      (void)run_child(argv, log);
    }
    ::_exit(0);
  }
  pid_t child = 0;
  for (int i = 0; i < 2000 && child == 0; ++i) {  // up to 20 s for the shell to start
    std::ifstream in(pid_file);
    if (!(in >> child)) child = 0;
    if (child == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_GT(child, 0) << "the child never started";
  ::kill(helper, SIGKILL);
  int helper_status = 0;
  ::waitpid(helper, &helper_status, 0);
  int status = 0;
  if (child > 0) {
    // The orphan is ours now (subreaper): this returns when it ends, after 60 s if it survived.
    EXPECT_EQ(::waitpid(child, &status, 0), child);
  }
  ::prctl(PR_SET_CHILD_SUBREAPER, 0);
  fs::remove_all(dir);
  return status;
}

}  // namespace

TEST(ChildProcess, AChildDiesWithItsParentKilledBySigkill) {
  const int status = status_of_orphan(false);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "status " << status;
}

TEST(ChildProcess, AChildStartedFromAWorkerThreadDiesWithItsParent) {
  const int status = status_of_orphan(true);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "status " << status;
}

TEST(ChildProcess, AnUnwritableLogIsReportedBeforeAnythingStarts) {
  EXPECT_THROW((void)run_child({"/bin/true"}, "/nonexistent/dir/child.log"), std::runtime_error);
}
