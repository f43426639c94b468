// tt::msgjson: the JSON of every message type, checked against oracles that do not share its code: the field
// lists of tests/msgs/sample_values.hpp (kept by the IDL's owner) and the enumerators parsed from idl/*.idl.

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "sample_values.hpp"
#include "tt/msgjson/echo.hpp"
#include "tt/msgjson/msgjson.hpp"
#include "tt/msgs/ActuatorCommandPubSubTypes.h"
#include "tt/msgs/AlarmPubSubTypes.h"
#include "tt/msgs/GoalPubSubTypes.h"
#include "tt/msgs/GoalStatusPubSubTypes.h"
#include "tt/msgs/HealthPubSubTypes.h"
#include "tt/msgs/IkStatusPubSubTypes.h"
#include "tt/msgs/RigControlPubSubTypes.h"
#include "tt/msgs/RigDescriptionPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/SetpointPubSubTypes.h"
#include "tt/msgs/TwinTruthPubSubTypes.h"
#include "tt/msgs/topics.hpp"

namespace {

using nlohmann::json;

// ------------------------------------------------------------------------------- oracle: the IDL files

std::string upper_snake(const std::string& camel) {
  std::string out;
  for (std::size_t i = 0; i < camel.size(); ++i) {
    const char c = camel[i];
    if (i > 0 && std::isupper(static_cast<unsigned char>(c)) && std::islower(static_cast<unsigned char>(camel[i - 1]))) {
      out.push_back('_');
    }
    out.push_back(static_cast<char>(std::toupper(static_cast<unsigned char>(c))));
  }
  return out;
}

// enum type name -> expected JSON names in declaration order, from the IDL text.
std::map<std::string, std::vector<std::string>> idl_enum_names() {
  std::map<std::string, std::vector<std::string>> out;
  for (const auto& entry : std::filesystem::directory_iterator{TT_IDL_DIR}) {
    if (entry.path().extension() != ".idl") continue;
    std::ifstream file{entry.path()};
    std::stringstream text;
    for (std::string line; std::getline(file, line);) text << line.substr(0, line.find("//")) << '\n';
    const std::string idl = text.str();
    const std::regex enum_re{R"(enum\s+(\w+)\s*\{([^}]*)\})"};
    for (auto it = std::sregex_iterator(idl.begin(), idl.end(), enum_re); it != std::sregex_iterator(); ++it) {
      const std::string type = (*it)[1];
      const std::string prefix = upper_snake(type) + "_";
      const std::string body = (*it)[2];
      const std::regex name_re{R"(\w+)"};
      for (auto n = std::sregex_iterator(body.begin(), body.end(), name_re); n != std::sregex_iterator(); ++n) {
        std::string name = n->str();
        EXPECT_EQ(name.rfind(prefix, 0), 0U) << name << " does not start with " << prefix;
        name = name.substr(prefix.size());
        for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        out[type].push_back(name);
      }
    }
  }
  return out;
}

const std::map<std::string, std::vector<std::string>>& idl_enums() {
  static const auto names = idl_enum_names();
  return names;
}

std::string idl_type_name(tt::Backend) { return "Backend"; }
std::string idl_type_name(tt::ActuatorModel) { return "ActuatorModel"; }
std::string idl_type_name(tt::GoalKind) { return "GoalKind"; }
std::string idl_type_name(tt::GoalReason) { return "GoalReason"; }
std::string idl_type_name(tt::GoalState) { return "GoalState"; }
std::string idl_type_name(tt::IkReason) { return "IkReason"; }
std::string idl_type_name(tt::RigMode) { return "RigMode"; }
std::string idl_type_name(tt::PoseEstimate) { return "PoseEstimate"; }
std::string idl_type_name(tt::RigRequest) { return "RigRequest"; }
std::string idl_type_name(tt::ProcessMode) { return "ProcessMode"; }
std::string idl_type_name(tt::AlarmKind) { return "AlarmKind"; }
std::string idl_type_name(tt::AlarmState) { return "AlarmState"; }

template <class Enum> std::string expected_name(Enum value) {
  const auto& names = idl_enums().at(idl_type_name(value));
  return names.at(static_cast<std::size_t>(value));
}

// ------------------------------------------------------------------ JSON vs sample, field by field

template <class T> void compare(const json& j, const T& value, const std::string& path, std::vector<std::string>& out) {
  using tt::test::for_each_field;
  if constexpr (tt::test::is_struct<T>::value) {
    if (!j.is_object()) {
      out.push_back(path + ": not an object");
      return;
    }
    std::size_t fields = 0;
    for_each_field(static_cast<const T*>(nullptr), [&](const char* member, auto accessor) {
      ++fields;
      const auto it = j.find(member);
      if (it == j.end()) {
        out.push_back(path + "." + member + ": missing");
        return;
      }
      compare(*it, accessor(value), path + "." + member, out);
    });
    if (j.size() != fields) out.push_back(path + ": " + std::to_string(j.size()) + " members for " + std::to_string(fields) + " fields");
  } else if constexpr (tt::test::is_std_array<T>::value || tt::test::is_std_vector<T>::value) {
    if (!j.is_array() || j.size() != value.size()) {
      out.push_back(path + ": not an array of " + std::to_string(value.size()));
      return;
    }
    for (std::size_t i = 0; i < value.size(); ++i) compare(j[i], value[i], path + "[" + std::to_string(i) + "]", out);
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!j.is_string() || j.get<std::string>() != value) out.push_back(path + ": " + j.dump() + " != \"" + value + "\"");
  } else if constexpr (std::is_same_v<T, bool>) {
    if (!j.is_boolean() || j.get<bool>() != value) out.push_back(path + ": " + j.dump());
  } else if constexpr (std::is_enum_v<T>) {
    if (!j.is_string() || j.get<std::string>() != expected_name(value)) {
      out.push_back(path + ": " + j.dump() + " != \"" + expected_name(value) + "\"");
    }
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!j.is_number_float() || j.get<double>() != value) out.push_back(path + ": " + j.dump());
  } else if constexpr (std::is_unsigned_v<T>) {
    if (!j.is_number_unsigned() || j.get<std::uint64_t>() != value) out.push_back(path + ": " + j.dump());
  } else {
    if (!j.is_number_integer() || j.get<std::int64_t>() != value) out.push_back(path + ": " + j.dump());
  }
}

