#include "tt/msgjson/msgjson.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace tt::msgjson {
namespace {

using nlohmann::json;

// ------------------------------------------------------------------------------------------ field lists
// One list per IDL struct, in IDL order, used in both directions, so reading and writing cannot disagree on a
// name. When an IDL file gains a field, add it here; the unit test walks the independent field list of
// tests/msgs/sample_values.hpp and fails on any field that has no JSON member.

#define TT_FIELD(member) f(#member, [](auto& m) -> decltype(auto) { return m.member(); })

template <class F> void fields(const tt::MessageHeader*, F&& f) {
  TT_FIELD(stamp_ns); TT_FIELD(seq); TT_FIELD(writer_id);
}
template <class F> void fields(const tt::RigActuatorLimits*, F&& f) {
  TT_FIELD(length_min); TT_FIELD(length_max); TT_FIELD(force_min); TT_FIELD(force_max); TT_FIELD(speed_max);
  TT_FIELD(acceleration_max);
}
template <class F> void fields(const tt::ServoParameters*, F&& f) { TT_FIELD(stiffness); TT_FIELD(damping); }
template <class F> void fields(const tt::HydraulicParameters*, F&& f) {
  TT_FIELD(bore_diameter); TT_FIELD(rod_diameter); TT_FIELD(dead_volume); TT_FIELD(bulk_modulus);
  TT_FIELD(supply_pressure); TT_FIELD(tank_pressure); TT_FIELD(valve_gain); TT_FIELD(spool_time_constant);
  TT_FIELD(position_gain); TT_FIELD(feedforward_gain); TT_FIELD(viscous_friction); TT_FIELD(coulomb_friction);
}
template <class F> void fields(const tt::RigDescription*, F&& f) {
  TT_FIELD(header); TT_FIELD(version); TT_FIELD(backend); TT_FIELD(platform_node_radius);
  TT_FIELD(base_node_radius); TT_FIELD(spring_stiffness); TT_FIELD(spring_damping); TT_FIELD(cable_tension_min);
  TT_FIELD(actuator_limits); TT_FIELD(platform_mass); TT_FIELD(platform_inertia_body); TT_FIELD(payload_mass);
  TT_FIELD(gravity_base); TT_FIELD(actuator_model); TT_FIELD(servo); TT_FIELD(hydraulic); TT_FIELD(command_timeout);
}
template <class F> void fields(const tt::Waypoint*, F&& f) {
  TT_FIELD(position_base); TT_FIELD(segment_duration); TT_FIELD(dwell);
}
template <class F> void fields(const tt::Goal*, F&& f) {
  TT_FIELD(header); TT_FIELD(goal_id); TT_FIELD(kind); TT_FIELD(centre_xy); TT_FIELD(radii); TT_FIELD(height);
  TT_FIELD(period); TT_FIELD(number_of_periods); TT_FIELD(target_base); TT_FIELD(waypoints); TT_FIELD(duration);
  TT_FIELD(payload_mass);
}
template <class F> void fields(const tt::GoalStatus*, F&& f) {
  TT_FIELD(header); TT_FIELD(goal_id); TT_FIELD(state); TT_FIELD(reason_code); TT_FIELD(reason); TT_FIELD(progress); TT_FIELD(duration);
  TT_FIELD(first_failing_time); TT_FIELD(start_stamp_ns);
}
template <class F> void fields(const tt::Setpoint*, F&& f) {
  TT_FIELD(header); TT_FIELD(goal_id); TT_FIELD(position_base); TT_FIELD(velocity_base);
  TT_FIELD(acceleration_base); TT_FIELD(payload_mass); TT_FIELD(scored);
}
template <class F> void fields(const tt::ActuatorCommand*, F&& f) {
  TT_FIELD(header); TT_FIELD(length_commanded); TT_FIELD(length_rate_commanded); TT_FIELD(force_feedforward);
  TT_FIELD(setpoint_seq); TT_FIELD(setpoint_stamp_ns);
}
template <class F> void fields(const tt::IkStatus*, F&& f) {
  TT_FIELD(header); TT_FIELD(setpoint_seq); TT_FIELD(setpoint_stamp_ns); TT_FIELD(accepted); TT_FIELD(reason);
  TT_FIELD(reason_text);
}
template <class F> void fields(const tt::RigState*, F&& f) {
  TT_FIELD(header); TT_FIELD(length_measured); TT_FIELD(length_rate_measured); TT_FIELD(force_measured);
  TT_FIELD(pressure_a); TT_FIELD(pressure_b); TT_FIELD(pose_valid); TT_FIELD(pose_estimate_kind);
  TT_FIELD(position_estimate_base); TT_FIELD(orientation_estimate_wxyz); TT_FIELD(velocity_estimate_base);
  TT_FIELD(angular_velocity_estimate_body); TT_FIELD(mode); TT_FIELD(fault_flags); TT_FIELD(fault_text);
  TT_FIELD(last_command_seq); TT_FIELD(clamped);
}
template <class F> void fields(const tt::RigControl*, F&& f) {
  TT_FIELD(header); TT_FIELD(request); TT_FIELD(reason);
}
template <class F> void fields(const tt::TwinTruth*, F&& f) {
  TT_FIELD(header); TT_FIELD(position_base); TT_FIELD(orientation_wxyz); TT_FIELD(velocity_base);
  TT_FIELD(angular_velocity_body); TT_FIELD(spring_length); TT_FIELD(actuator_length);
  TT_FIELD(actuator_length_rate); TT_FIELD(actuator_force); TT_FIELD(cable_tension); TT_FIELD(energy_kinetic);
  TT_FIELD(energy_potential); TT_FIELD(energy_total);
}
template <class F> void fields(const tt::Health*, F&& f) {
  TT_FIELD(header); TT_FIELD(process_name); TT_FIELD(alive); TT_FIELD(mode); TT_FIELD(last_error);
  TT_FIELD(last_error_stamp_ns);
}
template <class F> void fields(const tt::Alarm*, F&& f) {
  TT_FIELD(header); TT_FIELD(kind); TT_FIELD(member); TT_FIELD(state); TT_FIELD(residual); TT_FIELD(threshold);
  TT_FIELD(since_ns); TT_FIELD(text);
}
#undef TT_FIELD

template <class T, class = void> struct is_struct : std::false_type {};
template <class T>
struct is_struct<T, std::void_t<decltype(fields(static_cast<const T*>(nullptr), [](const char*, auto) {}))>>
    : std::true_type {};
template <class T> struct is_std_array : std::false_type {};
template <class E, std::size_t N> struct is_std_array<std::array<E, N>> : std::true_type {};
template <class T> struct is_std_vector : std::false_type {};
template <class E, class A> struct is_std_vector<std::vector<E, A>> : std::true_type {};

// ---------------------------------------------------------------------------------------------- writing

template <class T> json write(const T& value) {
  if constexpr (is_struct<T>::value) {
    json out = json::object();
    fields(static_cast<const T*>(nullptr),
           [&](const char* member, auto accessor) { out[member] = write(accessor(value)); });
    return out;
  } else if constexpr (is_std_array<T>::value || is_std_vector<T>::value) {
    json out = json::array();
    for (const auto& element : value) out.push_back(write(element));
    return out;
  } else if constexpr (std::is_enum_v<T>) {
    const std::string_view name = to_name(value);
    if (name.empty()) return json(static_cast<std::uint32_t>(value));
    return json(std::string{name});
  } else if constexpr (std::is_floating_point_v<T>) {
    // nlohmann would print NaN as null anyway; say so explicitly, so the round trip is documented here.
    return std::isfinite(value) ? json(value) : json(nullptr);
  } else {
    static_assert(std::is_same_v<T, std::string> || std::is_same_v<T, bool> || std::is_integral_v<T>);
    return json(value);
  }
}

// ---------------------------------------------------------------------------------------------- reading

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::invalid_argument((path.empty() ? std::string{"message"} : path) + ": " + what);
}

