#pragma once
// When the platform counts as at rest. Every goal is planned from the centroid at rest: one started while the
// platform still swings (after a fault caught it mid-motion and a quick reset) begins with a jump of the
// feed-forward and its sway on top of the path, and on this rig's lightly damped springs that sway takes tens
// of seconds to die down. tt-planner refuses such a goal (GoalReason rig_moving, which clients may send again)
// until the rig's velocity estimate says rest.

#include <optional>
#include <string>

#include "tt/core/mechanism.hpp"

namespace tt {

struct RestThresholds {
  /// Centroid speed below which the platform is at rest [m/s]. The estimate's noise at rest is 1-2 mm/s
  /// (max) with 10 um length noise and 5 mm/s with 100 um; a residual sway of this speed at the platform's
  /// ~25 rad/s is an amplitude of about 1 mm.
  double speed{0.02};
  /// Angular speed below which the platform is at rest [rad/s].
  double angular_speed{0.2};
};

/// Why the platform is not at rest (for people), or nullopt when it is. A velocity that is not finite is not
/// rest.
[[nodiscard]] std::optional<std::string> why_moving(const Vec3& v_world, const Vec3& omega_body,
                                                    const RestThresholds& rest);

}  // namespace tt