template <class T> void expect_json_is_sample(std::uint64_t salt) {
  const T sample = tt::test::make_sample<T>(salt);
  const json j = tt::msgjson::to_json(sample);
  std::vector<std::string> problems;
  compare(j, sample, "", problems);
  for (const auto& p : problems) ADD_FAILURE() << typeid(T).name() << p;
  // Enough leaves were checked that a silently skipped field would have shown.
  EXPECT_GT(tt::test::leaf_count(sample), 3U);
}

template <class T> void expect_round_trip(std::uint64_t salt) {
  const T sample = tt::test::make_sample<T>(salt);
  // Through text, as a script would see it.
  const json parsed = json::parse(tt::msgjson::to_json(sample).dump());
  T back;
  tt::msgjson::from_json(parsed, back);
  for (const auto& d : tt::test::differences(sample, back)) ADD_FAILURE() << typeid(T).name() << d;
}

#define TT_EVERY_TYPE(CHECK)                                                                               \
  CHECK<tt::RigDescription>(1); CHECK<tt::Goal>(2); CHECK<tt::GoalStatus>(3); CHECK<tt::Setpoint>(4);    \
  CHECK<tt::ActuatorCommand>(5); CHECK<tt::IkStatus>(6); CHECK<tt::RigState>(7); CHECK<tt::RigControl>(8); \
  CHECK<tt::TwinTruth>(9); CHECK<tt::Health>(10)

TEST(MsgJson, EveryFieldOfEveryTypeAppearsWithItsValue) { TT_EVERY_TYPE(expect_json_is_sample); }