std::string type_of(const json& j) { return j.type_name(); }

template <class T> void read(const json& j, T& out, const std::string& path) {
  if constexpr (is_struct<T>::value) {
    if (!j.is_object()) fail(path, "expected an object, got " + type_of(j));
    std::size_t known = 0;
    fields(static_cast<const T*>(nullptr), [&](const char* member, auto accessor) {
      const auto it = j.find(member);
      if (it == j.end()) return;
      ++known;
      read(*it, accessor(out), path.empty() ? std::string{member} : path + "." + member);
    });
    if (known != j.size()) {
      // Name the first member that is not a field: most likely a typo the user wants to see.
      for (const auto& [key, unused] : j.items()) {
        bool found = false;
        fields(static_cast<const T*>(nullptr), [&](const char* member, auto) { found = found || key == member; });
        if (!found) fail(path.empty() ? key : path + "." + key, "unknown field");
      }
    }
  } else if constexpr (is_std_array<T>::value) {
    if (!j.is_array() || j.size() != out.size()) {
      fail(path, "expected an array of " + std::to_string(out.size()) + ", got " +
                     (j.is_array() ? "an array of " + std::to_string(j.size()) : type_of(j)));
    }
    for (std::size_t i = 0; i < out.size(); ++i) read(j[i], out[i], path + "[" + std::to_string(i) + "]");
  } else if constexpr (is_std_vector<T>::value) {
    if (!j.is_array()) fail(path, "expected an array, got " + type_of(j));
    T values(j.size());
    for (std::size_t i = 0; i < values.size(); ++i) read(j[i], values[i], path + "[" + std::to_string(i) + "]");
    out = std::move(values);
  } else if constexpr (std::is_enum_v<T>) {
    if (!j.is_string()) fail(path, "expected a name (string), got " + type_of(j));
    try {
      out = from_name<T>(j.get_ref<const std::string&>());
    } catch (const std::invalid_argument& e) {
      fail(path, e.what());
    }
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!j.is_string()) fail(path, "expected a string, got " + type_of(j));
    out = j.get<std::string>();
  } else if constexpr (std::is_same_v<T, bool>) {
    if (!j.is_boolean()) fail(path, "expected true or false, got " + type_of(j));
    out = j.get<bool>();
  } else if constexpr (std::is_floating_point_v<T>) {
    if (j.is_null()) {
      out = std::numeric_limits<T>::quiet_NaN();
    } else {
      if (!j.is_number()) fail(path, "expected a number, got " + type_of(j));
      out = j.get<T>();
    }
  } else {
    static_assert(std::is_integral_v<T>);
    if (!j.is_number_integer()) fail(path, "expected an integer, got " + type_of(j));
    // nlohmann keeps non-negative integers as unsigned and negative ones as signed; check against T's range
    // in the matching domain, so no value wraps silently.
    if (j.is_number_unsigned()) {
      const auto v = j.get<std::uint64_t>();
      if (v > static_cast<std::uint64_t>(std::numeric_limits<T>::max())) fail(path, "integer out of range");
      out = static_cast<T>(v);
    } else {
      const auto v = j.get<std::int64_t>();
      if constexpr (std::is_unsigned_v<T>) {
        if (v < 0) fail(path, "expected a non-negative integer");
        if (static_cast<std::uint64_t>(v) > std::numeric_limits<T>::max()) fail(path, "integer out of range");
      } else {
        if (v < std::numeric_limits<T>::min() || v > std::numeric_limits<T>::max()) fail(path, "integer out of range");
      }
      out = static_cast<T>(v);
    }
  }
}

