#pragma once
// tt::Goal / GoalStatus / Setpoint <-> the planning core's goal request, updates and setpoints.

#include "tt/msgs/Goal.h"
#include "tt/msgs/GoalStatus.h"
#include "tt/msgs/Setpoint.h"
#include "tt/planning/goal_runner.hpp"

namespace tt::convert {

/// The planning request a Goal asks for. GOAL_KIND_CANCEL is not a request: the caller handles it.
/// Eq. 31 (circle): r = (cx, cy, h) + (a, b, 0) cos wt + (b, a, 0) sin wt; eq. 32 (line): r = (cx, cy, h) +
/// (0, a, 0) cos wt, with (a, b) = radii.
[[nodiscard]] planning::GoalRequest goal_request_from(const tt::Goal& goal);

[[nodiscard]] tt::GoalReason goal_reason_from(planning::GoalReason reason);
[[nodiscard]] tt::GoalStatus goal_status_from(const planning::GoalUpdate& update);
[[nodiscard]] tt::Setpoint setpoint_from(const planning::SetpointOut& setpoint);

/// The centroid sample a Setpoint carries.
[[nodiscard]] CentroidSample centroid_from(const tt::Setpoint& setpoint);

}  // namespace tt::convert
