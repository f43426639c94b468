#pragma once
// Topic names of DESIGN.md §2, in one place so nobody retypes a string.
// Each name is also the name of the data_writer / data_reader QoS profile in deploy/profiles/*.xml: a writer
// or reader created through tt::dds takes its QoS from the profile of the same name.

#include <string>
#include <string_view>

namespace tt::topics {

inline constexpr std::string_view kRigDescription = "tt/rig/description";  ///< tt::RigDescription
inline constexpr std::string_view kGoal = "tt/plan/goal";                  ///< tt::Goal
inline constexpr std::string_view kGoalStatus = "tt/plan/goal_status";     ///< tt::GoalStatus (keyed by goal_id)
inline constexpr std::string_view kSetpoint = "tt/plan/setpoint";          ///< tt::Setpoint
inline constexpr std::string_view kActuatorCommand = "tt/ik/command";      ///< tt::ActuatorCommand
inline constexpr std::string_view kIkStatus = "tt/ik/status";              ///< tt::IkStatus
inline constexpr std::string_view kRigState = "tt/rig/state";              ///< tt::RigState
inline constexpr std::string_view kRigControl = "tt/rig/control";          ///< tt::RigControl
inline constexpr std::string_view kTwinTruth = "tt/twin/truth";            ///< tt::TwinTruth
inline constexpr std::string_view kHealth = "tt/health";                   ///< tt::Health
inline constexpr std::string_view kAlarm = "tt/monitor/alarm";            ///< tt::Alarm

/// Every topic above, in the order a recorder should list them (description first, DESIGN.md §6).
inline constexpr std::string_view kAll[] = {kRigDescription, kGoal,      kGoalStatus, kSetpoint,  kActuatorCommand,
                                            kIkStatus,       kRigState,  kRigControl, kTwinTruth, kHealth,
                                            kAlarm};

/// A topic under a prefix, for a second twin in shadow mode (DESIGN.md §9): with_prefix("shadow", kRigState)
/// is "shadow/tt/rig/state". An empty prefix leaves the name as it is. The QoS profile stays the unprefixed name.
[[nodiscard]] inline std::string with_prefix(std::string_view prefix, std::string_view topic) {
  std::string name;
  if (!prefix.empty()) {
    name.append(prefix);
    if (name.back() != '/') name.push_back('/');
  }
  name.append(topic);
  return name;
}

}  // namespace tt::topics
