#pragma once
// What tt-record and tt-replay know about each tt/ topic: its type's name, IDL file and DDS type support.

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <fastdds/dds/topic/TopicDataType.hpp>

#include "tt/mcap/mcap.hpp"

namespace tt::dds {
class Participant;
}

namespace tt::record {

struct TopicType {
  std::string_view topic;      ///< "tt/rig/state"
  std::string_view type_name;  ///< "tt::RigState": the DDS type name and the MCAP schema name
  std::string_view idl_file;   ///< "RigState.idl"
  /// The generated TopicDataType (tt::RigStatePubSubType).
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> (*make_type)();
};

/// Every tt/ topic, in the order of tt::topics::kAll (RigDescription first).
[[nodiscard]] std::span<const TopicType> topic_types();
/// The entry of `topic`, or nullptr.
[[nodiscard]] const TopicType* find_topic(std::string_view topic);
/// The entry whose type is `type_name`, or nullptr.
[[nodiscard]] const TopicType* find_type(std::string_view type_name);

/// "a,b,c" -> {"a","b","c"} (empty items dropped).
[[nodiscard]] std::vector<std::string> split_list(std::string_view list);
/// The entries named in `filter` (all when it is empty), in the order of topic_types(). Throws
/// std::invalid_argument naming an unknown topic and listing the known ones.
[[nodiscard]] std::vector<const TopicType*> select_topics(const std::vector<std::string>& filter);

/// The QoS of the data_writer profile named after the topic, as MCAP channel metadata: reliability,
/// durability, history, history_depth, deadline_ns, lifespan_ns, liveliness, liveliness_lease_ns, ownership,
/// and "qos_profile". Keys are stable; values are lowercase words or integer nanoseconds ("infinite").
[[nodiscard]] mcap::Metadata qos_metadata(tt::dds::Participant& participant, const std::string& qos_profile);
/// Whether the metadata says transient-local (or stronger) durability: tt-replay re-delivers such topics'
/// latest samples at any start offset.
[[nodiscard]] bool is_transient_local(const mcap::Metadata& metadata);

/// header.stamp_ns of a tt sample from its serialized CDR (every tt type starts with a MessageHeader, whose
/// first member is the int64 stamp); nullopt when the bytes are too short or the encapsulation is not CDR.
[[nodiscard]] std::optional<std::int64_t> cdr_stamp_ns(mcap::ByteView cdr);

}  // namespace tt::record