TEST(MsgJson, TextRoundTripReproducesEveryField) { TT_EVERY_TYPE(expect_round_trip); }

// cdr_to_json: the bytes the generated type serializes decode to the JSON of the sample; cut short, they throw.
template <class PubSubType> void expect_cdr_decodes(std::string_view topic, std::uint64_t salt) {
  auto sample = tt::test::make_sample<typename PubSubType::type>(salt);
  PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload{type.getSerializedSizeProvider(&sample)()};
  ASSERT_TRUE(type.serialize(&sample, &payload));
  const tt::msgjson::CdrToJson decode = tt::msgjson::cdr_to_json(topic);
  ASSERT_NE(decode, nullptr) << topic;
  const std::vector<std::uint8_t> cdr(payload.data, payload.data + payload.length);
  EXPECT_EQ(decode(cdr), tt::msgjson::to_json(sample)) << topic;
  EXPECT_THROW((void)decode(std::span{cdr}.first(6)), std::invalid_argument) << topic;
}

TEST(MsgJson, CdrOfEveryTopicDecodesToTheJsonOfItsSample) {
  expect_cdr_decodes<tt::RigDescriptionPubSubType>(tt::topics::kRigDescription, 1);
  expect_cdr_decodes<tt::GoalPubSubType>(tt::topics::kGoal, 2);
  expect_cdr_decodes<tt::GoalStatusPubSubType>(tt::topics::kGoalStatus, 3);
  expect_cdr_decodes<tt::SetpointPubSubType>(tt::topics::kSetpoint, 4);
  expect_cdr_decodes<tt::ActuatorCommandPubSubType>(tt::topics::kActuatorCommand, 5);
  expect_cdr_decodes<tt::IkStatusPubSubType>(tt::topics::kIkStatus, 6);
  expect_cdr_decodes<tt::RigStatePubSubType>(tt::topics::kRigState, 7);
  expect_cdr_decodes<tt::RigControlPubSubType>(tt::topics::kRigControl, 8);
  expect_cdr_decodes<tt::TwinTruthPubSubType>(tt::topics::kTwinTruth, 9);
  expect_cdr_decodes<tt::HealthPubSubType>(tt::topics::kHealth, 10);
  expect_cdr_decodes<tt::AlarmPubSubType>(tt::topics::kAlarm, 11);
  EXPECT_EQ(tt::msgjson::cdr_to_json("tt/no/such"), nullptr);
}

template <class Enum> void expect_enum_names_follow_idl() {
  const auto names = tt::msgjson::enum_names(Enum{});
  const auto& expected = idl_enums().at(idl_type_name(Enum{}));
  ASSERT_EQ(names.size(), expected.size()) << idl_type_name(Enum{});
  for (std::size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(names[i], expected[i]) << idl_type_name(Enum{}) << " #" << i;
    EXPECT_EQ(tt::msgjson::from_name<Enum>(expected[i]), static_cast<Enum>(i));
    EXPECT_EQ(tt::msgjson::to_name(static_cast<Enum>(i)), expected[i]);
  }
}

TEST(MsgJson, EnumNamesAreTheIdlEnumeratorsInLowerCaseWithoutPrefix) {
  ASSERT_EQ(idl_enums().size(), 12U) << "an IDL enum was added: give it names in msgjson and a line here";
  expect_enum_names_follow_idl<tt::Backend>();
  expect_enum_names_follow_idl<tt::ActuatorModel>();
  expect_enum_names_follow_idl<tt::GoalKind>();
  expect_enum_names_follow_idl<tt::GoalState>();
  expect_enum_names_follow_idl<tt::GoalReason>();
  expect_enum_names_follow_idl<tt::IkReason>();
  expect_enum_names_follow_idl<tt::RigMode>();
  expect_enum_names_follow_idl<tt::PoseEstimate>();
  expect_enum_names_follow_idl<tt::RigRequest>();
  expect_enum_names_follow_idl<tt::ProcessMode>();
  expect_enum_names_follow_idl<tt::AlarmKind>();
  expect_enum_names_follow_idl<tt::AlarmState>();
  // The names scripts are written against (issue 4, DESIGN.md): spelled out once.
  EXPECT_EQ(tt::msgjson::to_name(tt::RIG_MODE_ENABLED), "enabled");
  EXPECT_EQ(tt::msgjson::to_name(tt::RIG_MODE_ESTOP), "estop");
  EXPECT_EQ(tt::msgjson::to_name(tt::GOAL_KIND_CIRCLE_EQ31), "circle_eq31");
  EXPECT_EQ(tt::msgjson::to_name(tt::GOAL_STATE_CANCELLED), "cancelled");
  EXPECT_EQ(tt::msgjson::to_name(tt::IK_REASON_NEAR_SINGULARITY), "near_singularity");
  EXPECT_EQ(tt::msgjson::to_name(tt::GOAL_REASON_OUT_OF_WORKSPACE), "out_of_workspace");
}

