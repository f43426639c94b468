#pragma once
// What made the bridge fault: a cause (an enum, with the axis it concerns), the RigState fault bits it raises
// and the text for people (RigState.fault_text, the log), formatted where the fault is found.

#include <cstdint>
#include <string>
#include <tuple>

namespace tt::bridge {

enum class FaultCause {
  communication,     ///< the link to the controller failed (read or write)
  rejected,          ///< the controller's registers hold values the register map does not allow
  heartbeat,         ///< the controller's heartbeat stopped
  late_replies,      ///< every Modbus round trip too slow for a while
  axis_fault,        ///< the controller reports a fault on an axis
  sensor_frozen,     ///< an axis's length transducer stopped changing
  no_kinematics,     ///< the measured lengths have no forward-kinematics solution
  force_mismatch,    ///< the measured forces disagree with the mechanism (moving or at rest)
  following_error,   ///< an axis does not follow its target
  command_timeout,   ///< the command stream stopped while moving
  non_finite,        ///< a non-finite command reached the bridge
  encode,            ///< a command the register map cannot encode
  estop,             ///< an e-stop request
};

struct Fault {
  FaultCause cause{FaultCause::communication};
  int axis{-1};               ///< the axis (0..2) for per-axis causes, -1 otherwise
  std::uint32_t bits{0};      ///< tt::RIG_FAULT_* to raise
  std::string reason{};       ///< for people

  /// One cause (and axis) is reported once until a reset.
  [[nodiscard]] std::tuple<FaultCause, int> key() const { return {cause, axis}; }
};

}  // namespace tt::bridge
