#include <cmath>

#include <gtest/gtest.h>

#include "tt/core/kinematics.hpp"
#include "tt/planning/goal_paths.hpp"
#include "tt/planning/path_check.hpp"

namespace tt::planning {
namespace {

TEST(ActuatorRates, MatchFiniteDifferencesOfTheClosedFormIk) {
  const Mechanism mechanism = paper_mechanism();
  const Path path = plan_periodic({0, 0, 0.4}, paper_eq31_goal(1.0, 1), MotionLimits{});
  const double h = 1e-5;
  for (double t = 0.1; t < path.duration(); t += 0.37) {
    const ActuatorRates rates = actuator_rates(mechanism, path.sample(t));
    const Vec3 l_plus = inverse_kinematics(mechanism, path.sample(t + h).position).length;
    const Vec3 l_zero = inverse_kinematics(mechanism, path.sample(t).position).length;
    const Vec3 l_minus = inverse_kinematics(mechanism, path.sample(t - h).position).length;
    EXPECT_LT((rates.length - l_zero).norm(), 1e-14);
    EXPECT_LT((rates.rate - (l_plus - l_minus) / (2 * h)).norm(), 1e-8);
    EXPECT_LT((rates.acceleration - (l_plus - 2 * l_zero + l_minus) / (h * h)).norm(), 1e-3);
  }
}

TEST(PathCheck, AcceptsThePapersTrajectoriesOnThePapersRig) {
  const Mechanism mechanism = paper_mechanism();
  for (const PeriodicGoal& goal : {paper_eq31_goal(), paper_eq32_goal()}) {
    const PathCheck check = check_path(mechanism, plan_periodic({0, 0, 0.5}, goal, MotionLimits{}));
    EXPECT_TRUE(check.ok) << check.reason << " at t = " << check.t_fail;
  }
}

TEST(PathCheck, RejectsAPathLeavingTheStrokeAtTheFirstFailingTime) {
  const Mechanism mechanism = paper_mechanism();
  const Path path = plan_move_to({0, 0, 0.5}, {0, 0, 1.5}, 2.0, MotionLimits{});
  const PathCheck check = check_path(mechanism, path);
  ASSERT_FALSE(check.ok);
  EXPECT_NE(check.reason.find("stroke_max"), std::string::npos) << check.reason;
  ASSERT_FALSE(check.violations.empty());
  for (const LimitViolation& v : check.violations) {
    EXPECT_EQ(v.limit, Limit::stroke_max) << describe(v);
    EXPECT_GT(v.value, v.bound);
    EXPECT_EQ(v.bound, mechanism.actuator.length_max);
  }
  // The failing time is the first sample whose lengths pass length_max, within one sampling step.
  const double dt = 0.002;
  const Vec3 l_fail = inverse_kinematics(mechanism, path.sample(check.t_fail).position).length;
  const Vec3 l_before = inverse_kinematics(mechanism, path.sample(check.t_fail - dt).position).length;
  EXPECT_GT(l_fail.maxCoeff(), mechanism.actuator.length_max);
  EXPECT_LE(l_before.maxCoeff(), mechanism.actuator.length_max);
}

TEST(PathCheck, RejectsACircleTooFastForTheActuators) {
  const Mechanism mechanism = paper_mechanism();
  const PathCheck check = check_path(mechanism, plan_periodic({0, 0, 0.4}, paper_eq31_goal(0.2, 1), MotionLimits{}));
  ASSERT_FALSE(check.ok);
  ASSERT_FALSE(check.violations.empty()) << check.reason;
  for (const LimitViolation& v : check.violations) {
    EXPECT_TRUE(v.limit == Limit::speed_max || v.limit == Limit::acceleration_max) << describe(v);
    EXPECT_GT(std::abs(v.value), v.bound) << describe(v);
  }
  EXPECT_EQ(check.reason, describe(check.violations.front()));
}

TEST(PathCheck, RejectsNonFiniteGoals) {
  const Mechanism mechanism = paper_mechanism();
  const PathCheck check = check_path(mechanism, plan_move_to({0, 0, 0.5}, {std::nan(""), 0, 0.5}, 1.0, {}));
  ASSERT_FALSE(check.ok);
  EXPECT_EQ(check.t_fail, 0.0);
}

}  // namespace
}  // namespace tt::planning
