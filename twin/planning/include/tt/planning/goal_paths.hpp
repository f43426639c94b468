#pragma once
// From a goal to a path: the goal kinds a user asks for, planned from the rig's current centroid at rest.

#include <optional>
#include <string>
#include <vector>

#include "tt/planning/path.hpp"

namespace tt::planning {

/// How fast the lead-ins and point-to-point moves may go when a goal gives no duration.
struct MotionLimits {
  double speed_max{0.25};          ///< centroid [m/s]
  double acceleration_max{1.5};    ///< centroid [m/s^2]
  double segment_duration_min{0.5};///< [s]
};

/// A periodic goal: the paper's eq. 31 circle (an ellipse) or eq. 32 line, or any such curve.
struct PeriodicGoal {
  Vec3 centre{0.0, 0.0, 0.4};
  Vec3 radius_a{0.2, 0.1, 0.0};
  Vec3 radius_b{0.1, 0.2, 0.0};
  double period{1.0};        ///< [s]
  int periods{3};            ///< full-speed periods
  double ramp_periods{1.0};  ///< periods spent accelerating (and decelerating) the phase
};

/// The paper's curves as periodic goals.
[[nodiscard]] PeriodicGoal paper_eq31_goal(double period = 1.0, int periods = 3);
[[nodiscard]] PeriodicGoal paper_eq32_goal(double period = 1.0, int periods = 3);

/// Lead-in to the curve's start point, phase ramp-up, `periods` at full speed (measured), ramp-down.
[[nodiscard]] Path plan_periodic(const Vec3& r_start, const PeriodicGoal& goal, const MotionLimits& limits);

/// Minimum-jerk move from r_start to r_goal; duration 0 = chosen from the limits.
[[nodiscard]] Path plan_move_to(const Vec3& r_start, const Vec3& r_goal, double duration,
                                const MotionLimits& limits);

/// One point of a pick-and-place sequence.
struct Waypoint {
  Vec3 position{Vec3::Zero()};  ///< centroid, base frame [m]
  double segment_duration{0.0}; ///< time to reach it from the previous point [s]; 0: as fast as the limits allow
  double dwell{0.0};            ///< time to stay there before the next segment [s]
};

/// Minimum-jerk segments through waypoints (pick and place), dwelling at each as asked.
[[nodiscard]] Path plan_waypoints(const Vec3& r_start, const std::vector<Waypoint>& waypoints,
                                  const MotionLimits& limits);

/// Hold the centroid where it is for `duration` seconds.
[[nodiscard]] Path plan_hold(const Vec3& r_start, double duration);

/// A smooth stop from a moving state (a cancelled goal): position, velocity and acceleration continuous,
/// ending at rest.
[[nodiscard]] Path plan_stop(const CentroidSample& from, const MotionLimits& limits);

/// The shortest minimum-jerk duration that respects the limits for a move of `distance` metres.
[[nodiscard]] double minimum_jerk_duration(double distance, const MotionLimits& limits);

}  // namespace tt::planning
