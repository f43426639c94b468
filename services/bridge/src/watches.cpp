#include "tt/bridge/watches.hpp"

#include <algorithm>
#include <cmath>

#include <spdlog/fmt/fmt.h>

#include "tt/core/time.hpp"
#include "tt/modbus_map/register_map.hpp"
#include "tt/msgs/RigState.h"

namespace tt::bridge {

namespace {

std::int32_t counts(double length) {
  return static_cast<std::int32_t>(std::lround(length / modbus_map::kLengthPerCount));
}

}  // namespace

void HeartbeatWatch::restart(std::uint16_t heartbeat, std::int64_t steady_ns, std::int64_t stamp_ns) {
  dated_ = false;
  previous_ = heartbeat;
  changed_ns_ = steady_ns;
  measurement_stamp_ns_ = date(heartbeat, stamp_ns);
  valid_ = true;
}

std::int64_t HeartbeatWatch::date(std::uint16_t heartbeat, std::int64_t stamp_ns) {
  if (!(period_s_ > 0)) return stamp_ns;
  const auto period_ns = static_cast<double>(std::llround(period_s_ * 1e9));
  if (!dated_) {
    cycles_ = heartbeat;
  } else {
    cycles_ += static_cast<std::uint16_t>(heartbeat - previous_);  // modulo 2^16: the register wraps
  }
  const auto read_offset = stamp_ns - static_cast<std::int64_t>(std::llround(static_cast<double>(cycles_) * period_ns));
  if (!dated_ || read_offset < offset_ns_ || static_cast<double>(read_offset - offset_ns_) * 1e-9 > kOffsetJump) {
    offset_ns_ = read_offset;
  } else {
    offset_ns_ += static_cast<std::int64_t>(kOffsetDrift * static_cast<double>(stamp_ns - last_read_ns_));
    offset_ns_ = std::min(offset_ns_, read_offset);
  }
  dated_ = true;
  last_read_ns_ = stamp_ns;
  return offset_ns_ + static_cast<std::int64_t>(std::llround(static_cast<double>(cycles_) * period_ns));
}

std::optional<Fault> HeartbeatWatch::update(std::uint16_t heartbeat, std::int64_t steady_ns, std::int64_t stamp_ns) {
  if (heartbeat != previous_ || !valid_) {
    if (!valid_) {
      restart(heartbeat, steady_ns, stamp_ns);
    } else {
      measurement_stamp_ns_ = date(heartbeat, stamp_ns);
      previous_ = heartbeat;
      changed_ns_ = steady_ns;
    }
    return std::nullopt;
  }
  if (seconds(steady_ns - changed_ns_) <= timeout_s_) return std::nullopt;
  return Fault{FaultCause::heartbeat, -1, tt::RIG_FAULT_CONTROLLER,
               fmt::format("servo controller heartbeat stale for more than {} s", timeout_s_)};
}

std::optional<Fault> RoundTripWatch::update(double round_trip_s, std::int64_t steady_ns) {
  if (!(max_s_ > 0 && round_trip_s > max_s_)) {
    reset();
    return std::nullopt;
  }
  if (since_ns_ < 0) since_ns_ = steady_ns;
  ++slow_reads_;
  if (slow_reads_ < 3 || seconds(steady_ns - since_ns_) < time_s_) return std::nullopt;
  return Fault{FaultCause::late_replies, -1, tt::RIG_FAULT_COMMUNICATION,
               fmt::format("servo controller replies late: Modbus round trip {:.1f} ms, over {:.1f} ms for {} s",
                           round_trip_s * 1e3, max_s_ * 1e3, time_s_)};
}

void StalenessWatch::restart(double length, std::int64_t steady_ns) {
  counts_previous_ = counts(length);
  changed_ns_ = steady_ns;
  reads_unchanged_ = 0;
}

std::optional<Fault> StalenessWatch::update(double length, std::int64_t steady_ns) {
  const std::int32_t now = counts(length);
  if (now != counts_previous_) {
    restart(length, steady_ns);
    return std::nullopt;
  }
  ++reads_unchanged_;
  // A transducer's noise moves its count within a few reads; over a handful of slow reads (replies late by
  // 14 ms: 7 in 0.2 s) a still plant's count can stand, and that is no frozen transducer. So the stale time
  // must also hold as many reads.
  if (!(stale_s_ > 0) || seconds(steady_ns - changed_ns_) <= stale_s_ || reads_unchanged_ < kStaleReadsMin)
    return std::nullopt;
  return Fault{FaultCause::sensor_frozen, axis_, tt::RIG_FAULT_CONTROLLER,
               fmt::format("axis {} length transducer frozen (unchanged for more than {} s)", axis_, stale_s_)};
}

std::optional<Fault> ForceWatch::update(std::optional<double> mismatch, double bound, bool moving,
                                        std::int64_t steady_ns) {
  if (!mismatch || *mismatch <= bound) {
    reset();
    return std::nullopt;
  }
  if (since_ns_ < 0) since_ns_ = steady_ns;
  if (seconds(steady_ns - since_ns_) < time_s_) return std::nullopt;
  return Fault{FaultCause::force_mismatch, -1, tt::RIG_FAULT_FORCE_LIMIT,
               moving ? fmt::format("measured forces disagree with the feed-forward while moving by {:.1f} N (bound "
                                    "{:.1f} N; broken spring or unexpected load?)",
                                    *mismatch, bound)
                      : fmt::format("measured forces disagree with the described mechanism at rest by {:.1f} N (bound "
                                    "{:.1f} N; broken spring or unexpected load?)",
                                    *mismatch, bound)};
}

std::optional<Fault> FollowingWatch::update(std::optional<double> target, double measured, std::int64_t steady_ns) {
  if (!target || !(max_m_ > 0) || std::abs(*target - measured) <= max_m_) {
    reset();
    return std::nullopt;
  }
  if (since_ns_ < 0) since_ns_ = steady_ns;
  if (seconds(steady_ns - since_ns_) < time_s_) return std::nullopt;
  return Fault{FaultCause::following_error, axis_, tt::RIG_FAULT_CONTROLLER,
               fmt::format("axis {} does not follow: target {:.4f} m, measured {:.4f} m (over {:.0f} mm for {} s)",
                           axis_, *target, measured, max_m_ * 1e3, time_s_)};
}

}  // namespace tt::bridge
