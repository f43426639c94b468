#pragma once
// Test support shared by the CDR round-trip test and the DDS exchange test: a field list per message type,
// used to fill a sample with values that differ from field to field (and from the generated defaults), and to
// compare two samples field by field with a readable list of differences. The comparison is our own, not the
// generated operator==, so a field that the generated code forgot to serialise or compare is still caught.

#include <array>
#include <cstdint>
#include <iomanip>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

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

namespace tt::test {

// Number of enumerators of each IDL enum, so a filled enum field takes a valid, non-default value.
constexpr std::uint32_t enum_size(tt::Backend) { return 2; }
constexpr std::uint32_t enum_size(tt::ActuatorModel) { return 3; }
constexpr std::uint32_t enum_size(tt::GoalKind) { return 6; }
constexpr std::uint32_t enum_size(tt::GoalState) { return 6; }
constexpr std::uint32_t enum_size(tt::GoalReason) { return tt::GOAL_REASON_RIG_MOVING + 1U; }
constexpr std::uint32_t enum_size(tt::IkReason) { return 12; }
constexpr std::uint32_t enum_size(tt::RigMode) { return 4; }
constexpr std::uint32_t enum_size(tt::PoseEstimate) { return 3; }
constexpr std::uint32_t enum_size(tt::RigRequest) { return 4; }
constexpr std::uint32_t enum_size(tt::ProcessMode) { return 5; }
constexpr std::uint32_t enum_size(tt::AlarmKind) { return tt::ALARM_KIND_PREDICTION_LOST + 1U; }
constexpr std::uint32_t enum_size(tt::AlarmState) { return 2; }

// Accessor of one member: works on const (read) and non-const (write) samples alike.
#define TT_FIELD(member) f(#member, [](auto& m) -> decltype(auto) { return m.member(); })

template <class F> void for_each_field(const tt::MessageHeader*, F&& f) {
  TT_FIELD(stamp_ns); TT_FIELD(seq); TT_FIELD(writer_id);
}
template <class F> void for_each_field(const tt::RigActuatorLimits*, F&& f) {
  TT_FIELD(length_min); TT_FIELD(length_max); TT_FIELD(force_min); TT_FIELD(force_max); TT_FIELD(speed_max);
  TT_FIELD(acceleration_max);
}
template <class F> void for_each_field(const tt::ServoParameters*, F&& f) { TT_FIELD(stiffness); TT_FIELD(damping); }
template <class F> void for_each_field(const tt::HydraulicParameters*, F&& f) {
  TT_FIELD(bore_diameter); TT_FIELD(rod_diameter); TT_FIELD(dead_volume); TT_FIELD(bulk_modulus);
  TT_FIELD(supply_pressure); TT_FIELD(tank_pressure); TT_FIELD(valve_gain); TT_FIELD(spool_time_constant);
  TT_FIELD(position_gain); TT_FIELD(feedforward_gain); TT_FIELD(viscous_friction); TT_FIELD(coulomb_friction);
}
template <class F> void for_each_field(const tt::RigDescription*, F&& f) {
  TT_FIELD(header); TT_FIELD(version); TT_FIELD(backend); TT_FIELD(platform_node_radius); TT_FIELD(base_node_radius);
  TT_FIELD(spring_stiffness); TT_FIELD(spring_damping); TT_FIELD(cable_tension_min); TT_FIELD(actuator_limits);
  TT_FIELD(platform_mass); TT_FIELD(platform_inertia_body); TT_FIELD(payload_mass); TT_FIELD(gravity_base);
  TT_FIELD(actuator_model); TT_FIELD(servo); TT_FIELD(hydraulic); TT_FIELD(command_timeout);
}
template <class F> void for_each_field(const tt::Waypoint*, F&& f) {
  TT_FIELD(position_base); TT_FIELD(segment_duration); TT_FIELD(dwell);
}
template <class F> void for_each_field(const tt::Goal*, F&& f) {
  TT_FIELD(header); TT_FIELD(goal_id); TT_FIELD(kind); TT_FIELD(centre_xy); TT_FIELD(radii); TT_FIELD(height);
  TT_FIELD(period); TT_FIELD(number_of_periods); TT_FIELD(target_base); TT_FIELD(waypoints); TT_FIELD(duration);
  TT_FIELD(payload_mass);
}
template <class F> void for_each_field(const tt::GoalStatus*, F&& f) {
  TT_FIELD(header); TT_FIELD(goal_id); TT_FIELD(state); TT_FIELD(reason_code); TT_FIELD(reason);
  TT_FIELD(progress); TT_FIELD(duration); TT_FIELD(first_failing_time); TT_FIELD(start_stamp_ns);
}
template <class F> void for_each_field(const tt::Setpoint*, F&& f) {
  TT_FIELD(header); TT_FIELD(goal_id); TT_FIELD(position_base); TT_FIELD(velocity_base);
  TT_FIELD(acceleration_base); TT_FIELD(payload_mass); TT_FIELD(scored);
}
template <class F> void for_each_field(const tt::ActuatorCommand*, F&& f) {
  TT_FIELD(header); TT_FIELD(length_commanded); TT_FIELD(length_rate_commanded); TT_FIELD(force_feedforward);
  TT_FIELD(setpoint_seq); TT_FIELD(setpoint_stamp_ns);
}
template <class F> void for_each_field(const tt::IkStatus*, F&& f) {
  TT_FIELD(header); TT_FIELD(setpoint_seq); TT_FIELD(setpoint_stamp_ns); TT_FIELD(accepted); TT_FIELD(reason);
  TT_FIELD(reason_text);
}
template <class F> void for_each_field(const tt::RigState*, F&& f) {
  TT_FIELD(header); TT_FIELD(length_measured); TT_FIELD(length_rate_measured); TT_FIELD(force_measured);
  TT_FIELD(pressure_a); TT_FIELD(pressure_b); TT_FIELD(pose_valid); TT_FIELD(pose_estimate_kind);
  TT_FIELD(position_estimate_base); TT_FIELD(orientation_estimate_wxyz); TT_FIELD(velocity_estimate_base);
  TT_FIELD(angular_velocity_estimate_body); TT_FIELD(mode); TT_FIELD(fault_flags); TT_FIELD(fault_text);
  TT_FIELD(last_command_seq); TT_FIELD(clamped);
}
template <class F> void for_each_field(const tt::RigControl*, F&& f) {
  TT_FIELD(header); TT_FIELD(request); TT_FIELD(reason);
}
template <class F> void for_each_field(const tt::TwinTruth*, F&& f) {
  TT_FIELD(header); TT_FIELD(position_base); TT_FIELD(orientation_wxyz); TT_FIELD(velocity_base);
  TT_FIELD(angular_velocity_body); TT_FIELD(spring_length); TT_FIELD(actuator_length);
  TT_FIELD(actuator_length_rate); TT_FIELD(actuator_force); TT_FIELD(cable_tension); TT_FIELD(energy_kinetic);
  TT_FIELD(energy_potential); TT_FIELD(energy_total);
}
template <class F> void for_each_field(const tt::Health*, F&& f) {
  TT_FIELD(header); TT_FIELD(process_name); TT_FIELD(alive); TT_FIELD(mode); TT_FIELD(last_error);
  TT_FIELD(last_error_stamp_ns);
}
template <class F> void for_each_field(const tt::Alarm*, F&& f) {
  TT_FIELD(header); TT_FIELD(kind); TT_FIELD(member); TT_FIELD(state); TT_FIELD(residual); TT_FIELD(threshold);
  TT_FIELD(since_ns); TT_FIELD(text);
}
#undef TT_FIELD

template <class T, class = void> struct is_struct : std::false_type {};
template <class T>
struct is_struct<T, std::void_t<decltype(for_each_field(static_cast<const T*>(nullptr), [](const char*, auto) {}))>>
    : std::true_type {};

template <class T> struct is_std_array : std::false_type {};
template <class E, std::size_t N> struct is_std_array<std::array<E, N>> : std::true_type {};
template <class T> struct is_std_vector : std::false_type {};
template <class E, class A> struct is_std_vector<std::vector<E, A>> : std::true_type {};

/// Writes a value into every field; `counter` makes each field's value differ from every other field's.
class Filler {
 public:
  explicit Filler(std::uint64_t salt) : counter_{salt * 1000U + 1U} {}

