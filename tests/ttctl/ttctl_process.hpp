#pragma once
// Runs the real ttctl binary with a timeout and collects its exit status, stdout and stderr.

#include <chrono>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "spawn.hpp"

namespace tt::test {

struct Run {
  int exit_status{-1};  ///< -1: killed at the timeout, or died of a signal
  std::string out;
  std::string err;
  std::chrono::milliseconds elapsed{0};

  /// stdout split into lines.
  [[nodiscard]] std::vector<std::string> lines() const {
    std::vector<std::string> result;
    std::size_t start = 0;
    while (start < out.size()) {
      const auto nl = out.find('\n', start);
      if (nl == std::string::npos) {
        result.push_back(out.substr(start));
        break;
      }
      result.push_back(out.substr(start, nl - start));
      start = nl + 1;
    }
    return result;
  }
};

/// Runs `args` (args[0] the path of the binary); kills it after `timeout`.
inline Run run_process(std::vector<std::string> args, std::chrono::milliseconds timeout) {
  using Clock = std::chrono::steady_clock;
  int out_pipe[2];
  int err_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0 || ::pipe2(err_pipe, O_CLOEXEC) != 0) throw std::runtime_error("pipe2");
  const auto start = Clock::now();
  pid_t pid = 0;
  try {
    pid = spawn_process(args, {}, {.stdout_fd = out_pipe[1], .stderr_fd = err_pipe[1]});
  } catch (...) {
    for (const int fd : {out_pipe[0], out_pipe[1], err_pipe[0], err_pipe[1]}) ::close(fd);
    throw;
  }
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  Run run;
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&run.out, &run.err};
  int open_fds = 2;
  bool killed = false;
  while (open_fds > 0) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(start + timeout - Clock::now());
    if (left.count() <= 0 && !killed) {
      signal_group(pid, SIGKILL);
      killed = true;
    }
    if (::poll(fds, 2, 100) < 0) break;
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
      char chunk[4096];
      const auto n = ::read(fds[i].fd, chunk, sizeof chunk);
      if (n > 0) {
        sinks[i]->append(chunk, static_cast<std::size_t>(n));
      } else {
        ::close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  signal_group(pid, SIGKILL);  // what it left behind in its group
  forget_process(pid);
  run.elapsed = std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - start);
  run.exit_status = (!killed && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
  return run;
}

}  // namespace tt::test
