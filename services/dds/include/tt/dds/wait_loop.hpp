#pragma once
// The event loop of a process: one thread waits on a WaitSet for its readers' status conditions, for a guard
// condition raised on shutdown or stop(), and for the next periodic task, then runs the callbacks, in the
// loop's thread, in a fixed order (readers in the order attached, then due periodic tasks). No listener
// callbacks on DDS threads: ordering is explicit and shutdown is a single wake-up.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/core/status/StatusMask.hpp>

#include "tt/dds/endpoint.hpp"
#include "tt/dds/shutdown.hpp"

namespace tt::dds {

class WaitLoop {
 public:
  /// Subscribes to `shutdown`: a signal stops run() promptly.
  explicit WaitLoop(ShutdownSignal& shutdown = ShutdownSignal::instance());
  WaitLoop(const WaitLoop&) = delete;
  WaitLoop& operator=(const WaitLoop&) = delete;
  ~WaitLoop();

  /// fn runs whenever `reader` has data; it should take everything (Reader::take_all). A reader destroyed
  /// before the loop detaches itself (not while run() executes on another thread).
  void on_data(ReaderBase& reader, std::function<void()> fn);
  /// fn(changed) runs when one of the statuses in `mask` of `reader` changes (e.g.
  /// StatusMask::requested_deadline_missed() | StatusMask::liveliness_changed()); the reader's deadline_missed()
  /// and liveliness() are refreshed before the call.
  void on_status(ReaderBase& reader, eprosima::fastdds::dds::StatusMask mask,
                 std::function<void(eprosima::fastdds::dds::StatusMask changed)> fn);
  /// fn runs every `period` on the steady clock, first one period after run() starts. Ticks stay on the grid
  /// start + n period; a tick that is late by a whole period is skipped and counted in overruns().
  void every(std::chrono::nanoseconds period, std::function<void()> fn);

  /// Runs until stop() is called or a shutdown is requested.
  void run();
  /// Runs until done() is true (checked after every wake-up), stop(), shutdown, or `timeout` (steady clock).
  /// Returns done().
  bool run_until(const std::function<bool()>& done, std::chrono::nanoseconds timeout);
  /// Makes run() return after the callback in progress; thread-safe, may be called from a callback.
  void stop() noexcept;
  [[nodiscard]] bool stopped() const noexcept;

  /// Periodic ticks skipped because the loop was late by a whole period.
  [[nodiscard]] std::uint64_t overruns() const noexcept { return overruns_; }

 private:
  struct ReaderEntry {
    ReaderBase* reader;
    eprosima::fastdds::dds::StatusMask status_mask;
    std::function<void()> on_data;
    std::function<void(eprosima::fastdds::dds::StatusMask)> on_status;
  };
  struct Periodic {
    std::chrono::nanoseconds period;
    std::function<void()> fn;
    std::chrono::steady_clock::time_point next;
  };
  ReaderEntry& entry_for(ReaderBase& reader);
  friend class ReaderBase;
  void forget(ReaderBase& reader) noexcept;                        // reader is going away
  void repoint(ReaderBase& from, ReaderBase& to) noexcept;         // reader was moved
  void detach_condition(ReaderBase& reader) noexcept;              // reader replaces its DataReader:
  void attach_condition(ReaderBase& reader) noexcept;              //   before and after
  void heal_starved_readers();                                     // ReaderBase::heal_if_starved, throttled
  void spin_once(std::chrono::steady_clock::time_point wake_by);

  ShutdownSignal& shutdown_;
  std::size_t shutdown_callback_{0};
  eprosima::fastdds::dds::GuardCondition guard_;
  eprosima::fastdds::dds::WaitSet wait_set_;
  std::vector<ReaderEntry> readers_;
  std::vector<Periodic> periodic_;
  std::atomic<bool> stop_{false};
  std::uint64_t overruns_{0};
  std::chrono::steady_clock::time_point next_heal_check_{};
};

}  // namespace tt::dds
