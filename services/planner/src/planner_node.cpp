#include "planner_node.hpp"

#include <cmath>
#include <cstdio>

#include <fastdds/dds/core/status/StatusMask.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "tt/convert/goal.hpp"
#include "tt/convert/rig_description.hpp"
#include "tt/convert/vector.hpp"
#include "tt/core/time.hpp"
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

// The wording of a refusal for a loop still coming up (clients decide on GoalReason, not on this text).
constexpr const char* kNoIk = "no IK service ready: ";
constexpr const char* kNoRig = "no rig ";

}  // namespace

std::optional<IkNotReady> why_ik_not_ready(const std::map<eprosima::fastdds::dds::InstanceHandle_t, IkPeer>& peers,
                                            const std::string& ik_process_name, std::int64_t steady_now_ns,
                                            double timeout_s) {
  const IkPeer* newest_alive = nullptr;  // the instance that decides
  const IkPeer* latest = nullptr;        // when all are gone: the one heard from last, to say how it ended
  for (const auto& [handle, peer] : peers) {
    if (!peer.stopped && !peer.liveliness_lost &&
        (newest_alive == nullptr || peer.first_seen_steady_ns > newest_alive->first_seen_steady_ns))
      newest_alive = &peer;
    if (latest == nullptr || peer.last_seen_steady_ns > latest->last_seen_steady_ns) latest = &peer;
  }
  if (newest_alive != nullptr) {
    const double silent = static_cast<double>(steady_now_ns - newest_alive->last_seen_steady_ns) * 1e-9;
    if (newest_alive->mode == tt::PROCESS_MODE_RUNNING && silent <= timeout_s) return std::nullopt;
    latest = newest_alive;
  }
  using R = IkReadiness;
  const std::string& who = ik_process_name;
  if (latest == nullptr)
    return IkNotReady{R::never_heard, "no tt/health received yet from " + who + " (is it running on this domain?)"};
  const IkPeer& p = *latest;
  const std::string detail = p.last_error.empty() ? "" : " (" + p.last_error + ")";
  if (p.stopped) return IkNotReady{R::stopped, who + " stopped"};
  if (p.liveliness_lost) return IkNotReady{R::gone, who + " is gone (its liveliness on tt/health was lost)"};
  const double silent = static_cast<double>(steady_now_ns - p.last_seen_steady_ns) * 1e-9;
  if (silent > timeout_s) {
    char text[96];
    std::snprintf(text, sizeof text, " has been silent on tt/health for %.1f s", silent);
    return IkNotReady{R::silent, who + text};
  }
  switch (p.mode) {
    case tt::PROCESS_MODE_STARTING: return IkNotReady{R::starting, who + " is starting" + detail};
    case tt::PROCESS_MODE_DEGRADED: return IkNotReady{R::degraded, who + " is degraded" + detail};
    case tt::PROCESS_MODE_STOPPING: return IkNotReady{R::stopping, who + " is stopping"};
    case tt::PROCESS_MODE_FAILED: return IkNotReady{R::failed, who + " has failed" + detail};
    case tt::PROCESS_MODE_RUNNING: break;
  }
  return IkNotReady{R::not_running, who + " is not running"};
}