  template <class T> void fill(T& value, const std::string& name) {
    ++counter_;
    if constexpr (is_struct<T>::value) {
      for_each_field(static_cast<const T*>(nullptr), [&](const char* member, auto accessor) {
        fill(accessor(value), name + "." + member);
      });
    } else if constexpr (is_std_array<T>::value) {
      for (std::size_t i = 0; i < value.size(); ++i) fill(value[i], name + "[" + std::to_string(i) + "]");
    } else if constexpr (is_std_vector<T>::value) {
      value.resize(3);
      for (std::size_t i = 0; i < value.size(); ++i) fill(value[i], name + "[" + std::to_string(i) + "]");
    } else if constexpr (std::is_same_v<T, std::string>) {
      // Non-ASCII and a length that is not a multiple of 4, so CDR padding is exercised.
      value = name + " #" + std::to_string(counter_) + " \xC2\xB5m";
    } else if constexpr (std::is_same_v<T, bool>) {
      value = true;  // the generated default is false
    } else if constexpr (std::is_enum_v<T>) {
      value = static_cast<T>(1U + counter_ % (enum_size(T{}) - 1U));
    } else if constexpr (std::is_floating_point_v<T>) {
      // Not representable in float and not an integer: a truncation to float or int shows.
      value = static_cast<T>(counter_) + 0.1234567890123;
    } else {
      static_assert(std::is_integral_v<T>);
      // The high bits set where the type has them, so a narrowed field shows.
      value = static_cast<T>(counter_ | (std::uint64_t{1} << (8 * sizeof(T) - 2)));
    }
  }

