#include "supervisor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <optional>
#include <stdexcept>

#include <spdlog/spdlog.h>

namespace tt::launch {
namespace {

// Self-pipe: the handlers only write a byte; the poll loop does the work.
int g_wake_pipe[2] = {-1, -1};
volatile sig_atomic_t g_stop_requested = 0;

void on_signal(int signo) {
  if (signo == SIGINT || signo == SIGTERM) g_stop_requested = 1;
  const int saved = errno;
  const char byte = 0;
  [[maybe_unused]] const ssize_t n = write(g_wake_pipe[1], &byte, 1);
  errno = saved;
}

void install_handlers() {
  if (pipe2(g_wake_pipe, O_CLOEXEC | O_NONBLOCK) != 0) throw std::runtime_error("pipe2 failed");
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGCHLD, &sa, nullptr);
}

struct Child {
  const ProcessSpec* spec{nullptr};
  pid_t pid{-1};
  int output_fd{-1};          ///< stdout and stderr of the child, merged
  std::string partial_line;   ///< output not yet ended by a newline
  std::optional<int> status;  ///< waitpid status once reaped
};

std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exit status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("killed by signal ") + strsignal(WTERMSIG(status));
  return "status " + std::to_string(status);
}

std::string resolve(const std::string& executable, const std::filesystem::path& bin_dir) {
  if (executable.find('/') != std::string::npos) return executable;
  const std::filesystem::path sibling = bin_dir / executable;
  return std::filesystem::exists(sibling) ? sibling.string() : executable;  // else: PATH lookup by execvp
}

Child start(const ProcessSpec& spec, const Deployment& deployment, const SupervisorOptions& options) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe2 failed for " + spec.name);
  const std::string path = resolve(spec.executable, options.bin_dir);
  std::vector<std::string> argv_storage{path};
  argv_storage.insert(argv_storage.end(), spec.args.begin(), spec.args.end());

  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed for " + spec.name);
  if (pid == 0) {
    // Own process group: the launcher decides when and in which order its children stop.
    setpgid(0, 0);
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    signal(SIGCHLD, SIG_DFL);
    setenv("FASTRTPS_DEFAULT_PROFILES_FILE", deployment.profile_file.c_str(), 1);
    setenv("TT_DDS_PROFILE_FILE", deployment.profile_file.c_str(), 1);
    setenv("TT_DDS_PROFILE", deployment.profile.c_str(), 1);
    setenv("TT_DOMAIN_ID", std::to_string(deployment.domain_id).c_str(), 1);
    setenv("TT_TIME_BASE", deployment.time_base.c_str(), 1);
    // A host without the rig makes no claim about the backend, not even one inherited from our environment.
    if (deployment.has_rig()) setenv("TT_RIG_BACKEND", deployment.rig_backend.c_str(), 1);
    else unsetenv("TT_RIG_BACKEND");
    setenv("TT_PROCESS_NAME", spec.name.c_str(), 1);
    if (!deployment.mechanism_file.empty()) setenv("TT_MECHANISM_FILE", deployment.mechanism_file.c_str(), 1);
    for (const auto& [key, value] : spec.env) setenv(key.c_str(), value.c_str(), 1);
    std::vector<char*> argv;
    for (std::string& a : argv_storage) argv.push_back(a.data());
    argv.push_back(nullptr);
    execvp(argv[0], argv.data());
    const std::string message = "tt-launch: cannot start " + path + ": " + std::strerror(errno) + "\n";
    [[maybe_unused]] const ssize_t n = write(STDERR_FILENO, message.data(), message.size());
    _exit(127);
  }
  setpgid(pid, pid);  // also from the parent, so there is no race with the first kill
  close(fds[1]);
  fcntl(fds[0], F_SETFL, O_NONBLOCK);
  spdlog::info("started {} (pid {}): {}", spec.name, pid, path);
  return {&spec, pid, fds[0], {}, std::nullopt};
}

// Copies whole lines of a child's output to our stdout with its name in front.
void drain(Child& child, bool flush_partial) {
  char buffer[4096];
  while (child.output_fd >= 0) {
    const ssize_t n = read(child.output_fd, buffer, sizeof buffer);
    if (n > 0) {
      child.partial_line.append(buffer, static_cast<std::size_t>(n));
      continue;
    }
    if (n == 0 || (errno != EAGAIN && errno != EINTR)) {
      close(child.output_fd);
      child.output_fd = -1;
      flush_partial = true;
    }
    break;
  }
  std::size_t start = 0, end;
  while ((end = child.partial_line.find('\n', start)) != std::string::npos) {
    std::fprintf(stdout, "[%s] %.*s\n", child.spec->name.c_str(), static_cast<int>(end - start),
                 child.partial_line.data() + start);
    start = end + 1;
  }
  child.partial_line.erase(0, start);
  if (flush_partial && !child.partial_line.empty()) {
    std::fprintf(stdout, "[%s] %s\n", child.spec->name.c_str(), child.partial_line.c_str());
    child.partial_line.clear();
  }
  std::fflush(stdout);
}

