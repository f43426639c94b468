#pragma once
// JSON for every message type of idl/ (nlohmann::json), for CLI tools and scripts: `ttctl echo`, `ttctl status`,
// tests. The mapping is mechanical, so a script can be written from the IDL alone:
//   - a struct is an object whose member names are the IDL field names (header: {"stamp_ns","seq","writer_id"});
//   - a fixed array or a sequence is a JSON array; a nested struct is a nested object;
//   - an enum is its enumerator's lower-case name without the type prefix: RIG_MODE_ENABLED -> "enabled",
//     GOAL_KIND_CIRCLE_EQ31 -> "circle_eq31" (an out-of-range value from a newer writer is written as its number);
//   - numbers keep their type (int64 stamps stay exact); a NaN or infinite double is written as null (JSON
//     has no NaN), and null reads back as NaN;
//   - bit sets such as RigState.fault_flags stay numbers (RIG_FAULT_* of RigState.idl).
// Reading (from_json) is strict: an unknown member, a wrong type or an out-of-range integer throws
// std::invalid_argument naming the field ("waypoints[1].dwell: expected a number"); a member left out keeps
// the value the target already has, so `{"goal_id":"g1","kind":"hold"}` is a complete hold goal.

#include <span>
#include <string_view>

#include <nlohmann/json.hpp>

#include "tt/msgs/ActuatorCommand.h"
#include "tt/msgs/Goal.h"
#include "tt/msgs/GoalStatus.h"
#include "tt/msgs/Alarm.h"
#include "tt/msgs/Health.h"
#include "tt/msgs/IkStatus.h"
#include "tt/msgs/MessageHeader.h"
#include "tt/msgs/RigControl.h"
#include "tt/msgs/RigDescription.h"
#include "tt/msgs/RigState.h"
#include "tt/msgs/Setpoint.h"
#include "tt/msgs/TwinTruth.h"

namespace tt::msgjson {

// ------------------------------------------------------------------------------------------------- enums

/// Every enumerator's JSON name, indexed by its value (enum_names(tt::RigMode{})[1] == "enabled").
[[nodiscard]] std::span<const std::string_view> enum_names(tt::Backend) noexcept;
[[nodiscard]] std::span<const std::string_view> enum_names(tt::ActuatorModel) noexcept;
[[nodiscard]] std::span<const std::string_view> enum_names(tt::GoalKind) noexcept;
[[nodiscard]] std::span<const std::string_view> enum_names(tt::GoalState) noexcept;
[[nodiscard]] std::span<const std::string_view> enum_names(tt::GoalReason) noexcept;
[[nodiscard]] std::span<const std::string_view> enum_names(tt::IkReason) noexcept;
[[nodiscard]] std::span<const std::string_view> enum_names(tt::RigMode) noexcept;
[[nodiscard]] std::span<const std::string_view> enum_names(tt::PoseEstimate) noexcept;
[[nodiscard]] std::span<const std::string_view> enum_names(tt::RigRequest) noexcept;
[[nodiscard]] std::span<const std::string_view> enum_names(tt::ProcessMode) noexcept;
[[nodiscard]] std::span<const std::string_view> enum_names(tt::AlarmKind) noexcept;
[[nodiscard]] std::span<const std::string_view> enum_names(tt::AlarmState) noexcept;

/// The JSON name of `value`; empty for a value outside the enum.
template <class Enum> [[nodiscard]] std::string_view to_name(Enum value) noexcept {
  const auto names = enum_names(Enum{});
  const auto index = static_cast<std::size_t>(value);
  return index < names.size() ? names[index] : std::string_view{};
}

/// The enumerator named `name` (as to_name writes it); std::invalid_argument listing the names otherwise.
template <class Enum> [[nodiscard]] Enum from_name(std::string_view name);

// ------------------------------------------------------------------------------------- message -> JSON

[[nodiscard]] nlohmann::json to_json(const tt::MessageHeader& value);
[[nodiscard]] nlohmann::json to_json(const tt::RigActuatorLimits& value);
[[nodiscard]] nlohmann::json to_json(const tt::ServoParameters& value);
[[nodiscard]] nlohmann::json to_json(const tt::HydraulicParameters& value);
[[nodiscard]] nlohmann::json to_json(const tt::RigDescription& value);
[[nodiscard]] nlohmann::json to_json(const tt::Waypoint& value);
[[nodiscard]] nlohmann::json to_json(const tt::Goal& value);
[[nodiscard]] nlohmann::json to_json(const tt::GoalStatus& value);
[[nodiscard]] nlohmann::json to_json(const tt::Setpoint& value);
[[nodiscard]] nlohmann::json to_json(const tt::ActuatorCommand& value);
[[nodiscard]] nlohmann::json to_json(const tt::IkStatus& value);
[[nodiscard]] nlohmann::json to_json(const tt::RigState& value);
[[nodiscard]] nlohmann::json to_json(const tt::RigControl& value);
[[nodiscard]] nlohmann::json to_json(const tt::TwinTruth& value);
[[nodiscard]] nlohmann::json to_json(const tt::Health& value);
[[nodiscard]] nlohmann::json to_json(const tt::Alarm& value);

// ------------------------------------------------------------------------------------- JSON -> message

/// Overwrites the members of `out` that `json` names (see the rules at the top). Throws std::invalid_argument.
void from_json(const nlohmann::json& json, tt::MessageHeader& out);
void from_json(const nlohmann::json& json, tt::RigActuatorLimits& out);
void from_json(const nlohmann::json& json, tt::ServoParameters& out);
void from_json(const nlohmann::json& json, tt::HydraulicParameters& out);
void from_json(const nlohmann::json& json, tt::RigDescription& out);
void from_json(const nlohmann::json& json, tt::Waypoint& out);
void from_json(const nlohmann::json& json, tt::Goal& out);
void from_json(const nlohmann::json& json, tt::GoalStatus& out);
void from_json(const nlohmann::json& json, tt::Setpoint& out);
void from_json(const nlohmann::json& json, tt::ActuatorCommand& out);
void from_json(const nlohmann::json& json, tt::IkStatus& out);
void from_json(const nlohmann::json& json, tt::RigState& out);
void from_json(const nlohmann::json& json, tt::RigControl& out);
void from_json(const nlohmann::json& json, tt::TwinTruth& out);
void from_json(const nlohmann::json& json, tt::Health& out);
void from_json(const nlohmann::json& json, tt::Alarm& out);

}  // namespace tt::msgjson
