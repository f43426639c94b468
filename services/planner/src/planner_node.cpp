#include "planner_node.hpp"

#include <cmath>

#include "tt/convert/goal.hpp"
#include "tt/convert/rig_description.hpp"
#include "tt/convert/vector.hpp"
#include "tt/msgs/topics.hpp"

namespace tt::planner {
namespace {

const char* mode_name(tt::RigMode mode) {
  switch (mode) {
    case tt::RIG_MODE_DISABLED: return "disabled";
    case tt::RIG_MODE_ENABLED: return "enabled";
    case tt::RIG_MODE_FAULT: return "in fault";
    case tt::RIG_MODE_ESTOP: return "e-stopped";
  }
  return "in an unknown mode";
}

std::int64_t seconds_to_ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

}  // namespace

PlannerNode::PlannerNode(dds::Node& node, PlannerOptions options)
    : node_(node),
      options_(std::move(options)),
      goals_(node.participant(), std::string(topics::kGoal)),
      descriptions_(node.participant(), std::string(topics::kRigDescription)),
      states_(node.participant(), std::string(topics::kRigState)),
      statuses_(node.participant(), std::string(topics::kGoalStatus)),
      setpoints_(node.participant(), std::string(topics::kSetpoint)),
      runner_(options_.runner) {
  node_.loop().on_data(descriptions_, [this] { on_descriptions(); });
  node_.loop().on_data(states_, [this] { on_states(); });
  node_.loop().on_data(goals_, [this] { on_goals(); });
  if (node_.clock().base() == dds::TimeBase::wall)
    node_.loop().every(std::chrono::nanoseconds(options_.runner.control_period_ns), [this] { on_tick(); });
  node_.loop().every(std::chrono::milliseconds(20), [this] { on_watchdog(); });
  node_.log().info("planning at {:.0f} Hz in {} time; tracking bound {} m, rig timeout {} s",
                   1e9 / static_cast<double>(options_.runner.control_period_ns),
                   dds::to_string(node_.clock().base()), options_.runner.tracking_bound, options_.rig_timeout);
}

std::int64_t PlannerNode::now_ns() const {
  // Sim time belongs to the rig: the planner's "now" is the stamp of the rig's latest state.
  return node_.clock().base() == dds::TimeBase::wall ? node_.clock().now_ns()
                                                      : (last_state_ ? last_state_->header().stamp_ns() : 0);
}

void PlannerNode::on_descriptions() {
  descriptions_.take_all([this](const tt::RigDescription& d, const auto&) {
    try {
      mechanism_ = convert::mechanism_from(d);
      node_.log().info("rig description from {}: backend {}, d = {} m, D = {} m, k = {} N/m",
                       d.header().writer_id(), d.backend() == tt::BACKEND_TWIN ? "twin" : "hardware",
                       mechanism_->d, mechanism_->D, mechanism_->k);
    } catch (const std::exception& e) {
      mechanism_.reset();
      node_.report_error(std::string("refusing the rig description: ") + e.what());
    }
  });
}

std::optional<std::string> PlannerNode::why_not_ready() const {
  if (!mechanism_) return "no rig description received yet (is the rig running?)";
  if (!last_state_) return "no rig state received yet (is the rig running?)";
  const double silent = static_cast<double>(dds::steady_now_ns() - last_state_steady_ns_) * 1e-9;
  if (silent > options_.rig_timeout) return "the rig has been silent for " + std::to_string(silent) + " s";
  if (last_state_->mode() != tt::RIG_MODE_ENABLED)
    return std::string("the rig is ") + mode_name(last_state_->mode()) +
           (last_state_->fault_text().empty() ? "" : " (" + last_state_->fault_text() + ")") +
           "; enable it first (ttctl rig enable, after ttctl rig reset for a fault)";
  if (!last_state_->pose_valid()) return "the rig has no valid pose estimate";
  return std::nullopt;
}

void PlannerNode::on_goals() {
  goals_.take_all([this](const tt::Goal& goal, const auto&) {
    if (goal.kind() == tt::GOAL_KIND_CANCEL) {
      if (const auto u = runner_.cancel(goal.goal_id(), now_ns())) {
        node_.log().info("goal '{}': cancel requested, braking to rest", goal.goal_id());
        publish(*u);
      } else {
        node_.log().warn("cancel of goal '{}' ignored: it is not executing", goal.goal_id());
      }
      return;
    }
    const planning::GoalRequest request = convert::goal_request_from(goal);
    const std::optional<std::string> not_ready = why_not_ready();
    planning::GoalUpdate update;
    if (not_ready && !runner_.busy()) {
      update = runner_.reject(request, *not_ready);
    } else {
      Vec3 r_now = convert::to_eigen(last_state_ ? last_state_->position_estimate_base()
                                                  : std::array<double, 3>{NAN, NAN, NAN});
      if (const std::optional<Vec3> rest = runner_.rest_position();
          rest && (*rest - r_now).norm() <= options_.runner.tracking_bound)
        r_now = *rest;
      update = runner_.submit(*mechanism_, request, r_now, now_ns());
    }
    if (update.state == planning::GoalState::rejected) {
      node_.log().warn("goal '{}' rejected: {}{}", update.id, update.reason,
                       update.first_failing_time >= 0 ? " (at t = " + std::to_string(update.first_failing_time) + " s)" : "");
      publish(update);
      return;
    }
    planning::GoalUpdate accepted = update;
    accepted.state = planning::GoalState::accepted;
    publish(accepted);
    publish(update);
    node_.log().info("goal '{}' accepted: {:.3f} s of setpoints from stamp {}", update.id, update.duration,
                     update.start_stamp_ns);
    if (node_.clock().base() == dds::TimeBase::sim) publish_setpoint(update.start_stamp_ns);
  });
}

void PlannerNode::on_states() {
  states_.take_all([this](const tt::RigState& s, const auto&) {
    last_state_ = s;
    last_state_steady_ns_ = dds::steady_now_ns();
    node_.clock().set_sim_ns(s.header().stamp_ns());
    if (s.mode() != tt::RIG_MODE_ENABLED) runner_.forget_rest();
    if (!runner_.busy()) return;
    if (s.mode() != tt::RIG_MODE_ENABLED) {
      const auto u = runner_.abort(std::string("the rig is ") + mode_name(s.mode()) +
                                   (s.fault_text().empty() ? "" : ": " + s.fault_text()));
      if (u) publish(*u);
      awaiting_rig_ = false;
      return;
    }
    if (s.pose_valid()) {
      if (const auto u = runner_.observe(s.header().stamp_ns(), convert::to_eigen(s.position_estimate_base()))) {
        publish(*u);
        awaiting_rig_ = false;
        return;
      }
    }
    // Sim time: lockstep. The rig's state at the stamp of our last setpoint releases the next one.
    if (node_.clock().base() == dds::TimeBase::sim && awaiting_rig_ &&
        s.header().stamp_ns() >= last_setpoint_stamp_ns_)
      publish_setpoint(last_setpoint_stamp_ns_ + options_.runner.control_period_ns);
  });
}

void PlannerNode::publish_setpoint(std::int64_t stamp_ns) {
  const std::optional<planning::SetpointOut> out = runner_.setpoint_at(stamp_ns);
  if (out) {
    tt::Setpoint sample = convert::setpoint_from(*out);
    setpoints_.write(sample);
    last_setpoint_stamp_ns_ = stamp_ns;
    outstanding_ = sample;
    outstanding_since_steady_ns_ = outstanding_sent_steady_ns_ = dds::steady_now_ns();
  }
  awaiting_rig_ = out.has_value() && runner_.busy();
  if (const auto finished = runner_.take_finished()) {
    node_.log().info("goal '{}' {}", finished->id, planning::to_string(finished->state));
    publish(*finished);
    awaiting_rig_ = false;
  }
}

void PlannerNode::on_tick() {
  if (runner_.busy()) publish_setpoint(node_.clock().now_ns());
}

void PlannerNode::on_watchdog() {
  if (!runner_.busy()) return;
  const std::int64_t steady = dds::steady_now_ns();
  // Sim time moves only when the loop turns: a setpoint nobody answered (tt-ik still starting, or gone) is sent
  // again, and a loop that stays stalled aborts the goal rather than waiting forever.
  if (node_.clock().base() == dds::TimeBase::sim && awaiting_rig_ && outstanding_) {
    const double stalled = static_cast<double>(steady - outstanding_since_steady_ns_) * 1e-9;
    if (stalled > options_.stall_timeout) {
      char reason[160];
      std::snprintf(reason, sizeof reason, "the loop stalled: no rig state for the setpoint at stamp %lld within %.1f s (is tt-ik running?)",
                    static_cast<long long>(outstanding_->header().stamp_ns()), options_.stall_timeout);
      if (const auto u = runner_.abort(reason)) publish(*u);
      awaiting_rig_ = false;
      return;
    }
    if (steady - outstanding_sent_steady_ns_ >= seconds_to_ns(options_.resend_period)) {
      setpoints_.write(*outstanding_);
      outstanding_sent_steady_ns_ = steady;
    }
  }
  const double silent = static_cast<double>(steady - last_state_steady_ns_) * 1e-9;
  if (silent > options_.rig_timeout) {
    char reason[128];
    std::snprintf(reason, sizeof reason, "the rig has been silent for %.3f s (deadline %.3f s)", silent,
                  options_.rig_timeout);
    if (const auto u = runner_.abort(reason)) publish(*u);
    awaiting_rig_ = false;
    return;
  }
  if (steady - last_progress_steady_ns_ >= seconds_to_ns(options_.progress_period)) {
    last_progress_steady_ns_ = steady;
    if (const auto u = runner_.progress()) publish(*u);
  }
}

void PlannerNode::publish(const planning::GoalUpdate& update) {
  tt::GoalStatus status = convert::goal_status_from(update);
  status.header().stamp_ns(now_ns());
  statuses_.write(status);
  if (update.state == planning::GoalState::aborted) node_.log().error("goal '{}' aborted: {}", update.id, update.reason);
}

}  // namespace tt::planner
