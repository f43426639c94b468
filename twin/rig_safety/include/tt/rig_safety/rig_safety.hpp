#pragma once
// The rig's lifecycle and its safety rules, without DDS or physics, so the twin process and the hardware
// bridge share one definition of "enabled", "fault" and "what a command may do".

#include <cstdint>
#include <string>

#include "tt/core/mechanism.hpp"

namespace tt::rig {

enum class RigMode { disabled, enabled, fault, estop };

/// Fault bits as RigState.fault_flags carries them (RIG_FAULT_* of idl/RigState.idl; tt::convert checks at
/// compile time that they agree).
namespace fault {
inline constexpr std::uint32_t command_timeout = 1;
inline constexpr std::uint32_t estop = 2;
inline constexpr std::uint32_t stroke_limit = 4;
inline constexpr std::uint32_t force_limit = 8;
inline constexpr std::uint32_t cable_slack = 16;
inline constexpr std::uint32_t communication = 32;
inline constexpr std::uint32_t controller = 64;
inline constexpr std::uint32_t internal = 128;
}  // namespace fault

enum class Request { enable, disable, estop, reset };

/// The lifecycle: DISABLED (commands refused, holding) -> ENABLED (commands applied); any fault -> FAULT
/// (holding); e-stop -> ESTOP (holding). Only a reset leaves FAULT or ESTOP, and it lands in DISABLED: a reset
/// never moves the rig.
class RigLifecycle {
 public:
  /// Applies a request; returns a message for the log when it is refused (empty when it was applied).
  std::string request(Request r);
  /// Enters FAULT with `bits` and a reason (kept until a reset).
  void raise(std::uint32_t bits, const std::string& reason);

  [[nodiscard]] RigMode mode() const { return mode_; }
  [[nodiscard]] bool enabled() const { return mode_ == RigMode::enabled; }
  [[nodiscard]] std::uint32_t faults() const { return faults_; }
  [[nodiscard]] const std::string& fault_text() const { return fault_text_; }

 private:
  RigMode mode_{RigMode::disabled};
  std::uint32_t faults_{0};
  std::string fault_text_;
};

/// A command within the actuators' limits: lengths clamped to the stroke, rates to the speed limit.
struct SafeCommand {
  Vec3 length{Vec3::Zero()};
  Vec3 rate{Vec3::Zero()};
  bool clamped{false};
  bool finite{true};
};
[[nodiscard]] SafeCommand make_safe(const ActuatorLimits& limits, const Vec3& length, const Vec3& rate);

/// The command-timeout rule: a stream may end at rest (the planner's last setpoint of a goal is at rest); it
/// is a fault when commands stop for longer than the timeout while the last one still moved.
[[nodiscard]] inline bool command_timed_out(bool last_moving, double seconds_since_last, double timeout) {
  return last_moving && seconds_since_last > timeout;
}
/// [m/s]: a command with a larger |rate| still moves. A stream that stops below it drifts less than 1 mm over
/// a 0.2 s timeout, after which the rig holds: the feed-forward's last command of a goal still follows the
/// platform's settling sway (1.3e-3 m/s after the paper's eq. 31 in sim time), and that is no motion to fault
/// on.
inline constexpr double kMovingRate = 5e-3;

}  // namespace tt::rig
