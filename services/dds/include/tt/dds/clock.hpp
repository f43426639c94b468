#pragma once
// Time stamps of samples (MessageHeader.stamp_ns) in the time base of the run (DESIGN.md §3).

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace tt::dds {

/// ns since the Unix epoch (system clock): the stamp of a wall-time run.
[[nodiscard]] std::int64_t wall_now_ns() noexcept;
/// ns of the steady clock: for timeouts and rates only, never written into a sample.
[[nodiscard]] std::int64_t steady_now_ns() noexcept;
/// The wall-clock instant of a steady-clock instant, by the two clocks' offset now, for a process that keeps
/// time on the steady clock (an integrator) but stamps on the wall clock like everyone else. An offset taken
/// once at start-up drifts from the wall clock whenever NTP slews or steps it (tens of milliseconds within
/// seconds on a freshly booted machine), and every stamp made with it drifts as far off its peers' stamps.
[[nodiscard]] std::int64_t wall_ns_of_steady(std::int64_t steady_ns) noexcept;

enum class TimeBase {
  wall,  ///< real time, the default of a deployment
  sim,   ///< the twin's integration clock, advanced by whoever owns it
};

/// "wall" or "sim"; anything else is std::invalid_argument.
[[nodiscard]] TimeBase parse_time_base(std::string_view text);
/// A process's time base: its --time-base option when given, else $TT_TIME_BASE (how a deployment sets it for
/// all its processes), else wall. Throws std::invalid_argument naming the bad value.
[[nodiscard]] TimeBase time_base_from(const std::optional<std::string>& option);
[[nodiscard]] std::string_view to_string(TimeBase base) noexcept;

/// The clock a process stamps its samples with. In wall time it reads the system clock; in sim time it
/// reads the last instant set with set_sim_ns() (by the twin from its integrator, by other processes from the
/// stamps they receive). Reads and writes are thread-safe.
class Clock {
 public:
  explicit Clock(TimeBase base = TimeBase::wall) noexcept : base_{base} {}

  [[nodiscard]] TimeBase base() const noexcept { return base_; }
  [[nodiscard]] std::int64_t now_ns() const noexcept {
    return base_ == TimeBase::wall ? wall_now_ns() : sim_ns_.load(std::memory_order_acquire);
  }
  /// Sim time only (ignored in wall time). Time never runs backwards: an earlier instant is ignored and
  /// false is returned.
  bool set_sim_ns(std::int64_t t_ns) noexcept;

 private:
  TimeBase base_;
  std::atomic<std::int64_t> sim_ns_{0};
};

}  // namespace tt::dds
