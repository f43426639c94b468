#include "tt/convert/goal.hpp"

#include "tt/convert/vector.hpp"

namespace tt::convert {

planning::GoalRequest goal_request_from(const tt::Goal& goal) {
  planning::GoalRequest request;
  request.id = goal.goal_id();
  request.payload_mass = goal.payload_mass();
  request.duration = goal.duration();
  const double cx = goal.centre_xy()[0], cy = goal.centre_xy()[1];
  const double a = goal.radii()[0], b = goal.radii()[1];
  switch (goal.kind()) {
    case tt::GOAL_KIND_CIRCLE_EQ31:
    case tt::GOAL_KIND_LINE_EQ32: {
      request.kind = planning::GoalKind::periodic;
      planning::PeriodicGoal& p = request.periodic;
      p.centre = {cx, cy, goal.height()};
      if (goal.kind() == tt::GOAL_KIND_CIRCLE_EQ31) {
        p.radius_a = {a, b, 0.0};
        p.radius_b = {b, a, 0.0};
      } else {
        p.radius_a = {0.0, a, 0.0};
        p.radius_b = Vec3::Zero();
      }
      p.period = goal.period();
      p.periods = static_cast<int>(std::min<unsigned>(goal.number_of_periods(), 100000u));
      break;
    }
    case tt::GOAL_KIND_MOVE_TO:
      request.kind = planning::GoalKind::move_to;
      request.target = to_eigen(goal.target_base());
      break;
    case tt::GOAL_KIND_WAYPOINTS:
      request.kind = planning::GoalKind::waypoints;
      for (const tt::Waypoint& w : goal.waypoints())
        request.waypoints.push_back({to_eigen(w.position_base()), w.segment_duration(), w.dwell()});
      break;
    case tt::GOAL_KIND_HOLD:
    case tt::GOAL_KIND_CANCEL:
      request.kind = planning::GoalKind::hold;
      break;
  }
  return request;
}

tt::GoalReason goal_reason_from(planning::GoalReason reason) {
  using R = planning::GoalReason;
  switch (reason) {
    case R::none: return tt::GOAL_REASON_NONE;
    case R::no_rig: return tt::GOAL_REASON_NO_RIG;
    case R::rig_disabled: return tt::GOAL_REASON_RIG_DISABLED;
    case R::no_ik: return tt::GOAL_REASON_NO_IK;
    case R::rig_not_ready: return tt::GOAL_REASON_RIG_NOT_READY;
    case R::busy: return tt::GOAL_REASON_BUSY;
    case R::invalid_goal: return tt::GOAL_REASON_INVALID_GOAL;
    case R::out_of_workspace: return tt::GOAL_REASON_OUT_OF_WORKSPACE;
    case R::rig_fault: return tt::GOAL_REASON_RIG_FAULT;
    case R::rig_silent: return tt::GOAL_REASON_RIG_SILENT;
    case R::loop_stalled: return tt::GOAL_REASON_LOOP_STALLED;
    case R::ik_lost: return tt::GOAL_REASON_IK_LOST;
    case R::tracking_error: return tt::GOAL_REASON_TRACKING_ERROR;
    case R::cancelled: return tt::GOAL_REASON_CANCELLED;
    case R::internal: return tt::GOAL_REASON_INTERNAL;
    case R::rig_moving: return tt::GOAL_REASON_RIG_MOVING;
  }
  return tt::GOAL_REASON_INTERNAL;
}

tt::GoalStatus goal_status_from(const planning::GoalUpdate& update) {
  tt::GoalStatus status;
  status.goal_id(update.id);
  switch (update.state) {
    case planning::GoalState::accepted: status.state(tt::GOAL_STATE_ACCEPTED); break;
    case planning::GoalState::rejected: status.state(tt::GOAL_STATE_REJECTED); break;
    case planning::GoalState::executing: status.state(tt::GOAL_STATE_EXECUTING); break;
    case planning::GoalState::succeeded: status.state(tt::GOAL_STATE_SUCCEEDED); break;
    case planning::GoalState::aborted: status.state(tt::GOAL_STATE_ABORTED); break;
    case planning::GoalState::cancelled: status.state(tt::GOAL_STATE_CANCELLED); break;
  }
  status.reason_code(goal_reason_from(update.reason_code));
  status.reason(update.reason);
  status.progress(update.progress);
  status.duration(update.duration);
  status.first_failing_time(update.first_failing_time);
  status.start_stamp_ns(update.start_stamp_ns);
  return status;
}

tt::Setpoint setpoint_from(const planning::SetpointOut& setpoint) {
  tt::Setpoint out;
  out.header().stamp_ns(setpoint.stamp_ns);
  out.goal_id(setpoint.goal_id);
  out.position_base(to_array(setpoint.centroid.position));
  out.velocity_base(to_array(setpoint.centroid.velocity));
  out.acceleration_base(to_array(setpoint.centroid.acceleration));
  out.payload_mass(setpoint.payload_mass);
  out.scored(setpoint.scored);
  return out;
}

CentroidSample centroid_from(const tt::Setpoint& setpoint) {
  CentroidSample c;
  c.position = to_eigen(setpoint.position_base());
  c.velocity = to_eigen(setpoint.velocity_base());
  c.acceleration = to_eigen(setpoint.acceleration_base());
  return c;
}

}  // namespace tt::convert
