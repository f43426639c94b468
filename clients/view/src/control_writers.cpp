#include "control_writers.hpp"

#include <stdexcept>

#include <nlohmann/json.hpp>

#include "tt/dds/clock.hpp"
#include "tt/msgjson/msgjson.hpp"
#include "tt/msgs/topics.hpp"

namespace tt::view {

namespace {
/// Fills `message` from the JSON text; the refusal for the client otherwise.
template <class Message> std::optional<std::string> decode(const ClientPublish& request, Message& message) {
  try {
    tt::msgjson::from_json(nlohmann::json::parse(request.payload), message);
  } catch (const nlohmann::json::parse_error& e) {
    return request.topic + ": bad JSON: " + e.what();
  } catch (const std::invalid_argument& e) {
    return request.topic + ": " + e.what();
  }
  message.header().stamp_ns(tt::dds::wall_now_ns());
  return std::nullopt;
}
}  // namespace

ControlWriters::ControlWriters(tt::dds::Participant& participant)
    : rig_control_{participant, std::string{tt::topics::kRigControl}},
      goals_{participant, std::string{tt::topics::kGoal}} {}

std::set<std::string, std::less<>> ControlWriters::topics() const {
  return {rig_control_.topic_name(), goals_.topic_name()};
}

std::optional<std::string> ControlWriters::publish(const ClientPublish& request) {
  if (request.topic == rig_control_.topic_name()) {
    tt::RigControl control;
    control.reason("tt-view");
    if (auto refused = decode(request, control)) return refused;
    return rig_control_.write(control) ? std::nullopt : std::optional<std::string>{"the RigControl could not be written"};
  }
  if (request.topic == goals_.topic_name()) {
    tt::Goal goal;
    if (auto refused = decode(request, goal)) return refused;
    if (goal.goal_id().empty()) return request.topic + ": a goal needs a goal_id";
    return goals_.write(goal) ? std::nullopt : std::optional<std::string>{"the Goal could not be written"};
  }
  return "tt-view does not publish on " + request.topic;
}

}  // namespace tt::view
