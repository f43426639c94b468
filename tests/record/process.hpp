#pragma once
// A child process for the record/replay tests: stdout and stderr into one file, bounded waits, killed with its
// process group at the end (tests/support/spawn.hpp: it also dies when the test binary does).
#include <chrono>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

#include "spawn.hpp"

namespace tt::test {

class Process {
 public:
  Process(std::vector<std::string> args, std::filesystem::path output) : output_{std::move(output)} {
    pid_ = spawn_process(args, {}, {.log_path = output_.string()});
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;
  ~Process() {
    signal_group(pid_, SIGKILL);
    if (!status_) {
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
    forget_process(pid_);
  }
  /// Exit code once exited (128 + signal when killed by one); nullopt while running after `timeout`.
  std::optional<int> wait(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!status_) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        signal_group(pid_, SIGKILL);  // what it left behind in its group
      } else if (std::chrono::steady_clock::now() >= deadline) {
        return std::nullopt;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds{10});
      }
    }
    return status_;
  }
  void signal(int number) const { ::kill(pid_, number); }
  [[nodiscard]] std::string output() const {
    std::ifstream in{output_};
    return {std::istreambuf_iterator<char>{in}, std::istreambuf_iterator<char>{}};
  }

 private:
  pid_t pid_{-1};
  std::filesystem::path output_;
  std::optional<int> status_;
};

/// Runs to completion (bounded); {exit code or -1 on timeout, output}.
inline std::pair<int, std::string> run(std::vector<std::string> args, const std::filesystem::path& output,
                                       std::chrono::milliseconds timeout = std::chrono::seconds{60}) {
  Process p{std::move(args), output};
  auto code = p.wait(timeout);
  return {code.value_or(-1), p.output()};
}

}  // namespace tt::test
