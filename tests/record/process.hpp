#pragma once
// A child process for the record/replay tests: stdout and stderr into one file, bounded waits, killed at the end.
#include <chrono>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <optional>
#include <spawn.h>
#include <stdexcept>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

extern char** environ;

namespace tt::test {

class Process {
 public:
  Process(std::vector<std::string> args, std::filesystem::path output) : output_{std::move(output)} {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, output_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int rc = ::posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) throw std::runtime_error(std::string{"posix_spawn "} + args[0] + ": " + std::strerror(rc));
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;
  ~Process() {
    if (!status_) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
  }
  /// Exit code once exited (128 + signal when killed by one); nullopt while running after `timeout`.
  std::optional<int> wait(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!status_) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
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
