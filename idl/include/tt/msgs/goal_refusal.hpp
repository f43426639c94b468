#pragma once
// Which refusals of a goal only say that the loop is not up yet, so that a client may send the goal again a
// little later (tt-mission, `ttctl goal --wait-ready`): decided on GoalStatus.reason_code, never on its text.

#include "tt/msgs/GoalStatus.h"

namespace tt::msgs {

/// True for a REJECTED status whose code says the loop is still coming up (or the platform still settling).
[[nodiscard]] inline bool refused_until_ready(const tt::GoalStatus& status) noexcept {
  if (status.state() != tt::GOAL_STATE_REJECTED) return false;
  switch (status.reason_code()) {
    case tt::GOAL_REASON_NO_RIG:
    case tt::GOAL_REASON_RIG_DISABLED:
    case tt::GOAL_REASON_NO_IK:
    case tt::GOAL_REASON_RIG_MOVING: return true;
    default: return false;
  }
}

}  // namespace tt::msgs
