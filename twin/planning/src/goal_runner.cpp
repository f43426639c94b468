#include "tt/planning/goal_runner.hpp"

#include <cmath>
#include <cstdio>

namespace tt::planning {
namespace {

constexpr double kNsPerSecond = 1e9;
constexpr std::size_t kRecentSetpoints = 2048;  // ~4 s at 500 Hz: the longest rig latency we judge

double seconds_between(std::int64_t from_ns, std::int64_t to_ns) {
  return static_cast<double>(to_ns - from_ns) / kNsPerSecond;
}

}  // namespace

const char* to_string(GoalState state) {
  switch (state) {
    case GoalState::accepted: return "accepted";
    case GoalState::rejected: return "rejected";
    case GoalState::executing: return "executing";
    case GoalState::succeeded: return "succeeded";
    case GoalState::aborted: return "aborted";
    case GoalState::cancelled: return "cancelled";
  }
  return "unknown";
}

const char* to_string(GoalReason reason) {
  switch (reason) {
    case GoalReason::none: return "none";
    case GoalReason::no_rig: return "no_rig";
    case GoalReason::rig_disabled: return "rig_disabled";
    case GoalReason::no_ik: return "no_ik";
    case GoalReason::rig_not_ready: return "rig_not_ready";
    case GoalReason::busy: return "busy";
    case GoalReason::invalid_goal: return "invalid_goal";
    case GoalReason::out_of_workspace: return "out_of_workspace";
    case GoalReason::rig_fault: return "rig_fault";
    case GoalReason::rig_silent: return "rig_silent";
    case GoalReason::loop_stalled: return "loop_stalled";
    case GoalReason::ik_lost: return "ik_lost";
    case GoalReason::tracking_error: return "tracking_error";
    case GoalReason::cancelled: return "cancelled";
    case GoalReason::internal: return "internal";
    case GoalReason::rig_moving: return "rig_moving";
  }
  return "unknown";
}

Path plan_goal(const GoalRequest& goal, const Vec3& r_start, const MotionLimits& limits) {
  switch (goal.kind) {
    case GoalKind::periodic: return plan_periodic(r_start, goal.periodic, limits);
    case GoalKind::move_to: return plan_move_to(r_start, goal.target, goal.duration, limits);
    case GoalKind::waypoints: return plan_waypoints(r_start, goal.waypoints, limits);
    case GoalKind::hold: return plan_hold(r_start, goal.duration > 0 ? goal.duration : 0.0);
  }
  return {};
}

GoalRunner::GoalRunner(RunnerOptions options) : options_(std::move(options)) {}

const std::string& GoalRunner::running_id() const {
  static const std::string none;
  return running_ ? running_->goal.id : none;
}

GoalUpdate GoalRunner::update(GoalState state, std::string reason) const {
  GoalUpdate u;
  u.state = state;
  u.reason = std::move(reason);
  if (state == GoalState::cancelled) u.reason_code = GoalReason::cancelled;
  if (running_) {
    u.id = running_->goal.id;
    u.duration = running_->forever ? 0.0 : running_->path.duration();
    u.start_stamp_ns = running_->start_ns;
  }
  return u;
}

GoalUpdate GoalRunner::reject(const GoalRequest& goal, GoalReason code, const std::string& reason) const {
  GoalUpdate u;
  u.id = goal.id;
  u.state = GoalState::rejected;
  u.reason_code = code;
  u.reason = reason;
  return u;
}

GoalUpdate GoalRunner::submit(const Mechanism& mechanism, const GoalRequest& goal, const Vec3& r_now,
                              std::int64_t now_ns) {
  if (running_)
    return reject(goal, GoalReason::busy, "busy: goal '" + running_->goal.id + "' is executing; cancel it first");
  const auto invalid = [&](const char* why) { return reject(goal, GoalReason::invalid_goal, why); };
  if (goal.id.empty()) return invalid("goal id is empty");
  if (!r_now.allFinite()) return reject(goal, GoalReason::rig_not_ready, "the rig's centroid estimate is not finite");
  if (goal.payload_mass < 0 || !std::isfinite(goal.payload_mass)) return invalid("payload mass must be >= 0");
  if (goal.kind == GoalKind::periodic &&
      (!(goal.periodic.period > 0) || !std::isfinite(goal.periodic.period) || goal.periodic.periods < 1))
    return invalid("a periodic goal needs a finite period > 0 and at least one period");
  if (goal.kind == GoalKind::waypoints && goal.waypoints.empty()) return invalid("no waypoints");
  if (!std::isfinite(goal.duration) || goal.duration < 0) return invalid("duration must be finite and >= 0");

  Path path = plan_goal(goal, r_now, options_.limits);
  Wrench load;  // the payload's weight is the rig's business only when gravity is on; the IK accounts for it
  const PathCheck check = check_path(mechanism, path, load, options_.check_period);
  if (!check.ok) {
    GoalUpdate u = reject(goal, GoalReason::out_of_workspace, check.reason);
    u.first_failing_time = check.t_fail;
    u.duration = path.duration();
    return u;
  }
  running_ = Running{goal, std::move(path), now_ns + options_.control_period_ns,
                     goal.kind == GoalKind::hold && goal.duration <= 0, false, {}, 0};
  recent_.clear();
  return update(GoalState::executing);
}

std::optional<GoalUpdate> GoalRunner::cancel(const std::string& id, std::int64_t now_ns) {
  if (!running_ || running_->goal.id != id) return std::nullopt;
  if (!running_->stopping) {
    running_->stopping = true;
    const CentroidSample from =
        last_setpoint_ && last_setpoint_->goal_id == id ? last_setpoint_->centroid : running_->path.sample(0.0);
    running_->stop_path = plan_stop(from, options_.limits);
    running_->stop_start_ns = last_setpoint_ ? last_setpoint_->stamp_ns : now_ns;
  }
  GoalUpdate u = update(GoalState::executing, "cancelling: braking to rest");
  u.progress = progress() ? progress()->progress : 0.0;
  return u;
}

std::optional<GoalUpdate> GoalRunner::abort(GoalReason code, const std::string& reason) {
  if (!running_) return std::nullopt;
  GoalUpdate u = update(GoalState::aborted, reason);
  u.reason_code = code;
  u.progress = progress() ? progress()->progress : 0.0;
  running_.reset();
  rest_valid_ = false;
  return u;
}

std::optional<SetpointOut> GoalRunner::setpoint_at(std::int64_t t_ns) {
  if (!running_) return std::nullopt;
  Running& r = *running_;
  SetpointOut out;
  out.stamp_ns = t_ns;
  out.goal_id = r.goal.id;
  out.payload_mass = r.goal.payload_mass;
  bool done = false;
  if (r.stopping) {
    const double tau = seconds_between(r.stop_start_ns, t_ns);
    out.centroid = r.stop_path.sample(tau);
    done = tau >= r.stop_path.duration();
  } else {
    const double tau = std::max(0.0, seconds_between(r.start_ns, t_ns));
    out.centroid = r.path.sample(tau);
    for (const Segment& s : r.path.segments())
      if (tau >= s.t_begin && tau < s.t_begin + s.duration) out.scored = s.measured;
    done = !r.forever && tau >= r.path.duration();
  }
  recent_.emplace_back(t_ns, out.centroid.position);
  if (recent_.size() > kRecentSetpoints) recent_.pop_front();
  last_setpoint_ = out;
  if (done) {
    GoalUpdate u = update(r.stopping ? GoalState::cancelled : GoalState::succeeded,
                          r.stopping ? "cancelled; at rest" : "");
    u.progress = 1.0;
    finished_ = u;
    running_.reset();
    rest_valid_ = true;
  }
  return out;
}

std::optional<Vec3> GoalRunner::rest_position() const {
  if (running_ || !rest_valid_ || !last_setpoint_) return std::nullopt;
  return last_setpoint_->centroid.position;
}

std::optional<GoalUpdate> GoalRunner::take_finished() {
  std::optional<GoalUpdate> out;
  out.swap(finished_);
  return out;
}

std::optional<GoalUpdate> GoalRunner::progress() const {
  if (!running_) return std::nullopt;
  GoalUpdate u = update(GoalState::executing, running_->stopping ? "cancelling: braking to rest" : "");
  if (!running_->forever && last_setpoint_ && running_->path.duration() > 0)
    u.progress = std::clamp(seconds_between(running_->start_ns, last_setpoint_->stamp_ns) / running_->path.duration(),
                            0.0, 1.0);
  return u;
}

std::optional<GoalUpdate> GoalRunner::observe(std::int64_t t_ns, const Vec3& r_measured) {
  if (!running_) return std::nullopt;
  for (auto it = recent_.rbegin(); it != recent_.rend(); ++it) {
    if (it->first != t_ns) continue;
    const double error = (r_measured - it->second).norm();
    if (!(error <= options_.tracking_bound)) {  // NaN fails too
      char reason[160];
      std::snprintf(reason, sizeof reason, "tracking error %.4f m over its bound %.4f m", error,
                    options_.tracking_bound);
      return abort(GoalReason::tracking_error, reason);
    }
    return std::nullopt;
  }
  return std::nullopt;  // no setpoint for that stamp (before the goal, or too old): nothing to judge
}

}  // namespace tt::planning
