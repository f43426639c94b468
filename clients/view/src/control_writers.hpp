#pragma once
// --allow-control: what a client may publish, written as ttctl writes it (clients/ttctl/rig.cpp, goal.cpp):
// a RigControl on tt/rig/control, a Goal on tt/plan/goal, from tt::msgjson's JSON, stamped with the wall clock
// (header.seq and writer_id by the writer). In the node's participant, not the raw readers' one: a typed
// writer beside a raw reader of its type would clash in one participant (tt/record/raw.hpp).

#include <optional>
#include <set>
#include <string>

#include "tt/dds/endpoint.hpp"
#include "tt/dds/participant.hpp"
#include "tt/msgs/GoalPubSubTypes.h"
#include "tt/msgs/RigControlPubSubTypes.h"
#include "tt/view/protocol.hpp"

namespace tt::view {

class ControlWriters {
 public:
  /// Writers of tt/rig/control and tt/plan/goal: the rig's, never a shadow twin's (--topic-prefix only adds
  /// what is read). Throws DdsError.
  explicit ControlWriters(tt::dds::Participant& participant);

  /// The topics a client may publish on (SessionOptions::publishable_topics).
  [[nodiscard]] std::set<std::string, std::less<>> topics() const;
  /// Decodes and writes one request; the reason it was refused (bad JSON, a field msgjson refuses, a goal
  /// without goal_id, a write DDS refused), or nullopt when it was written.
  [[nodiscard]] std::optional<std::string> publish(const ClientPublish& request);

 private:
  tt::dds::Writer<tt::RigControlPubSubType> rig_control_;
  tt::dds::Writer<tt::GoalPubSubType> goals_;
};

}  // namespace tt::view
