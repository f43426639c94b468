#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tt/core/trajectory.hpp"
#include "tt/planning/goal_paths.hpp"

namespace tt::planning {
namespace {

// Central differences of the path itself are the oracle for its analytic derivatives.
void expect_derivatives_consistent(const Path& path, double t) {
  const double h = 1e-5;
  const CentroidSample s = path.sample(t);
  const CentroidSample plus = path.sample(t + h);
  const CentroidSample minus = path.sample(t - h);
  const Vec3 v_fd = (plus.position - minus.position) / (2 * h);
  const Vec3 a_fd = (plus.velocity - minus.velocity) / (2 * h);
  EXPECT_LT((v_fd - s.velocity).norm(), 1e-7) << "t = " << t;
  EXPECT_LT((a_fd - s.acceleration).norm(), 1e-5) << "t = " << t;
}

TEST(Path, AnalyticDerivativesMatchFiniteDifferences) {
  const Path path = plan_periodic({0.0, 0.0, 0.5}, paper_eq31_goal(1.0, 2), MotionLimits{});
  for (double t = 0.013; t < path.duration(); t += 0.0917) expect_derivatives_consistent(path, t);
}

TEST(Path, PositionVelocityAccelerationContinuousAtEveryJoint) {
  const Path path = plan_periodic({0.05, -0.05, 0.6}, paper_eq32_goal(1.0, 2), MotionLimits{});
  ASSERT_EQ(path.segments().size(), 4u);  // lead-in, ramp-up, full speed, ramp-down
  for (std::size_t i = 1; i < path.segments().size(); ++i) {
    const Segment& before = path.segments()[i - 1];
    const Segment& after = path.segments()[i];
    const CentroidSample end = sample_segment(before, before.duration);
    const CentroidSample begin = sample_segment(after, 0.0);
    EXPECT_LT((end.position - begin.position).norm(), 1e-12) << "joint " << i;
    EXPECT_LT((end.velocity - begin.velocity).norm(), 1e-12) << "joint " << i;
    EXPECT_LT((end.acceleration - begin.acceleration).norm(), 1e-9) << "joint " << i;
  }
}

TEST(Path, FullSpeedSectionIsThePapersEq31) {
  const Path path = plan_periodic({0.0, 0.0, 0.4}, paper_eq31_goal(1.0, 3), MotionLimits{});
  const Segment* measured = nullptr;
  for (const Segment& s : path.segments())
    if (s.measured) measured = &s;
  ASSERT_NE(measured, nullptr);
  EXPECT_DOUBLE_EQ(measured->duration, 3.0);
  const double phase_offset = std::get<PeriodicSegment>(measured->shape).phase_begin / (2 * std::numbers::pi);
  for (double tau = 0.0; tau <= 3.0; tau += 0.05) {
    const CentroidSample ours = path.sample(measured->t_begin + tau);
    const CentroidSample paper = paper_eq31(tau + phase_offset);
    EXPECT_LT((ours.position - paper.position).norm(), 1e-12);
    EXPECT_LT((ours.velocity - paper.velocity).norm(), 1e-11);
    EXPECT_LT((ours.acceleration - paper.acceleration).norm(), 1e-10);
  }
}

TEST(Path, StartsAndEndsAtRest) {
  const Path path = plan_periodic({0.1, 0.0, 0.5}, paper_eq31_goal(1.0, 1), MotionLimits{});
  const CentroidSample first = path.sample(0.0);
  const CentroidSample last = path.sample(path.duration());
  EXPECT_NEAR((first.position - Vec3(0.1, 0.0, 0.5)).norm(), 0.0, 1e-15);
  EXPECT_LT(first.velocity.norm(), 1e-15);
  EXPECT_LT(last.velocity.norm(), 1e-12);
  EXPECT_LT(last.acceleration.norm(), 1e-9);
}

TEST(Path, MinimumJerkMoveRespectsItsSpeedAndAccelerationLimits) {
  MotionLimits limits;
  limits.speed_max = 0.1;
  limits.acceleration_max = 0.5;
  const Path path = plan_move_to({0, 0, 0.4}, {0.1, 0.2, 0.6}, 0.0, limits);
  double v_peak = 0, a_peak = 0;
  for (double t = 0; t <= path.duration(); t += 1e-3) {
    v_peak = std::max(v_peak, path.sample(t).velocity.norm());
    a_peak = std::max(a_peak, path.sample(t).acceleration.norm());
  }
  EXPECT_LE(v_peak, limits.speed_max * (1 + 1e-6));
  EXPECT_LE(a_peak, limits.acceleration_max * (1 + 1e-6));
  // One of the two limits is active: the move is as short as the limits allow.
  EXPECT_GT(std::max(v_peak / limits.speed_max, a_peak / limits.acceleration_max), 0.99);
}

TEST(Path, StopBringsAMovingCentroidToRestSmoothly) {
  CentroidSample moving;
  moving.position = {0.1, 0.1, 0.4};
  moving.velocity = {0.3, -0.2, 0.0};
  moving.acceleration = {-1.0, 0.5, 0.0};
  const Path stop = plan_stop(moving, MotionLimits{});
  const CentroidSample begin = stop.sample(0.0);
  EXPECT_LT((begin.velocity - moving.velocity).norm(), 1e-12);
  EXPECT_LT((begin.acceleration - moving.acceleration).norm(), 1e-9);
  EXPECT_LT(stop.sample(stop.duration()).velocity.norm(), 1e-12);
}

TEST(Path, WaypointsVisitEachPointAndDwell) {
  const std::vector<Waypoint> points{{{0.1, 0, 0.5}, 0.0, 0.5}, {{0.1, 0, 0.4}, 1.5, 0.5}, {{-0.1, 0.1, 0.5}, 0.0, 0.5}};
  const Path path = plan_waypoints({0, 0, 0.5}, points, MotionLimits{});
  ASSERT_EQ(path.segments().size(), 6u);
  EXPECT_DOUBLE_EQ(path.segments()[2].duration, 1.5);  // the duration asked for is kept
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Segment& dwell = path.segments()[2 * i + 1];
    EXPECT_DOUBLE_EQ(dwell.duration, 0.5);
    EXPECT_LT((path.sample(dwell.t_begin + 0.25).position - points[i].position).norm(), 1e-12);
    EXPECT_LT(path.sample(dwell.t_begin + 0.25).velocity.norm(), 1e-12);
  }
}

}  // namespace
}  // namespace tt::planning
