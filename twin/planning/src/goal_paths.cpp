#include "tt/planning/goal_paths.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace tt::planning {
namespace {

// Peak velocity and acceleration of a minimum-jerk move of distance h over T: 1.875 h / T, 5.7735 h / T^2.
constexpr double kMinJerkPeakVelocity = 1.875;
constexpr double kMinJerkPeakAcceleration = 5.773502691896258;

void append_move(Path& path, const Vec3& from, const Vec3& to, double duration, const MotionLimits& limits,
                 bool measured) {
  const double T = duration > 0 ? duration : minimum_jerk_duration((to - from).norm(), limits);
  QuinticSegment q;
  q.p0 = from;
  q.p1 = to;
  path.append(T, q, measured);
}

}  // namespace

double minimum_jerk_duration(double distance, const MotionLimits& limits) {
  const double by_speed = kMinJerkPeakVelocity * distance / limits.speed_max;
  const double by_acceleration = std::sqrt(kMinJerkPeakAcceleration * distance / limits.acceleration_max);
  return std::max({limits.segment_duration_min, by_speed, by_acceleration});
}

PeriodicGoal paper_eq31_goal(double period, int periods) {
  PeriodicGoal goal;
  goal.centre = {0.0, 0.0, 0.4};
  goal.radius_a = {0.2, 0.1, 0.0};
  goal.radius_b = {0.1, 0.2, 0.0};
  goal.period = period;
  goal.periods = periods;
  return goal;
}

PeriodicGoal paper_eq32_goal(double period, int periods) {
  PeriodicGoal goal;
  goal.centre = {0.0, 0.0, 0.7};
  goal.radius_a = {0.0, 0.1, 0.0};
  goal.radius_b = Vec3::Zero();
  goal.period = period;
  goal.periods = periods;
  return goal;
}

Path plan_periodic(const Vec3& r_start, const PeriodicGoal& goal, const MotionLimits& limits) {
  Path path;
  const Vec3 curve_start = goal.centre + goal.radius_a;
  if ((curve_start - r_start).norm() > 1e-9) append_move(path, r_start, curve_start, 0.0, limits, false);

  const double w = 2.0 * std::numbers::pi / goal.period;
  const double T_ramp = goal.ramp_periods * goal.period;
  PeriodicSegment seg;
  seg.centre = goal.centre;
  seg.radius_a = goal.radius_a;
  seg.radius_b = goal.radius_b;
  double phase = 0.0;
  if (T_ramp > 0) {
    seg.phase_begin = phase;
    seg.rate_begin = 0.0;
    seg.rate_end = w;
    path.append(T_ramp, seg, false);
    phase += 0.5 * w * T_ramp;  // the blend's mean rate is half the full rate
  }
  seg.phase_begin = std::fmod(phase, 2 * std::numbers::pi);
  seg.rate_begin = w;
  seg.rate_end = w;
  path.append(goal.periods * goal.period, seg, true);
  phase = seg.phase_begin + w * goal.periods * goal.period;
  if (T_ramp > 0) {
    seg.phase_begin = std::fmod(phase, 2 * std::numbers::pi);
    seg.rate_begin = w;
    seg.rate_end = 0.0;
    path.append(T_ramp, seg, false);
  }
  return path;
}

Path plan_move_to(const Vec3& r_start, const Vec3& r_goal, double duration, const MotionLimits& limits) {
  Path path;
  append_move(path, r_start, r_goal, duration, limits, true);
  return path;
}

Path plan_waypoints(const Vec3& r_start, const std::vector<Waypoint>& waypoints, const MotionLimits& limits) {
  Path path;
  Vec3 from = r_start;
  for (const Waypoint& w : waypoints) {
    append_move(path, from, w.position, w.segment_duration, limits, true);
    if (w.dwell > 0) append_move(path, w.position, w.position, w.dwell, limits, true);
    from = w.position;
  }
  return path;
}

Path plan_hold(const Vec3& r_start, double duration) {
  Path path;
  QuinticSegment q;
  q.p0 = r_start;
  q.p1 = r_start;
  path.append(duration, q, true);
  return path;
}

Path plan_stop(const CentroidSample& from, const MotionLimits& limits) {
  // Brake along the current velocity: a quintic from the moving state to rest, long enough that its
  // deceleration stays near the acceleration limit.
  const double speed = from.velocity.norm();
  const double T = std::max({limits.segment_duration_min, 2.0 * speed / limits.acceleration_max,
                             std::sqrt(from.acceleration.norm() / limits.acceleration_max) * 1.0});
  QuinticSegment q;
  q.p0 = from.position;
  q.v0 = from.velocity;
  q.a0 = from.acceleration;
  q.p1 = from.position + from.velocity * (T / 2.0);
  Path path;
  path.append(T, q, false);
  return path;
}

}  // namespace tt::planning
