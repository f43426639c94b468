#include "tt/record/topics.hpp"

#include <array>
#include <cstring>
#include <stdexcept>

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>

#include "tt/dds/participant.hpp"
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

namespace tt::record {

namespace fdds = eprosima::fastdds::dds;

namespace {
template <class PubSubType> std::unique_ptr<fdds::TopicDataType> make() { return std::make_unique<PubSubType>(); }

// Same order as tt::topics::kAll (checked below).
const std::array<TopicType, 11> kTopicTypes{{
    {topics::kRigDescription, "tt::RigDescription", "RigDescription.idl", &make<tt::RigDescriptionPubSubType>},
    {topics::kGoal, "tt::Goal", "Goal.idl", &make<tt::GoalPubSubType>},
    {topics::kGoalStatus, "tt::GoalStatus", "GoalStatus.idl", &make<tt::GoalStatusPubSubType>},
    {topics::kSetpoint, "tt::Setpoint", "Setpoint.idl", &make<tt::SetpointPubSubType>},
    {topics::kActuatorCommand, "tt::ActuatorCommand", "ActuatorCommand.idl", &make<tt::ActuatorCommandPubSubType>},
    {topics::kIkStatus, "tt::IkStatus", "IkStatus.idl", &make<tt::IkStatusPubSubType>},
    {topics::kRigState, "tt::RigState", "RigState.idl", &make<tt::RigStatePubSubType>},
    {topics::kRigControl, "tt::RigControl", "RigControl.idl", &make<tt::RigControlPubSubType>},
    {topics::kTwinTruth, "tt::TwinTruth", "TwinTruth.idl", &make<tt::TwinTruthPubSubType>},
    {topics::kHealth, "tt::Health", "Health.idl", &make<tt::HealthPubSubType>},
    {topics::kAlarm, "tt::Alarm", "Alarm.idl", &make<tt::AlarmPubSubType>},
}};
static_assert(std::size(topics::kAll) == kTopicTypes.size(), "a topic of tt::topics::kAll has no entry here");

std::string duration_ns(const eprosima::fastrtps::Duration_t& d) {
  if (d == eprosima::fastrtps::c_TimeInfinite) return "infinite";
  return std::to_string(static_cast<std::int64_t>(d.seconds) * 1'000'000'000 + static_cast<std::int64_t>(d.nanosec));
}
}  // namespace

std::span<const TopicType> topic_types() { return kTopicTypes; }

const TopicType* find_topic(std::string_view topic) {
  for (const TopicType& t : kTopicTypes) {
    if (t.topic == topic) return &t;
  }
  return nullptr;
}

const TopicType* find_type(std::string_view type_name) {
  for (const TopicType& t : kTopicTypes) {
    if (t.type_name == type_name) return &t;
  }
  return nullptr;
}

std::vector<std::string> split_list(std::string_view list) {
  std::vector<std::string> out;
  while (!list.empty()) {
    std::size_t comma = list.find(',');
    std::string_view item = list.substr(0, comma);
    if (!item.empty()) out.emplace_back(item);
    if (comma == std::string_view::npos) break;
    list.remove_prefix(comma + 1);
  }
  return out;
}

std::vector<const TopicType*> select_topics(const std::vector<std::string>& filter) {
  for (const std::string& name : filter) {
    if (find_topic(name) == nullptr) {
      std::string known;
      for (const TopicType& t : kTopicTypes) known += (known.empty() ? "" : ", ") + std::string{t.topic};
      throw std::invalid_argument("unknown topic '" + name + "' (known: " + known + ")");
    }
  }
  std::vector<const TopicType*> out;
  for (const TopicType& t : kTopicTypes) {
    bool wanted = filter.empty();
    for (const std::string& name : filter) wanted = wanted || name == t.topic;
    if (wanted) out.push_back(&t);
  }
  return out;
}

mcap::Metadata qos_metadata(tt::dds::Participant& participant, const std::string& qos_profile) {
  const fdds::DataWriterQos qos = participant.writer_qos(qos_profile);
  mcap::Metadata m;
  m["qos_profile"] = qos_profile;
  m["reliability"] = qos.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS ? "reliable" : "best_effort";
  switch (qos.durability().kind) {
    case fdds::VOLATILE_DURABILITY_QOS: m["durability"] = "volatile"; break;
    case fdds::TRANSIENT_LOCAL_DURABILITY_QOS: m["durability"] = "transient_local"; break;
    case fdds::TRANSIENT_DURABILITY_QOS: m["durability"] = "transient"; break;
    case fdds::PERSISTENT_DURABILITY_QOS: m["durability"] = "persistent"; break;
  }
  m["history"] = qos.history().kind == fdds::KEEP_LAST_HISTORY_QOS ? "keep_last" : "keep_all";
  m["history_depth"] = std::to_string(qos.history().depth);
  m["deadline_ns"] = duration_ns(qos.deadline().period);
  m["lifespan_ns"] = duration_ns(qos.lifespan().duration);
  switch (qos.liveliness().kind) {
    case fdds::AUTOMATIC_LIVELINESS_QOS: m["liveliness"] = "automatic"; break;
    case fdds::MANUAL_BY_PARTICIPANT_LIVELINESS_QOS: m["liveliness"] = "manual_by_participant"; break;
    case fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS: m["liveliness"] = "manual_by_topic"; break;
  }
  m["liveliness_lease_ns"] = duration_ns(qos.liveliness().lease_duration);
  m["ownership"] = qos.ownership().kind == fdds::EXCLUSIVE_OWNERSHIP_QOS ? "exclusive" : "shared";
  return m;
}

bool is_transient_local(const mcap::Metadata& metadata) {
  auto it = metadata.find("durability");
  return it != metadata.end() && it->second != "volatile";
}

std::optional<std::int64_t> cdr_stamp_ns(mcap::ByteView cdr) {
  // Encapsulation: {0x00, 0x00} CDR big endian, {0x00, 0x01} CDR little endian (plain CDR, the only kind our
  // final-extensibility types use); then the stamp at data offset 0, already 8-aligned.
  if (cdr.size() < 4 + 8 || cdr[0] != 0x00 || cdr[1] > 0x01) return std::nullopt;
  const bool little = cdr[1] == 0x01;
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) {
    const std::uint64_t byte = cdr[static_cast<std::size_t>(4 + i)];
    v |= byte << (little ? 8 * i : 8 * (7 - i));
  }
  return static_cast<std::int64_t>(v);
}

}  // namespace tt::record
