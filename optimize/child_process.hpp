#pragma once
// Running another program (an `auger run` or `auger fem` of one evaluation) as a child process.
//
// The study keeps Ipopt and PETSc in separate processes (optimize/README.md: Ipopt's sequential
// MUMPS shadows PETSc's parallel one when both are linked into one executable), and a child per
// evaluation also isolates a crashing or unstable simulation from the study. Under `mpirun` the
// launcher's environment (OMPI_*, PMIX_*, PMI_*, ...) is removed from the child's, so that the
// child starts as an ordinary singleton process instead of trying to join the parent's job.
//
// A child dies with its parent: it is started by fork + execve with PR_SET_PDEATHSIG = SIGKILL
// set in between, so however the study ends (exit, exception, SIGTERM, SIGINT, SIGKILL, a batch
// system or mpirun killing it) its running children are killed by the kernel and none keeps
// writing into the study's folder. The death signal is tied to the *thread* that started the
// child; run_child waits for the child on that thread, so the thread outlives it.
#include <filesystem>
#include <string>
#include <vector>

namespace auger::optimize {

struct ChildResult {
  int exit_code = -1;  // the child's exit status; 128 + signal when it was killed by a signal
  bool signalled = false;
  std::string log_tail;  // the last lines of its output (stdout and stderr), for error messages
};

/// Run argv[0] (a path) with the arguments argv[1..], wait for it. stdout and stderr go to
/// `log_file` (created or truncated). Throws std::runtime_error when the program cannot be started.
/// Thread-safe: several threads may run children at once. The child is killed (SIGKILL) when the
/// calling thread or its process ends first.
ChildResult run_child(const std::vector<std::string>& argv, const std::filesystem::path& log_file);

/// The environment without the variables an MPI launcher sets for its ranks.
std::vector<std::string> environment_without_mpi_launcher();

/// The directory of the running executable (/proc/self/exe), where the sibling `auger` lies.
std::filesystem::path executable_directory();

/// The last `lines` lines of a text file ("" when it cannot be read).
std::string tail_of_file(const std::filesystem::path& file, int lines = 5);

}  // namespace auger::optimize