PlannerNode::PlannerNode(dds::Node& node, PlannerOptions options)
    : node_(node),
      options_(std::move(options)),
      goals_(node.participant(), std::string(topics::kGoal)),
      descriptions_(node.participant(), std::string(topics::kRigDescription)),
      states_(node.participant(), std::string(topics::kRigState)),
      health_(node.participant(), std::string(topics::kHealth)),
      statuses_(node.participant(), std::string(topics::kGoalStatus)),
      setpoints_(node.participant(), std::string(topics::kSetpoint)),
      runner_(options_.runner) {
  node_.loop().on_data(descriptions_, [this] { on_descriptions(); });
  node_.loop().on_data(states_, [this] { on_states(); });
  node_.loop().on_data(health_, [this] { on_health(); });
  node_.loop().on_status(health_, eprosima::fastdds::dds::StatusMask::liveliness_changed(),
                         [this](eprosima::fastdds::dds::StatusMask) { on_health_liveliness(); });
  // After the readers above: a goal that arrives with the Health or state that makes the loop ready is judged on it.
  node_.loop().on_data(goals_, [this] { on_goals(); });
  if (node_.clock().base() == dds::TimeBase::wall)
    node_.loop().every(std::chrono::nanoseconds(options_.runner.control_period_ns), [this] { on_tick(); });
  node_.loop().every(std::chrono::milliseconds(20), [this] { on_watchdog(); });
  node_.log().info("planning at {:.0f} Hz in {} time; tracking bound {} m, rig timeout {} s; {}",
                   1e9 / static_cast<double>(options_.runner.control_period_ns),
                   dds::to_string(node_.clock().base()), options_.runner.tracking_bound, options_.rig_timeout,
                   options_.require_ik ? "goals wait for " + options_.ik_process_name + " to report RUNNING"
                                       : std::string("no IK service required (--require-ik no)"));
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

std::optional<NotReady> PlannerNode::why_not_ready() const {
  using R = planning::GoalReason;
  const std::string no_rig{kNoRig};
  if (!mechanism_) return NotReady{R::no_rig, no_rig + "description received yet (is the rig running?)"};
  if (!last_state_) return NotReady{R::no_rig, no_rig + "state received yet (is the rig running?)"};
  const double silent = static_cast<double>(dds::steady_now_ns() - last_state_steady_ns_) * 1e-9;
  if (silent > options_.rig_timeout)
    return NotReady{R::rig_not_ready, "the rig has been silent for " + std::to_string(silent) + " s"};
  if (last_state_->mode() == tt::RIG_MODE_DISABLED)
    return NotReady{R::rig_disabled, "the rig is disabled; enable it first (ttctl rig enable)"};
  if (last_state_->mode() != tt::RIG_MODE_ENABLED)
    return NotReady{R::rig_not_ready,
                    std::string("the rig is ") + mode_name(last_state_->mode()) +
                        (last_state_->fault_text().empty() ? "" : " (" + last_state_->fault_text() + ")") +
                        "; enable it first (ttctl rig enable, after ttctl rig reset for a fault)"};
  if (!last_state_->pose_valid()) return NotReady{R::rig_not_ready, "the rig has no valid pose estimate"};
  if (options_.require_ik) {
    if (auto ik = why_ik_not_ready(ik_peers_, options_.ik_process_name, dds::steady_now_ns(), options_.ik_health_timeout))
      return NotReady{R::no_ik, kNoIk + ik->text};
  }
  // After a goal that ended at rest, with nothing since, what moves is that goal's residual sway (a goal
  // starts there, rest_position): only a rig something else has moved (a fault, a reset, another client) must
  // be seen at rest first. In sim time the twin's clock stands still between goals, so such a residual would
  // never decay.
  if (!runner_.rest_position()) {
    // A quasi-static estimate has velocity 0 by construction: after a (re)start of the rig's estimator (a gap
    // in its samples, a divergence) the platform may still swing while it reads as still.
    if (last_state_->pose_estimate_kind() != tt::POSE_ESTIMATE_DYNAMIC)
      return NotReady{R::rig_moving, "the rig's velocity is not estimated yet (quasi-static pose estimate, the "
                                     "estimator is starting): rest cannot be told"};
    if (auto moving = why_moving(convert::to_eigen(last_state_->velocity_estimate_base()),
                                 convert::to_eigen(last_state_->angular_velocity_estimate_body()), options_.rest))
      return NotReady{R::rig_moving, *moving};
  }
  return std::nullopt;
}

std::optional<IkNotReady> why_ik_lost(const std::map<eprosima::fastdds::dds::InstanceHandle_t, IkPeer>& peers,
                                       const std::string& ik_process_name, std::int64_t steady_now_ns,
                                       double timeout_s) {
  std::map<eprosima::fastdds::dds::InstanceHandle_t, IkPeer> gone;
  for (const auto& [handle, peer] : peers) {
    const double silent = static_cast<double>(steady_now_ns - peer.last_seen_steady_ns) * 1e-9;
    if (!peer.stopped && !peer.liveliness_lost && silent <= timeout_s) return std::nullopt;
    gone.emplace(handle, peer);
  }
  // None is alive: say how the last one ended, in the words of the readiness check.
  return why_ik_not_ready(gone, ik_process_name, steady_now_ns, timeout_s);
}

void PlannerNode::on_health() {
  health_.take_all([this](const tt::Health& h, const eprosima::fastdds::dds::SampleInfo& info) {
    if (h.process_name() != options_.ik_process_name) return;
    IkPeer& peer = ik_peers_[info.publication_handle];
    if (peer.first_seen_steady_ns == 0) peer.first_seen_steady_ns = dds::steady_now_ns();
    peer.mode = h.mode();
    peer.last_error = h.last_error();
    peer.stopped = !h.alive();
    peer.liveliness_lost = false;  // it wrote, so it is alive
    peer.last_seen_steady_ns = dds::steady_now_ns();
  });
  check_ik();
}

void PlannerNode::on_health_liveliness() {
  const eprosima::fastdds::dds::LivelinessChangedStatus& status = health_.liveliness();
  // Only the last writer whose liveliness changed is named; several lost at once all count when none is left.
  if (const auto it = ik_peers_.find(status.last_publication_handle); it != ik_peers_.end()) {
    if (status.alive_count_change < 0 || status.not_alive_count_change > 0) it->second.liveliness_lost = true;
  }
  if (status.alive_count == 0)
    for (auto& [handle, peer] : ik_peers_) peer.liveliness_lost = true;
  check_ik();
}

void PlannerNode::check_ik() {
  if (!options_.require_ik) return;
  const std::int64_t steady = dds::steady_now_ns();
  // Writers of instances that stopped or vanished long ago (restarts) are forgotten.
  std::erase_if(ik_peers_, [&](const auto& entry) {
    return (entry.second.stopped || entry.second.liveliness_lost) &&
           steady - entry.second.last_seen_steady_ns > nanoseconds(60.0);
  });
  std::optional<IkNotReady> why =
      why_ik_not_ready(ik_peers_, options_.ik_process_name, steady, options_.ik_health_timeout);
  // Logged when the state changes (the seconds of "silent for" change every call, the state does not).
  const bool changed = why.has_value() != ik_not_ready_.has_value() ||
                       (why && (why->state != ik_not_ready_->state ||
                                (why->state != IkReadiness::silent && why->text != ik_not_ready_->text)));
  if (changed) {
    if (why) node_.log().warn("{}{}", kNoIk, why->text);
    else node_.log().info("IK service ready: {} is running", options_.ik_process_name);
  }
  ik_not_ready_ = std::move(why);
  if (!runner_.busy()) return;
  // A running goal tolerates a late Health (a loaded machine) longer than a new goal does, and a restart.
  if (const std::optional<IkNotReady> lost =
          why_ik_lost(ik_peers_, options_.ik_process_name, steady, 3.0 * options_.ik_health_timeout)) {
    // Without IK nothing reaches the rig; stopping the setpoints now is what the rig's command timeout would force.
    if (const auto u = runner_.abort(planning::GoalReason::ik_lost, "lost the IK service: " + lost->text))
      publish(*u);
    awaiting_rig_ = false;
  }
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
    const std::optional<NotReady> not_ready = why_not_ready();
    planning::GoalUpdate update;
    if (not_ready && !runner_.busy()) {
      update = runner_.reject(request, not_ready->code, not_ready->text);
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
      const auto u = runner_.abort(planning::GoalReason::rig_fault, std::string("the rig is ") + mode_name(s.mode()) +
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
  check_ik();  // a Health writer that went silent without a liveliness change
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
      if (const auto u = runner_.abort(planning::GoalReason::loop_stalled, reason)) publish(*u);
      awaiting_rig_ = false;
      return;
    }
    if (steady - outstanding_sent_steady_ns_ >= nanoseconds(options_.resend_period)) {
      setpoints_.write(*outstanding_);
      outstanding_sent_steady_ns_ = steady;
    }
  }
  const double silent = static_cast<double>(steady - last_state_steady_ns_) * 1e-9;
  if (silent > options_.rig_timeout) {
    char reason[128];
    std::snprintf(reason, sizeof reason, "the rig has been silent for %.3f s (deadline %.3f s)", silent,
                  options_.rig_timeout);
    if (const auto u = runner_.abort(planning::GoalReason::rig_silent, reason)) publish(*u);
    awaiting_rig_ = false;
    return;
  }
  if (steady - last_progress_steady_ns_ >= nanoseconds(options_.progress_period)) {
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
