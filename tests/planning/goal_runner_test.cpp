#include <gtest/gtest.h>

#include "tt/planning/goal_runner.hpp"

namespace tt::planning {
namespace {

constexpr std::int64_t kPeriod = 2'000'000;

GoalRequest move_to(const std::string& id, const Vec3& target, double duration = 1.0) {
  GoalRequest g;
  g.id = id;
  g.kind = GoalKind::move_to;
  g.target = target;
  g.duration = duration;
  return g;
}

// Runs the runner like the adapter does, one setpoint per period; returns how many it wrote.
int run_to_end(GoalRunner& runner, std::int64_t& t_ns, int max_ticks = 100000) {
  int n = 0;
  while (runner.busy() && n < max_ticks) {
    t_ns += kPeriod;
    if (runner.setpoint_at(t_ns)) ++n;
  }
  return n;
}

TEST(GoalRunner, MoveToStreamsItsPathAndSucceedsOnce) {
  GoalRunner runner;
  const Mechanism mechanism = paper_mechanism();
  std::int64_t t = 1'000'000'000;
  const GoalUpdate accepted = runner.submit(mechanism, move_to("a", {0.05, 0.0, 0.5}), {0, 0, 0.5}, t);
  ASSERT_EQ(accepted.state, GoalState::executing) << accepted.reason;
  EXPECT_EQ(accepted.start_stamp_ns, t + kPeriod);
  const std::optional<SetpointOut> first = runner.setpoint_at(t + kPeriod);
  ASSERT_TRUE(first);
  EXPECT_LT((first->centroid.position - Vec3(0, 0, 0.5)).norm(), 1e-12);
  t += kPeriod;
  const int n = run_to_end(runner, t);
  EXPECT_EQ(n, 500);  // 1 s at 500 Hz after the first
  const std::optional<GoalUpdate> done = runner.take_finished();
  ASSERT_TRUE(done);
  EXPECT_EQ(done->state, GoalState::succeeded);
  EXPECT_EQ(done->progress, 1.0);
  EXPECT_FALSE(runner.take_finished());
  EXPECT_FALSE(runner.setpoint_at(t + kPeriod));
}

TEST(GoalRunner, ANewGoalWhileOneExecutesIsRejectedAndTheFirstGoesOn) {
  GoalRunner runner;
  const Mechanism mechanism = paper_mechanism();
  ASSERT_EQ(runner.submit(mechanism, move_to("a", {0.05, 0, 0.5}), {0, 0, 0.5}, 0).state, GoalState::executing);
  const GoalUpdate second = runner.submit(mechanism, move_to("b", {0, 0.05, 0.5}), {0, 0, 0.5}, 0);
  EXPECT_EQ(second.state, GoalState::rejected);
  EXPECT_EQ(second.id, "b");
  EXPECT_NE(second.reason.find("busy"), std::string::npos);
  EXPECT_EQ(runner.running_id(), "a");
}

TEST(GoalRunner, GoalOutsideTheWorkspaceIsRejectedWithoutAnySetpoint) {
  GoalRunner runner;
  const GoalUpdate u = runner.submit(paper_mechanism(), move_to("far", {0, 0, 1.6}, 4.0), {0, 0, 0.5}, 0);
  EXPECT_EQ(u.state, GoalState::rejected);
  EXPECT_GT(u.first_failing_time, 0.0);
  EXPECT_NE(u.reason.find("stroke_max"), std::string::npos) << u.reason;
  EXPECT_EQ(u.reason_code, GoalReason::out_of_workspace);
  EXPECT_FALSE(runner.busy());
  EXPECT_FALSE(runner.setpoint_at(kPeriod));
}

TEST(GoalRunner, CancelBrakesSmoothlyAndEndsCancelledAtRest) {
  GoalRunner runner;
  GoalRequest circle;
  circle.id = "c";
  circle.kind = GoalKind::periodic;
  circle.periodic = paper_eq31_goal(1.0, 3);
  std::int64_t t = 0;
  ASSERT_EQ(runner.submit(paper_mechanism(), circle, {0, 0, 0.4}, t).state, GoalState::executing);
  std::optional<SetpointOut> last;
  for (int i = 0; i < 1500; ++i) last = runner.setpoint_at(t += kPeriod);  // well into the circle
  ASSERT_TRUE(last);
  ASSERT_GT(last->centroid.velocity.norm(), 0.5);
  ASSERT_TRUE(runner.cancel("c", t));
  EXPECT_FALSE(runner.cancel("not-running", t));
  const std::optional<SetpointOut> next = runner.setpoint_at(t += kPeriod);
  ASSERT_TRUE(next);
  // Velocity continues (no jump) across the cancel: it changes by at most a_max * period.
  EXPECT_LT((next->centroid.velocity - last->centroid.velocity).norm(), 0.05);
  run_to_end(runner, t);
  const std::optional<GoalUpdate> done = runner.take_finished();
  ASSERT_TRUE(done);
  EXPECT_EQ(done->state, GoalState::cancelled);
  EXPECT_EQ(done->reason_code, GoalReason::cancelled);
}

TEST(GoalRunner, TrackingErrorOverTheBoundAborts) {
  RunnerOptions options;
  options.tracking_bound = 0.01;
  GoalRunner runner(options);
  ASSERT_EQ(runner.submit(paper_mechanism(), move_to("a", {0.05, 0, 0.5}), {0, 0, 0.5}, 0).state,
            GoalState::executing);
  const std::optional<SetpointOut> s = runner.setpoint_at(kPeriod);
  ASSERT_TRUE(s);
  EXPECT_FALSE(runner.observe(kPeriod, s->centroid.position + Vec3(0.009, 0, 0)));  // within the bound
  EXPECT_FALSE(runner.observe(12345, Vec3(9, 9, 9)));  // no setpoint at that stamp: nothing to judge
  const std::optional<GoalUpdate> aborted = runner.observe(kPeriod, s->centroid.position + Vec3(0.011, 0, 0));
  ASSERT_TRUE(aborted);
  EXPECT_EQ(aborted->state, GoalState::aborted);
  EXPECT_NE(aborted->reason.find("tracking error"), std::string::npos);
  EXPECT_EQ(aborted->reason_code, GoalReason::tracking_error);
  EXPECT_FALSE(runner.busy());
  EXPECT_FALSE(runner.setpoint_at(2 * kPeriod));
}

TEST(GoalRunner, HoldWithoutDurationLastsUntilCancelled) {
  GoalRunner runner;
  GoalRequest hold;
  hold.id = "h";
  hold.kind = GoalKind::hold;
  std::int64_t t = 0;
  ASSERT_EQ(runner.submit(paper_mechanism(), hold, {0.01, 0, 0.5}, t).state, GoalState::executing);
  for (int i = 0; i < 5000; ++i) {
    const auto s = runner.setpoint_at(t += kPeriod);
    ASSERT_TRUE(s);
    ASSERT_LT((s->centroid.position - Vec3(0.01, 0, 0.5)).norm(), 1e-15);
  }
  EXPECT_TRUE(runner.busy());
  ASSERT_TRUE(runner.cancel("h", t));
  run_to_end(runner, t);
  EXPECT_EQ(runner.take_finished()->state, GoalState::cancelled);
}

TEST(GoalRunner, NonFiniteGoalIsRejected) {
  GoalRunner runner;
  const GoalUpdate u = runner.submit(paper_mechanism(), move_to("n", {std::nan(""), 0, 0.5}), {0, 0, 0.5}, 0);
  EXPECT_EQ(u.state, GoalState::rejected);
}

TEST(GoalRunner, OnlyTheFullSpeedPeriodsAreScored) {
  GoalRunner runner;
  GoalRequest circle;
  circle.id = "c";
  circle.kind = GoalKind::periodic;
  circle.periodic = paper_eq31_goal(1.0, 2);
  std::int64_t t = 0;
  ASSERT_EQ(runner.submit(paper_mechanism(), circle, {0, 0, 0.4}, t).state, GoalState::executing);
  int scored = 0;
  while (runner.busy()) scored += runner.setpoint_at(t += kPeriod)->scored ? 1 : 0;
  EXPECT_NEAR(scored, 1000, 1);  // 2 periods of 1 s at 500 Hz
}

}  // namespace
}  // namespace tt::planning

namespace tt::planning {
namespace {

TEST(GoalRunner, ANextGoalStartsWhereTheLastLeftTheCentroidUntilTheRigIsDisturbed) {
  GoalRunner runner;
  std::int64_t t = 0;
  GoalRequest first;
  first.id = "a";
  first.kind = GoalKind::move_to;
  first.target = {0.05, 0.0, 0.5};
  EXPECT_FALSE(runner.rest_position());
  ASSERT_EQ(runner.submit(paper_mechanism(), first, {0, 0, 0.5}, t).state, GoalState::executing);
  while (runner.busy()) (void)runner.setpoint_at(t += kPeriod);
  ASSERT_TRUE(runner.rest_position());
  EXPECT_LT((*runner.rest_position() - first.target).norm(), 1e-12);
  runner.forget_rest();
  EXPECT_FALSE(runner.rest_position());
}

}  // namespace
}  // namespace tt::planning
