#pragma once
// The planner's refusals of a goal that only say the loop is not up yet (GoalStatus.reason of a REJECTED goal):
// a client may send the goal again (tt-mission, `ttctl goal --wait-ready`). The planner builds these reasons
// from the prefixes below and the clients recognise them by the same prefixes, so the wording lives here once.

#include <string_view>

namespace tt::msgs {

inline constexpr std::string_view kRefusedNoRig = "no rig ";            ///< "no rig description/state received yet"
inline constexpr std::string_view kRefusedRigDisabled = "the rig is disabled";  ///< an ENABLE still on its way
inline constexpr std::string_view kRefusedNoIk = "no IK service ready: ";  ///< tt-ik not seen, or still starting

/// True for a reason that says the loop is still coming up: worth sending the goal again a little later.
[[nodiscard]] constexpr bool refused_until_ready(std::string_view reason) noexcept {
  return reason.starts_with(kRefusedNoRig) || reason.starts_with(kRefusedRigDisabled) ||
         reason.starts_with(kRefusedNoIk);
}

}  // namespace tt::msgs