// ------------------------------------------------------------------------------------------ enum names
// Indexed by enumerator value, in IDL order.

constexpr std::string_view kBackend[] = {"twin", "hardware"};
constexpr std::string_view kActuatorModel[] = {"rigid", "servo", "hydraulic"};
constexpr std::string_view kGoalKind[] = {"circle_eq31", "line_eq32", "move_to", "waypoints", "hold", "cancel"};
constexpr std::string_view kGoalState[] = {"accepted", "rejected", "executing", "succeeded", "aborted", "cancelled"};
constexpr std::string_view kGoalReason[] = {"none",          "no_rig",           "rig_disabled",   "no_ik",
                                           "rig_not_ready", "busy",             "invalid_goal",   "out_of_workspace",
                                           "rig_fault",     "rig_silent",       "loop_stalled",   "ik_lost",
                                           "tracking_error", "cancelled",       "internal",       "rig_moving"};
constexpr std::string_view kIkReason[] = {"ok",           "not_finite",     "out_of_stroke",    "speed_limit",
                                          "no_equilibrium", "unstable",     "actuator_pulls",   "force_limit",
                                          "cable_slack",  "near_singularity", "no_description", "internal"};
constexpr std::string_view kRigMode[] = {"disabled", "enabled", "fault", "estop"};
constexpr std::string_view kPoseEstimateKind[] = {"none", "quasi_static", "dynamic"};
constexpr std::string_view kRigRequest[] = {"enable", "disable", "estop", "reset"};
constexpr std::string_view kProcessMode[] = {"starting", "running", "degraded", "stopping", "failed"};
constexpr std::string_view kAlarmKind[] = {"length_divergence", "force_divergence", "pose_divergence", "prediction_lost"};
constexpr std::string_view kAlarmState[] = {"raised", "cleared"};