TEST(MsgJson, HeaderIsStampSeqWriterId) {
  tt::MessageHeader header;
  header.stamp_ns(1'700'000'000'123'456'789);  // needs all 64 bits: a double would round it
  header.seq(18'446'744'073'709'551'615ULL);
  header.writer_id("tt-twin");
  EXPECT_EQ(tt::msgjson::to_json(header).dump(),
            R"({"seq":18446744073709551615,"stamp_ns":1700000000123456789,"writer_id":"tt-twin"})");
}

TEST(MsgJson, FilledRigStateHasNamedFieldsAndValues) {
  tt::RigState state;
  state.header().stamp_ns(42);
  state.header().seq(7);
  state.header().writer_id("tt-bridge");
  state.length_measured({0.51, 0.52, 0.53});
  state.force_measured({10.5, -1.25, 3.0});
  state.mode(tt::RIG_MODE_FAULT);
  state.fault_flags(tt::RIG_FAULT_COMMAND_TIMEOUT | tt::RIG_FAULT_STROKE_LIMIT);
  state.fault_text("command timeout");
  state.pose_valid(true);
  state.pose_estimate_kind(tt::POSE_ESTIMATE_DYNAMIC);
  state.velocity_estimate_base({0.25, -0.5, 0.0});
  const json j = json::parse(tt::msgjson::to_json(state).dump());
  EXPECT_EQ(j.at("header"), json::parse(R"({"stamp_ns":42,"seq":7,"writer_id":"tt-bridge"})"));
  EXPECT_EQ(j.at("length_measured"), json::parse("[0.51,0.52,0.53]"));
  EXPECT_EQ(j.at("force_measured"), json::parse("[10.5,-1.25,3.0]"));
  EXPECT_EQ(j.at("mode"), "fault");
  EXPECT_EQ(j.at("fault_flags"), 5);
  EXPECT_EQ(j.at("fault_text"), "command timeout");
  EXPECT_EQ(j.at("pose_valid"), true);
  EXPECT_EQ(j.at("clamped"), false);
  EXPECT_EQ(j.at("orientation_estimate_wxyz").size(), 4U);
  EXPECT_EQ(j.at("pose_estimate_kind"), "dynamic");
  EXPECT_EQ(j.at("velocity_estimate_base"), json::parse("[0.25,-0.5,0.0]"));
  EXPECT_EQ(j.at("angular_velocity_estimate_body").size(), 3U);
}

TEST(MsgJson, GoalWithWaypointsIsNestedObjectsInAnArray) {
  tt::Goal goal;
  goal.goal_id("pick-1");
  goal.kind(tt::GOAL_KIND_WAYPOINTS);
  tt::Waypoint a;
  a.position_base({0.1, 0.0, 0.5});
  a.segment_duration(1.5);
  a.dwell(0.25);
  goal.waypoints({a, tt::Waypoint{}});
  const json j = tt::msgjson::to_json(goal);
  EXPECT_EQ(j.at("kind"), "waypoints");
  ASSERT_EQ(j.at("waypoints").size(), 2U);
  EXPECT_EQ(j.at("waypoints")[0], json::parse(R"({"position_base":[0.1,0.0,0.5],"segment_duration":1.5,"dwell":0.25})"));
}

