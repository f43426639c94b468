#include "tt/dds/shutdown.hpp"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <stdexcept>
#include <string>

#include <fcntl.h>
#include <unistd.h>

namespace tt::dds {
namespace {

// State the signal handler touches: lock-free atomics and a pipe, nothing else.
std::atomic<bool> g_requested{false};
std::atomic<int> g_signal{0};
std::atomic<int> g_signal_count{0};
int g_pipe[2] = {-1, -1};

constexpr char kWake = 'w';  // a shutdown was requested
constexpr char kQuit = 'q';  // the watcher is to exit (process teardown)

extern "C" void on_signal(int signal_number) {
  const int saved_errno = errno;
  if (g_signal_count.fetch_add(1) > 0) {
    // Second signal: the process did not stop in time; let the default action (termination) happen.
    std::signal(signal_number, SIG_DFL);
    std::raise(signal_number);
  } else {
    g_signal.store(signal_number);
    g_requested.store(true);
    const char byte = kWake;
    [[maybe_unused]] const auto n = ::write(g_pipe[1], &byte, 1);
  }
  errno = saved_errno;
}

}  // namespace

ShutdownSignal& ShutdownSignal::instance() {
  static ShutdownSignal signal;
  return signal;
}

ShutdownSignal::ShutdownSignal() {
  if (::pipe2(g_pipe, O_CLOEXEC) != 0) {
    throw std::runtime_error(std::string{"shutdown: pipe2 failed: "} + std::strerror(errno));
  }
  watcher_ = std::thread([this] { watch(); });
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  for (int signal_number : {SIGINT, SIGTERM}) {
    if (::sigaction(signal_number, &action, nullptr) != 0) {
      throw std::runtime_error(std::string{"shutdown: sigaction failed: "} + std::strerror(errno));
    }
  }
}

ShutdownSignal::~ShutdownSignal() {
  const char byte = kQuit;
  [[maybe_unused]] const auto n = ::write(g_pipe[1], &byte, 1);
  if (watcher_.joinable()) watcher_.join();
}

bool ShutdownSignal::requested() const noexcept { return g_requested.load(); }

int ShutdownSignal::signal_number() const noexcept { return g_signal.load(); }

void ShutdownSignal::request() noexcept {
  if (!g_requested.exchange(true)) {
    const char byte = kWake;
    [[maybe_unused]] const auto n = ::write(g_pipe[1], &byte, 1);
  }
}

std::size_t ShutdownSignal::add(std::function<void()> fn) {
  std::unique_lock lock{mutex_};
  const std::size_t id = next_id_++;
  if (notified_) {
    lock.unlock();
    fn();
    return id;
  }
  callbacks_.emplace_back(id, std::move(fn));
  return id;
}

void ShutdownSignal::remove(std::size_t id) {
  std::lock_guard lock{mutex_};
  std::erase_if(callbacks_, [id](const auto& entry) { return entry.first == id; });
}

void ShutdownSignal::notify() {
  std::lock_guard lock{mutex_};
  if (notified_) return;  // request() and a signal may both have written a byte
  notified_ = true;
  for (auto& [id, fn] : callbacks_) fn();
}

void ShutdownSignal::watch() {
  for (;;) {
    char byte = 0;
    const auto n = ::read(g_pipe[0], &byte, 1);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0 || byte == kQuit) return;
    notify();
  }
}

}  // namespace tt::dds
