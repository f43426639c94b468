#pragma once
// The bridge's supervision, one watch per concern: each keeps its own state, is updated once per cycle with
// what it watches, and returns the fault it finds (or nothing). BridgeCore::cycle runs them in order; restart()
// is for a new connection, reset() for RIG_REQUEST_RESET (old silence is not held against the controller).

#include <cstdint>
#include <optional>

#include "tt/bridge/fault.hpp"

namespace tt::bridge {

/// The controller's heartbeat register must change within `timeout_s`. It also dates the measurement: a status
/// whose heartbeat has not moved is a repeat of one already taken and keeps that one's stamp. With the
/// controller's cycle period known (`controller_period_s` > 0: the heartbeat counts its cycles), a measurement is
/// dated by its heartbeat: the instant of cycle n is offset + n P, the offset the earliest one the reads allow
/// (read stamp - n P, at its minimum; it may grow by kOffsetDrift per second, for a controller clock that runs
/// slow, and jumps when a read is later than kOffsetJump behind it: a restart). A controller cycle that ran late
/// then reports the plant at the instant it stands for, not at the read that fetched it.
class HeartbeatWatch {
 public:
  explicit HeartbeatWatch(double timeout_s, double controller_period_s = 0.0)
      : timeout_s_(timeout_s), period_s_(controller_period_s) {}
  static constexpr double kOffsetDrift = 1e-4;  ///< [s/s]
  static constexpr double kOffsetJump = 0.05;   ///< [s]
  void restart(std::uint16_t heartbeat, std::int64_t steady_ns, std::int64_t stamp_ns);
  void reset(std::int64_t steady_ns) { changed_ns_ = steady_ns; }
  [[nodiscard]] std::optional<Fault> update(std::uint16_t heartbeat, std::int64_t steady_ns, std::int64_t stamp_ns);
  /// The stamp of the first read that saw the current heartbeat.
  [[nodiscard]] std::int64_t measurement_stamp_ns() const { return measurement_stamp_ns_; }

 private:
  /// The stamp of a status whose heartbeat moved, read at `stamp_ns`.
  [[nodiscard]] std::int64_t date(std::uint16_t heartbeat, std::int64_t stamp_ns);

  double timeout_s_;
  double period_s_;
  std::uint16_t previous_{0};
  std::int64_t changed_ns_{0};
  std::int64_t measurement_stamp_ns_{0};
  bool valid_{false};
  // dating by the heartbeat
  bool dated_{false};
  std::int64_t cycles_{0};          ///< the heartbeat unwrapped
  std::int64_t offset_ns_{0};       ///< instant of cycle 0 [ns, the stamps' clock]
  std::int64_t last_read_ns_{0};
};

/// A link that still answers, but later than the control rate can use: every read slower than `max_s` for
/// `time_s`, and at least three of them (one starved pair of cycles is not a trend). `max_s` 0: off.
class RoundTripWatch {
 public:
  RoundTripWatch(double max_s, double time_s) : max_s_(max_s), time_s_(time_s) {}
  void reset() {
    since_ns_ = -1;
    slow_reads_ = 0;
  }
  [[nodiscard]] std::optional<Fault> update(double round_trip_s, std::int64_t steady_ns);

 private:
  double max_s_;
  double time_s_;
  std::int64_t since_ns_{-1};
  int slow_reads_{0};
};

/// One axis's length transducer: a live one dithers in its last count, so a length bit-identical (in counts)
/// for longer than `stale_s`, over at least kStaleReadsMin reads, is frozen. `stale_s` 0: off.
class StalenessWatch {
 public:
  /// Unchanged reads it takes besides the stale time (at the controller's 1 kHz, 0.2 s is 100-200 reads).
  static constexpr int kStaleReadsMin = 20;
  StalenessWatch(int axis, double stale_s) : axis_(axis), stale_s_(stale_s) {}
  void restart(double length, std::int64_t steady_ns);
  void reset(std::int64_t steady_ns) {
    changed_ns_ = steady_ns;
    reads_unchanged_ = 0;
  }
  [[nodiscard]] std::optional<Fault> update(double length, std::int64_t steady_ns);

 private:
  int axis_;
  double stale_s_;
  std::int32_t counts_previous_{0};
  std::int64_t changed_ns_{0};
  int reads_unchanged_{0};
};

/// The measured forces against what the described mechanism needs, over `bound` for `time_s` (moving and at
/// rest share one timer: a check that stops counting resets it).
class ForceWatch {
 public:
  explicit ForceWatch(double time_s) : time_s_(time_s) {}
  void reset() { since_ns_ = -1; }
  /// `mismatch` [N] against `bound` [N] this cycle, `moving` for the text; nullopt mismatch: no check ran.
  [[nodiscard]] std::optional<Fault> update(std::optional<double> mismatch, double bound, bool moving,
                                            std::int64_t steady_ns);

 private:
  double time_s_;
  std::int64_t since_ns_{-1};
};

/// One axis against its target: |target - measured| over `max_m` for `time_s`. `max_m` 0: off.
class FollowingWatch {
 public:
  FollowingWatch(int axis, double max_m, double time_s) : axis_(axis), max_m_(max_m), time_s_(time_s) {}
  void reset() { since_ns_ = -1; }
  /// nullopt target: not following (not enabled, or no finite target) this cycle.
  [[nodiscard]] std::optional<Fault> update(std::optional<double> target, double measured, std::int64_t steady_ns);

 private:
  int axis_;
  double max_m_;
  double time_s_;
  std::int64_t since_ns_{-1};
};

}  // namespace tt::bridge
