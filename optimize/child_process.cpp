#include "optimize/child_process.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <deque>
#include <fstream>
#include <stdexcept>

extern char** environ;

namespace auger::optimize {

namespace {
constexpr int kChildSetupFailed = 127;  // the shell's "command not found" status

bool is_launcher_variable(const std::string& entry) {
  static const std::array<const char*, 7> prefixes = {"OMPI_",  "PMIX_", "PMI_",     "OPAL_",
                                                      "HYDRA_", "MPIR_", "MPI_LOCAL"};
  for (const char* p : prefixes)
    if (entry.rfind(p, 0) == 0) return true;
  return false;
}
}  // namespace

std::vector<std::string> environment_without_mpi_launcher() {
  std::vector<std::string> env;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
    std::string entry(*e);
    if (!is_launcher_variable(entry)) env.push_back(std::move(entry));
  }
  return env;
}

std::filesystem::path executable_directory() {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec)
    throw std::runtime_error("cannot locate the running executable (/proc/self/exe): " +
                             ec.message());
  return self.parent_path();
}

std::string tail_of_file(const std::filesystem::path& file, int lines) {
  std::ifstream in(file);
  std::deque<std::string> last;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    last.push_back(line);
    if (static_cast<int>(last.size()) > lines) last.pop_front();
  }
  std::string out;
  for (const auto& l : last) out += (out.empty() ? "" : " | ") + l;
  return out;
}

ChildResult run_child(const std::vector<std::string>& argv, const std::filesystem::path& log_file) {
  if (argv.empty()) throw std::runtime_error("run_child: no program given");
  // Everything the child needs is prepared before fork(): between fork() and execve() a child
  // of a multi-threaded process may only call async-signal-safe functions (no allocation).
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::vector<std::string> env = environment_without_mpi_launcher();
  std::vector<char*> envp;
  for (auto& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);

  // O_CLOEXEC: a child that another thread starts meanwhile does not inherit these.
  const int log_fd = ::open(log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0)
    throw std::runtime_error("cannot start " + argv[0] + ": cannot write " + log_file.string() +
                             ": " + std::strerror(errno));
  const int null_fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  int exec_pipe[2] = {-1, -1};  // the child writes execve's errno here; closed by a successful exec
  if (null_fd < 0 || ::pipe2(exec_pipe, O_CLOEXEC) != 0) {
    const int e = errno;
    ::close(log_fd);
    if (null_fd >= 0) ::close(null_fd);
    throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(e));
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {
    // The child dies with the thread that forked it (this one, which waits for it below), so
    // with the study however the study ends, SIGKILL included: no orphan writes into the
    // study's folder or holds cores after it.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(kChildSetupFailed);  // the parent died before prctl
    sigset_t none;
    sigemptyset(&none);
    ::pthread_sigmask(SIG_SETMASK, &none,
                      nullptr);  // a mask blocked in the parent's thread is not the child's
    if (::dup2(null_fd, STDIN_FILENO) < 0 || ::dup2(log_fd, STDOUT_FILENO) < 0 ||
        ::dup2(log_fd, STDERR_FILENO) < 0)
      ::_exit(kChildSetupFailed);
    ::execve(args[0], args.data(), envp.data());
    const int e = errno;
    [[maybe_unused]] const auto n = ::write(exec_pipe[1], &e, sizeof e);
    ::_exit(kChildSetupFailed);
  }
  const int fork_errno = errno;
  ::close(exec_pipe[1]);
  ::close(log_fd);
  ::close(null_fd);
  if (pid < 0) {
    ::close(exec_pipe[0]);
    throw std::runtime_error("cannot start " + argv[0] + ": fork: " + std::strerror(fork_errno));
  }
  int exec_errno = 0;
  ssize_t got = 0;
  do {
    got = ::read(exec_pipe[0], &exec_errno, sizeof exec_errno);
  } while (got < 0 && errno == EINTR);
  ::close(exec_pipe[0]);

  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR)
      throw std::runtime_error("waiting for " + argv[0] + ": " + std::strerror(errno));
  }
  if (got == static_cast<ssize_t>(sizeof exec_errno))
    throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(exec_errno));
  ChildResult r;
  if (WIFEXITED(status)) {
    r.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    r.signalled = true;
    r.exit_code = 128 + WTERMSIG(status);
  }
  if (r.exit_code != 0) r.log_tail = tail_of_file(log_file);
  return r;
}

}  // namespace auger::optimize
