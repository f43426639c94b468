#pragma once
// Clean shutdown on SIGINT and SIGTERM. The signal handler only sets a flag and writes one byte to a pipe
// (both async-signal-safe); a watcher thread reads the pipe and runs the registered callbacks, which wake
// the process's wait loops through their guard conditions. A second signal while shutting down restores the
// default action and re-raises it, so a process stuck in its shutdown can still be interrupted.

#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace tt::dds {

class ShutdownSignal {
 public:
  /// The process's instance; the first call installs the SIGINT and SIGTERM handlers and starts the watcher.
  /// Call it early in main (run_main does), before threads that could take the signals are started.
  static ShutdownSignal& instance();

  ShutdownSignal(const ShutdownSignal&) = delete;
  ShutdownSignal& operator=(const ShutdownSignal&) = delete;

  /// True once a signal arrived or request() was called.
  [[nodiscard]] bool requested() const noexcept;
  /// The signal that asked for the shutdown (SIGINT, SIGTERM), 0 when it was request() or nothing yet.
  [[nodiscard]] int signal_number() const noexcept;
  /// Asks for a shutdown from code, from any thread.
  void request() noexcept;

  /// Runs fn (on the watcher thread, or at once when a shutdown was already requested) when shutdown is
  /// requested. Returns an id for remove(). fn must be quick and must not call add() or remove().
  std::size_t add(std::function<void()> fn);
  void remove(std::size_t id);

 private:
  ShutdownSignal();
  ~ShutdownSignal();
  void watch();
  void notify();

  std::mutex mutex_;
  std::vector<std::pair<std::size_t, std::function<void()>>> callbacks_;
  std::size_t next_id_{1};
  bool notified_{false};
  std::thread watcher_;
};

}  // namespace tt::dds
