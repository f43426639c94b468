#include "ik_node.hpp"

#include <exception>

#include "tt/convert/goal.hpp"
#include "tt/convert/feedforward_model.hpp"
#include "tt/convert/vector.hpp"
#include "tt/msgs/topics.hpp"

namespace tt::ik {
namespace {

tt::IkReason to_msg(IkReason reason) {
  using R = IkReason;
  switch (reason) {
    case R::ok: return tt::IK_REASON_OK;
    case R::not_finite: return tt::IK_REASON_NOT_FINITE;
    case R::out_of_stroke: return tt::IK_REASON_OUT_OF_STROKE;
    case R::speed_limit: return tt::IK_REASON_SPEED_LIMIT;
    case R::no_equilibrium: return tt::IK_REASON_NO_EQUILIBRIUM;
    case R::unstable: return tt::IK_REASON_UNSTABLE;
    case R::actuator_pulls: return tt::IK_REASON_ACTUATOR_PULLS;
    case R::force_limit: return tt::IK_REASON_FORCE_LIMIT;
    case R::cable_slack: return tt::IK_REASON_CABLE_SLACK;
    case R::near_singularity: return tt::IK_REASON_NEAR_SINGULARITY;
    case R::internal: return tt::IK_REASON_INTERNAL;
  }
  return tt::IK_REASON_INTERNAL;
}

const char* actuator_name(tt::ActuatorModel model) {
  switch (model) {
    case tt::ACTUATOR_MODEL_RIGID: return "rigid";
    case tt::ACTUATOR_MODEL_SERVO: return "servo";
    case tt::ACTUATOR_MODEL_HYDRAULIC: return "hydraulic";
  }
  return "unknown";
}

}  // namespace

bool LogLimiter::allow(std::int64_t steady_ns, std::uint64_t& suppressed) {
  if (logged_once_ && steady_ns - last_ns_ < period_ns_) {
    ++held_;
    return false;
  }
  suppressed = held_;
  held_ = 0;
  last_ns_ = steady_ns;
  logged_once_ = true;
  return true;
}

IkNode::IkNode(dds::Node& node, IkOptions options)
    : node_(node),
      options_(std::move(options)),
      descriptions_(node.participant(), std::string(topics::kRigDescription)),
      setpoints_(node.participant(), std::string(topics::kSetpoint)),
      commands_(node.participant(), std::string(topics::kActuatorCommand)),
      statuses_(node.participant(), std::string(topics::kIkStatus)) {
  // Descriptions first: a description and a setpoint that arrive together are answered with the description.
  node_.loop().on_data(descriptions_, [this] { on_descriptions(); });
  node_.loop().on_data(setpoints_, [this] { on_setpoints(); });
  node_.set_mode(tt::PROCESS_MODE_STARTING, kWaitingText);
  node_.log().info("{} feed-forward in {} time; extra payload {} kg; restart after a {} s gap; waiting for the rig "
                   "description",
                   to_string(options_.core.mode), dds::to_string(node_.clock().base()),
                   options_.payload_mass, options_.core.max_gap);
}

void IkNode::on_descriptions() {
  descriptions_.take_all([this](const tt::RigDescription& received, const auto&) {
    tt::RigDescription d = received;
    d.header(tt::MessageHeader{});
    // Transient local re-delivers it (a restarted rig, a second reader): the same rig keeps the goal going.
    if (description_ && *description_ == d && ik_) return;
    try {
      SetpointIk ik{convert::feedforward_model_from(d, options_.payload_mass), options_.core};
      ik_.emplace(std::move(ik));
      description_ = d;
      node_.set_mode(tt::PROCESS_MODE_RUNNING, "");
      node_.log().info("rig description from {}: {} {} actuators, payload {} kg, gravity {}; serving setpoints",
                       received.header().writer_id(), d.backend() == tt::BACKEND_TWIN ? "twin" : "hardware",
                       actuator_name(d.actuator_model()), ik_->model().payload_mass, ik_->model().gravity ? "on" : "off");
    } catch (const std::exception& e) {
      ik_.reset();
      description_.reset();
      no_description_text_ = std::string("the rig description was refused: ") + e.what();
      // Not ready again (STARTING, not DEGRADED): without a valid description no setpoint can be served.
      node_.log().error("{}", no_description_text_);
      node_.set_mode(tt::PROCESS_MODE_STARTING, no_description_text_ + "; waiting for a valid one");
    }
  });
}

void IkNode::on_setpoints() {
  setpoints_.take_all([this](const tt::Setpoint& setpoint, const auto&) { answer(setpoint); });
}

void IkNode::answer(const tt::Setpoint& setpoint) {
  const std::int64_t stamp = setpoint.header().stamp_ns();
  node_.clock().set_sim_ns(stamp);  // sim time: ours is the planner's; ignored in wall time
  std::uint64_t suppressed = 0;
  if (!ik_) {
    ++rejected_;
    publish_status(setpoint, false, tt::IK_REASON_NO_DESCRIPTION, no_description_text_);
    if (no_description_log_.allow(dds::steady_now_ns(), suppressed))
      node_.log().warn("setpoint {} refused: {} ({} more since the last message)", setpoint.header().seq(),
                       no_description_text_, suppressed);
    return;
  }
  const SetpointAnswer a = ik_->on_setpoint({.goal_id = setpoint.goal_id(),
                                                          .stamp_ns = stamp,
                                                          .centroid = convert::centroid_from(setpoint),
                                                          .payload_mass = setpoint.payload_mass()});
  if (a.command) {
    ++accepted_;
    tt::ActuatorCommand c;
    c.header().stamp_ns(stamp);  // the instant the command is for: its setpoint's
    c.length_commanded(convert::to_array(a.command->length_commanded));
    c.length_rate_commanded(convert::to_array(a.command->length_rate_commanded));
    c.force_feedforward(convert::to_array(a.command->force_feedforward));
    c.setpoint_seq(setpoint.header().seq());
    c.setpoint_stamp_ns(stamp);
    commands_.write(c);
    if (a.restarted) node_.log().info("goal '{}': {}", setpoint.goal_id(), a.reason_text);
  } else {
    ++rejected_;
    if (rejection_log_.allow(dds::steady_now_ns(), suppressed))
      node_.log().warn("setpoint {} of goal '{}' rejected ({}): {} ({} rejections since the last message; {} "
                       "accepted, {} rejected in all)",
                       setpoint.header().seq(), setpoint.goal_id(), to_string(a.reason), a.reason_text,
                       suppressed, accepted_, rejected_);
  }
  if (a.report) publish_status(setpoint, a.accepted(), to_msg(a.reason), a.reason_text);
}

void IkNode::publish_status(const tt::Setpoint& setpoint, bool accepted, tt::IkReason reason, const std::string& text) {
  tt::IkStatus s;
  s.header().stamp_ns(setpoint.header().stamp_ns());
  s.setpoint_seq(setpoint.header().seq());
  s.setpoint_stamp_ns(setpoint.header().stamp_ns());
  s.accepted(accepted);
  s.reason(reason);
  s.reason_text(text);
  statuses_.write(s);
}

}  // namespace tt::ik