void reap(std::vector<Child>& children) {
  for (Child& c : children) {
    if (c.status) continue;
    int status = 0;
    if (waitpid(c.pid, &status, WNOHANG) == c.pid) c.status = status;
  }
}

bool all_done(const std::vector<Child>& children) {
  for (const Child& c : children)
    if (!c.status || c.output_fd >= 0) return false;
  return true;
}

void poll_once(std::vector<Child>& children, int timeout_ms) {
  std::vector<pollfd> fds{{g_wake_pipe[0], POLLIN, 0}};
  for (const Child& c : children)
    if (c.output_fd >= 0) fds.push_back({c.output_fd, POLLIN, 0});
  poll(fds.data(), fds.size(), timeout_ms);
  char sink[64];
  while (read(g_wake_pipe[0], sink, sizeof sink) > 0) {
  }
  for (Child& c : children) drain(c, false);
  reap(children);
}

void signal_all(std::vector<Child>& children, int signo) {
  for (Child& c : children)
    if (!c.status) kill(-c.pid, signo);
}

}  // namespace

int run_deployment(const Deployment& deployment, const SupervisorOptions& options) {
  install_handlers();
  std::vector<Child> children;
  children.reserve(deployment.processes.size());
  int result = 0;
  std::string stop_reason;
  using Clock = std::chrono::steady_clock;
  // Processes start one after the other, each start_delay_s after the previous one's start; the loop below
  // serves output, signals and deaths meanwhile, so a long delay neither hides a death nor delays a Ctrl-C.
  std::size_t next = 0;
  auto next_start = Clock::now();
  const auto schedule_next = [&](Clock::time_point previous_start) {
    if (next < deployment.processes.size())
      next_start = previous_start + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(deployment.processes[next].start_delay_s));
  };
  schedule_next(Clock::now());
  std::vector<bool> reported(deployment.processes.size(), false);

  // Run until a signal, a death, or the end of a task.
  while (stop_reason.empty()) {
    if (g_stop_requested) {
      stop_reason = "stop requested";
      break;
    }
    while (next < deployment.processes.size() && Clock::now() >= next_start) {
      const ProcessSpec& spec = deployment.processes[next];
      try {
        children.push_back(start(spec, deployment, options));
      } catch (const std::exception& e) {
        stop_reason = e.what();
        result = 1;
        break;
      }
      ++next;
      schedule_next(Clock::now());
    }
    if (!stop_reason.empty()) break;
    int timeout_ms = 200;
    if (next < deployment.processes.size()) {
      const auto until = std::chrono::duration_cast<std::chrono::milliseconds>(next_start - Clock::now()).count();
      timeout_ms = static_cast<int>(std::clamp<long long>(until + 1, 0, 200));
    }
    poll_once(children, timeout_ms);
    for (std::size_t i = 0; i < children.size(); ++i) {
      const Child& c = children[i];
      if (!c.status || reported[i]) continue;
      const bool clean = WIFEXITED(*c.status) && WEXITSTATUS(*c.status) == 0;
      if (c.spec->task) {
        stop_reason = "task " + c.spec->name + " finished with " + describe_status(*c.status);
        // A redundant process that died before keeps the status non-zero (result is 1 then): it was a failure.
        if (!clean) result = WIFEXITED(*c.status) ? WEXITSTATUS(*c.status) : 1;
        break;
      }
      const std::string death = c.spec->name + " (pid " + std::to_string(c.pid) + ") died with " + describe_status(*c.status);
      if (c.spec->redundant) {
        reported[i] = true;
        result = 1;
        const bool others_run = next < deployment.processes.size() ||
                                std::any_of(children.begin(), children.end(), [](const Child& o) { return !o.status; });
        if (others_run) {
          spdlog::error("{}; the others keep running (it is one of a redundant set)", death);
          continue;
        }
        stop_reason = death + ", and nothing else is running";
        break;
      }
      stop_reason = death;
      result = 1;
      break;
    }
  }
  if (result != 0) spdlog::error("{}; stopping the others", stop_reason);
  else spdlog::info("{}; stopping all processes", stop_reason);

  signal_all(children, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(options.stop_grace_seconds);
  while (!all_done(children) && std::chrono::steady_clock::now() < deadline) poll_once(children, 100);
  if (!all_done(children)) {
    for (const Child& c : children)
      if (!c.status) spdlog::warn("{} did not stop within {} s; killing it", c.spec->name, options.stop_grace_seconds);
    signal_all(children, SIGKILL);
    while (!all_done(children)) poll_once(children, 100);
  }
  for (Child& c : children) {
    drain(c, true);
    const bool clean = WIFEXITED(*c.status) && WEXITSTATUS(*c.status) == 0;
    // A process stopped by our SIGTERM that exits 0 is a clean stop; anything else is reported.
    if (clean) spdlog::info("{} stopped cleanly", c.spec->name);
    else spdlog::warn("{} ended with {}", c.spec->name, describe_status(*c.status));
  }
  return result;
}

}  // namespace tt::launch
