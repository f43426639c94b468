#pragma once
// A child process for integration tests: spawned with extra environment, its stdout and stderr going to a
// log file (never a pipe nobody drains, which would stall a chatty service), every wait bounded, and killed
// with its process group when the test ends however it ends (spawn.hpp: its own group, PR_SET_PDEATHSIG, a
// reaper at exit and on fatal signals).

#include <chrono>
#include <csignal>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "spawn.hpp"

namespace tt::test {

class ChildProcess {
 public:
  /// Starts args[0] (a path) with args; `env` is added to (or overrides) this process's environment.
  ChildProcess(std::vector<std::string> args, const std::map<std::string, std::string>& env, std::string log_path)
      : log_path_(std::move(log_path)) {
    std::map<std::string, std::string> merged;
    for (char** e = environ; *e != nullptr; ++e) {
      const std::string entry(*e);
      const auto eq = entry.find('=');
      if (eq != std::string::npos) merged[entry.substr(0, eq)] = entry.substr(eq + 1);
    }
    for (const auto& [k, v] : env) merged[k] = v;
    std::vector<std::string> env_storage;
    for (const auto& [k, v] : merged) env_storage.push_back(k + "=" + v);
    pid_ = spawn_process(args, env_storage, {.log_path = log_path_});
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess() {
    signal_group(pid_, SIGKILL);
    if (!status_) {
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
    forget_process(pid_);
  }

  [[nodiscard]] pid_t pid() const { return pid_; }
  /// Signals the child itself (not its group: a test stopping or killing one service).
  void signal(int signal_number) const {
    if (!status_) ::kill(pid_, signal_number);
  }

  /// The wait status once exited, or nullopt while still running after `timeout`.
  std::optional<int> wait(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!status_) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        status_ = status;
        signal_group(pid_, SIGKILL);  // what it left behind in its group
      } else if (std::chrono::steady_clock::now() >= deadline) {
        return std::nullopt;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
    return status_;
  }
  [[nodiscard]] bool running() { return !wait(std::chrono::milliseconds(0)); }

  /// SIGTERM, then SIGKILL if it has not exited within `grace`. Returns the wait status.
  int stop(std::chrono::milliseconds grace = std::chrono::milliseconds(5000)) {
    signal(SIGTERM);
    if (const auto s = wait(grace)) return *s;
    signal_group(pid_, SIGKILL);
    if (const auto s = wait(std::chrono::milliseconds(5000))) return *s;
    throw std::runtime_error("child " + std::to_string(pid_) + " still there 5 s after SIGKILL");
  }

  /// Everything the child printed so far.
  [[nodiscard]] std::string output() const {
    std::ifstream in(log_path_);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

 private:
  std::string log_path_;
  pid_t pid_{-1};
  std::optional<int> status_;
};

}  // namespace tt::test