 private:
  std::uint64_t counter_;
};

/// A sample of T with every field set; different salts give different samples.
template <class T> [[nodiscard]] T make_sample(std::uint64_t salt) {
  T sample;
  Filler{salt}.fill(sample, "");
  return sample;
}

/// Every field where a and b differ, as "name: a != b"; empty when they are equal.
template <class T> void collect_differences(const T& a, const T& b, const std::string& name,
                                            std::vector<std::string>& out) {
  if constexpr (is_struct<T>::value) {
    for_each_field(static_cast<const T*>(nullptr), [&](const char* member, auto accessor) {
      collect_differences(accessor(a), accessor(b), name + "." + member, out);
    });
  } else if constexpr (is_std_array<T>::value || is_std_vector<T>::value) {
    if (a.size() != b.size()) {
      out.push_back(name + ": size " + std::to_string(a.size()) + " != " + std::to_string(b.size()));
      return;
    }
    for (std::size_t i = 0; i < a.size(); ++i) collect_differences(a[i], b[i], name + "[" + std::to_string(i) + "]", out);
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (a != b) out.push_back(name + ": \"" + a + "\" != \"" + b + "\"");
  } else if constexpr (std::is_enum_v<T>) {
    if (a != b) {
      out.push_back(name + ": " + std::to_string(static_cast<std::uint32_t>(a)) + " != " +
                    std::to_string(static_cast<std::uint32_t>(b)));
    }
  } else {
    // Exact comparison on purpose: CDR carries IEEE doubles bit for bit; printed with every digit.
    if (a != b) {
      std::ostringstream text;
      text << std::setprecision(17) << name << ": " << +a << " != " << +b;
      out.push_back(text.str());
    }
  }
}

template <class T> [[nodiscard]] std::vector<std::string> differences(const T& a, const T& b) {
  std::vector<std::string> out;
  collect_differences(a, b, "", out);
  return out;
}

/// Number of leaf fields of a sample: scalars and strings, each array element, and each sequence as one (a
/// sequence that differs in length from another's is one difference).
template <class T> [[nodiscard]] std::size_t leaf_count(const T& sample) {
  std::size_t n = 0;
  auto count = [&n](const auto& self, const auto& value) -> void {
    using V = std::decay_t<decltype(value)>;
    if constexpr (is_struct<V>::value) {
      for_each_field(static_cast<const V*>(nullptr), [&](const char*, auto accessor) { self(self, accessor(value)); });
    } else if constexpr (is_std_array<V>::value) {
      for (const auto& e : value) self(self, e);
    } else {
      ++n;
    }
  };
  count(count, sample);
  return n;
}

}  // namespace tt::test