// The tables must cover the generated enums exactly: the last enumerator indexes the last name.
static_assert(std::size(kBackend) == tt::BACKEND_HARDWARE + 1U);
static_assert(std::size(kActuatorModel) == tt::ACTUATOR_MODEL_HYDRAULIC + 1U);
static_assert(std::size(kGoalKind) == tt::GOAL_KIND_CANCEL + 1U);
static_assert(std::size(kGoalState) == tt::GOAL_STATE_CANCELLED + 1U);
static_assert(std::size(kGoalReason) == tt::GOAL_REASON_RIG_MOVING + 1U);
static_assert(std::size(kIkReason) == tt::IK_REASON_INTERNAL + 1U);
static_assert(std::size(kRigMode) == tt::RIG_MODE_ESTOP + 1U);
static_assert(std::size(kPoseEstimateKind) == tt::POSE_ESTIMATE_DYNAMIC + 1U);
static_assert(std::size(kRigRequest) == tt::RIG_REQUEST_RESET + 1U);
static_assert(std::size(kProcessMode) == tt::PROCESS_MODE_FAILED + 1U);
static_assert(std::size(kAlarmKind) == tt::ALARM_KIND_PREDICTION_LOST + 1U);
static_assert(std::size(kAlarmState) == tt::ALARM_STATE_CLEARED + 1U);

}  // namespace

std::span<const std::string_view> enum_names(tt::Backend) noexcept { return kBackend; }
std::span<const std::string_view> enum_names(tt::ActuatorModel) noexcept { return kActuatorModel; }
std::span<const std::string_view> enum_names(tt::GoalKind) noexcept { return kGoalKind; }
std::span<const std::string_view> enum_names(tt::GoalState) noexcept { return kGoalState; }
std::span<const std::string_view> enum_names(tt::GoalReason) noexcept { return kGoalReason; }
std::span<const std::string_view> enum_names(tt::IkReason) noexcept { return kIkReason; }
std::span<const std::string_view> enum_names(tt::RigMode) noexcept { return kRigMode; }
std::span<const std::string_view> enum_names(tt::PoseEstimate) noexcept { return kPoseEstimateKind; }
std::span<const std::string_view> enum_names(tt::RigRequest) noexcept { return kRigRequest; }
std::span<const std::string_view> enum_names(tt::ProcessMode) noexcept { return kProcessMode; }
std::span<const std::string_view> enum_names(tt::AlarmKind) noexcept { return kAlarmKind; }
std::span<const std::string_view> enum_names(tt::AlarmState) noexcept { return kAlarmState; }

template <class Enum> Enum from_name(std::string_view name) {
  const auto names = enum_names(Enum{});
  std::string valid;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<Enum>(i);
    valid += (i == 0 ? "" : ", ") + std::string{names[i]};
  }
  throw std::invalid_argument("'" + std::string{name} + "' is not one of " + valid);
}

template tt::Backend from_name<tt::Backend>(std::string_view);
template tt::ActuatorModel from_name<tt::ActuatorModel>(std::string_view);
template tt::GoalKind from_name<tt::GoalKind>(std::string_view);
template tt::GoalState from_name<tt::GoalState>(std::string_view);
template tt::GoalReason from_name<tt::GoalReason>(std::string_view);
template tt::IkReason from_name<tt::IkReason>(std::string_view);
template tt::RigMode from_name<tt::RigMode>(std::string_view);
template tt::PoseEstimate from_name<tt::PoseEstimate>(std::string_view);
template tt::RigRequest from_name<tt::RigRequest>(std::string_view);
template tt::ProcessMode from_name<tt::ProcessMode>(std::string_view);

#define TT_MSGJSON_CONVERSIONS(Type)                                                       \
  nlohmann::json to_json(const tt::Type& value) { return write(value); }                   \
  void from_json(const nlohmann::json& json, tt::Type& out) { read(json, out, std::string{}); }

TT_MSGJSON_CONVERSIONS(MessageHeader)
TT_MSGJSON_CONVERSIONS(RigActuatorLimits)
TT_MSGJSON_CONVERSIONS(ServoParameters)
TT_MSGJSON_CONVERSIONS(HydraulicParameters)
TT_MSGJSON_CONVERSIONS(RigDescription)
TT_MSGJSON_CONVERSIONS(Waypoint)
TT_MSGJSON_CONVERSIONS(Goal)
TT_MSGJSON_CONVERSIONS(GoalStatus)
TT_MSGJSON_CONVERSIONS(Setpoint)
TT_MSGJSON_CONVERSIONS(ActuatorCommand)
TT_MSGJSON_CONVERSIONS(IkStatus)
TT_MSGJSON_CONVERSIONS(RigState)
TT_MSGJSON_CONVERSIONS(RigControl)
TT_MSGJSON_CONVERSIONS(TwinTruth)
TT_MSGJSON_CONVERSIONS(Health)
TT_MSGJSON_CONVERSIONS(Alarm)
#undef TT_MSGJSON_CONVERSIONS

}  // namespace tt::msgjson
