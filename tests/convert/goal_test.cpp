#include <gtest/gtest.h>

#include "tt/convert/goal.hpp"
#include "tt/core/trajectory.hpp"

namespace tt::convert {
namespace {

TEST(Goal, CircleWithThePapersParametersIsEq31) {
  tt::Goal goal;
  goal.goal_id("g");
  goal.kind(tt::GOAL_KIND_CIRCLE_EQ31);
  goal.centre_xy({0.0, 0.0});
  goal.radii({0.2, 0.1});
  goal.height(0.4);
  goal.period(1.0);
  goal.number_of_periods(3);
  const planning::GoalRequest request = goal_request_from(goal);
  ASSERT_EQ(request.kind, planning::GoalKind::periodic);
  // The curve r(phi) at phi = w t must be the paper's eq. 31 at t (tt::paper_eq31 is the independent form).
  for (double t = 0; t < 1.0; t += 0.05) {
    const double phi = 2 * M_PI * t;
    const Vec3 r = request.periodic.centre + request.periodic.radius_a * std::cos(phi) +
                   request.periodic.radius_b * std::sin(phi);
    EXPECT_LT((r - paper_eq31(t).position).norm(), 1e-15);
  }
  EXPECT_EQ(request.periodic.periods, 3);
}

TEST(Goal, LineWithThePapersParametersIsEq32) {
  tt::Goal goal;
  goal.kind(tt::GOAL_KIND_LINE_EQ32);
  goal.radii({0.1, 0.0});
  goal.height(0.7);
  goal.period(1.0);
  goal.number_of_periods(2);
  const planning::GoalRequest request = goal_request_from(goal);
  for (double t = 0; t < 1.0; t += 0.05) {
    const double phi = 2 * M_PI * t;
    const Vec3 r = request.periodic.centre + request.periodic.radius_a * std::cos(phi) +
                   request.periodic.radius_b * std::sin(phi);
    EXPECT_LT((r - paper_eq32(t).position).norm(), 1e-15);
  }
}

TEST(Goal, WaypointsKeepTheirDurationsAndDwells) {
  tt::Goal goal;
  goal.kind(tt::GOAL_KIND_WAYPOINTS);
  tt::Waypoint w;
  w.position_base({0.1, 0.0, 0.5});
  w.segment_duration(1.25);
  w.dwell(0.5);
  goal.waypoints().push_back(w);
  const planning::GoalRequest request = goal_request_from(goal);
  ASSERT_EQ(request.waypoints.size(), 1u);
  EXPECT_EQ(request.waypoints[0].position, Vec3(0.1, 0.0, 0.5));
  EXPECT_EQ(request.waypoints[0].segment_duration, 1.25);
  EXPECT_EQ(request.waypoints[0].dwell, 0.5);
}

}  // namespace
}  // namespace tt::convert