TEST(MsgJson, NonFiniteDoublesAreNullAndReadBackAsNan) {
  tt::Setpoint setpoint;
  setpoint.position_base({std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(), 0.4});
  const json j = json::parse(tt::msgjson::to_json(setpoint).dump());
  EXPECT_TRUE(j.at("position_base")[0].is_null());
  EXPECT_TRUE(j.at("position_base")[1].is_null());
  tt::Setpoint back;
  tt::msgjson::from_json(j, back);
  EXPECT_TRUE(std::isnan(back.position_base()[0]));
  EXPECT_EQ(back.position_base()[2], 0.4);
}

TEST(MsgJson, EnumValueFromANewerWriterIsWrittenAsItsNumber) {
  tt::RigState state;
  state.mode(static_cast<tt::RigMode>(9));
  EXPECT_EQ(tt::msgjson::to_json(state).at("mode"), 9);
  EXPECT_EQ(tt::msgjson::to_name(static_cast<tt::RigMode>(9)), "");
}

TEST(MsgJson, PartialGoalKeepsTheDefaultsOfWhatItLeavesOut) {
  tt::Goal goal;
  tt::msgjson::from_json(json::parse(R"({"goal_id":"g1","kind":"hold","header":{"seq":3}})"), goal);
  EXPECT_EQ(goal.goal_id(), "g1");
  EXPECT_EQ(goal.kind(), tt::GOAL_KIND_HOLD);
  EXPECT_EQ(goal.header().seq(), 3U);
  EXPECT_EQ(goal.duration(), 0.0);
  EXPECT_TRUE(goal.waypoints().empty());
}

std::string read_error(const std::string& text) {
  tt::Goal goal;
  try {
    tt::msgjson::from_json(json::parse(text), goal);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(MsgJson, ReadingRejectsBadInputNamingTheField) {
  EXPECT_EQ(read_error(R"({"goal_idd":"g"})"), "goal_idd: unknown field");
  EXPECT_EQ(read_error(R"({"header":{"sequence":1}})"), "header.sequence: unknown field");
  EXPECT_EQ(read_error(R"({"height":"high"})"), "height: expected a number, got string");
  EXPECT_EQ(read_error(R"({"number_of_periods":-1})"), "number_of_periods: expected a non-negative integer");
  EXPECT_EQ(read_error(R"({"number_of_periods":4294967296})"), "number_of_periods: integer out of range");
  EXPECT_EQ(read_error(R"({"number_of_periods":1.5})"), "number_of_periods: expected an integer, got number");
  EXPECT_EQ(read_error(R"({"radii":[0.1]})"), "radii: expected an array of 2, got an array of 1");
  EXPECT_EQ(read_error(R"({"waypoints":[{"dwell":true}]})"), "waypoints[0].dwell: expected a number, got boolean");
  EXPECT_EQ(read_error(R"({"kind":"circle"})"),
            "kind: 'circle' is not one of circle_eq31, line_eq32, move_to, waypoints, hold, cancel");
  EXPECT_EQ(read_error(R"([1,2])"), "message: expected an object, got array");
}

TEST(MsgJsonEcho, EveryTopicHasAnEchoAndNoOtherNameHas) {
  for (const std::string_view topic : tt::topics::kAll) {
    EXPECT_NE(tt::msgjson::echo_topic(topic), nullptr) << topic;
    EXPECT_NE(tt::msgjson::topic_echo_factory(topic), nullptr) << topic;
  }
  EXPECT_EQ(tt::msgjson::echo_topic("tt/rig/stat"), nullptr);
  EXPECT_EQ(tt::msgjson::echo_topic("shadow/tt/rig/state"), nullptr);  // a prefix goes in EchoOptions
  EXPECT_EQ(tt::msgjson::topic_echo_factory(""), nullptr);
}

}  // namespace
