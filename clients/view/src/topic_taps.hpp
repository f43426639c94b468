#pragma once
// The DDS side of tt-view: a raw reader of every served topic on the node's wait loop, each sample handed to
// the gateway as the bytes that came off the wire (tt::record's raw readers and topic table). The readers have
// a participant of their own: the node's registers typed types (its Health writer, the control writers), and
// a raw reader cannot share a participant with a typed endpoint of its type (tt/record/raw.hpp).

#include <memory>
#include <string>
#include <vector>

#include "gateway.hpp"
#include "tt/dds/node.hpp"
#include "tt/msgjson/echo.hpp"
#include "tt/record/raw.hpp"
#include "tt/record/topics.hpp"
#include "tt/view/protocol.hpp"

namespace tt::view {

/// One served DDS topic: its type and the name it has on the bus (with any shadow prefix).
struct TappedTopic {
  const tt::record::TopicType* type;
  std::string name;
};

/// Every tt/ topic, then, with a non-empty `prefix`, every PREFIX/tt/ topic.
[[nodiscard]] std::vector<TappedTopic> tapped_topics(const std::string& prefix);
/// The gateway's sources for `topics`, in the same order: name, type name, self-contained IDL, and whether the
/// topic's QoS profile in `participant`'s XML is transient-local.
[[nodiscard]] std::vector<Source> sources_of(tt::dds::Participant& participant, const std::vector<TappedTopic>& topics);

class TopicTaps {
 public:
  /// Creates the participant and the readers (QoS of the unprefixed topic's profile), and attaches them to the
  /// node's loop. Throws DdsError.
  TopicTaps(tt::dds::Node& node, const tt::dds::DdsOptions& dds, const std::vector<TappedTopic>& topics,
            Gateway& gateway);

 private:
  struct Tap {
    std::unique_ptr<tt::record::RawReader> reader;
    tt::msgjson::CdrToJson to_json;
    bool decode_failure_logged{false};
  };
  void drain(std::size_t source);

  tt::dds::Participant participant_;
  Gateway& gateway_;
  spdlog::logger& log_;
  std::vector<Tap> taps_;
};

}  // namespace tt::view
