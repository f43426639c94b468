#pragma once
// How the integration tests start a process so that it dies with its test, however the test ends:
//  - the child leads a process group of its own (setpgid), and the test kills the whole group, so what it
//    started in turn (a launcher's children, a shell's commands) goes too;
//  - the child gets SIGKILL when the test process dies (PR_SET_PDEATHSIG), so a test binary that crashes or
//    is killed by ctest's timeout orphans nothing;
//  - every live child's group is in a table that an exit handler and the handlers of fatal signals kill
//    (a test that calls exit(), aborts on a failed check, or segfaults).
// The child's stdin is /dev/null; stdout and stderr go to a log file or to the caller's descriptors.

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/types.h>
#include <unistd.h>

extern char** environ;

namespace tt::test {

namespace detail {

inline std::array<std::atomic<pid_t>, 256>& live_groups() {
  static std::array<std::atomic<pid_t>, 256> groups{};
  return groups;
}

inline void kill_live_groups() {
  for (auto& g : live_groups()) {
    const pid_t pid = g.load();
    if (pid > 0) ::kill(-pid, SIGKILL);
  }
}

extern "C" inline void on_fatal_signal(int number) {
  kill_live_groups();  // kill() is async-signal-safe
  ::signal(number, SIG_DFL);
  ::raise(number);
}

inline void install_reaper() {
  static const bool installed = [] {
    std::atexit(kill_live_groups);
    for (const int number : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGTERM, SIGINT, SIGHUP}) {
      struct sigaction old {};
      ::sigaction(number, nullptr, &old);
      if (old.sa_handler != SIG_DFL) continue;  // someone else's handler: left alone
      struct sigaction sa {};
      sa.sa_handler = on_fatal_signal;
      sigemptyset(&sa.sa_mask);
      sa.sa_flags = SA_RESETHAND;
      ::sigaction(number, &sa, nullptr);
    }
    return true;
  }();
  (void)installed;
}

}  // namespace detail

/// Where a child's output goes: a log file (stdout and stderr both, truncated), or two descriptors.
struct SpawnOutput {
  std::string log_path{};
  int stdout_fd{-1};
  int stderr_fd{-1};
};

/// Starts args[0] (a path) with args and `env` (the full environment; empty: this process's) in a process
/// group of its own that dies with this process. Throws when it cannot be started (the exec's errno).
inline pid_t spawn_process(const std::vector<std::string>& args, const std::vector<std::string>& env,
                           const SpawnOutput& output) {
  detail::install_reaper();
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::vector<char*> envp;
  if (env.empty()) {
    for (char** e = environ; *e != nullptr; ++e) envp.push_back(*e);
  } else {
    for (const auto& e : env) envp.push_back(const_cast<char*>(e.c_str()));
  }
  envp.push_back(nullptr);
  // The exec's failure travels back through a close-on-exec pipe: nothing arrives when the exec succeeded.
  int report[2];
  if (::pipe2(report, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe2: ") + std::strerror(errno));
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(report[0]);
    ::close(report[1]);
    throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  }
  if (pid == 0) {  // only async-signal-safe calls from here to the exec
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);  // the test died before the line above
    for (const int number : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGTERM, SIGINT, SIGHUP})
      ::signal(number, SIG_DFL);
    const int in = ::open("/dev/null", O_RDONLY);
    if (in >= 0) ::dup2(in, STDIN_FILENO);
    if (!output.log_path.empty()) {
      const int fd = ::open(output.log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        ::dup2(fd, STDOUT_FILENO);
        ::dup2(fd, STDERR_FILENO);
      }
    } else {
      if (output.stdout_fd >= 0) ::dup2(output.stdout_fd, STDOUT_FILENO);
      if (output.stderr_fd >= 0) ::dup2(output.stderr_fd, STDERR_FILENO);
    }
    ::execve(argv[0], argv.data(), envp.data());
    const int error = errno;
    [[maybe_unused]] const ssize_t n = ::write(report[1], &error, sizeof error);
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also here: whichever of the two runs first, the group exists before anyone signals it
  ::close(report[1]);
  int error = 0;
  ssize_t n;
  do n = ::read(report[0], &error, sizeof error);
  while (n < 0 && errno == EINTR);
  ::close(report[0]);
  if (n == static_cast<ssize_t>(sizeof error)) {
    int status;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    throw std::runtime_error("exec " + args[0] + ": " + std::strerror(error));
  }
  for (auto& g : detail::live_groups()) {
    pid_t empty = 0;
    if (g.compare_exchange_strong(empty, pid)) break;
  }
  return pid;
}

/// Signals the child's whole process group.
inline void signal_group(pid_t pid, int number) {
  if (pid > 0) ::kill(-pid, number);
}

/// The child was reaped: its group is no longer this process's to kill (its id may be reused).
inline void forget_process(pid_t pid) {
  for (auto& g : detail::live_groups()) {
    pid_t expected = pid;
    if (g.compare_exchange_strong(expected, 0)) break;
  }
}

}  // namespace tt::test
