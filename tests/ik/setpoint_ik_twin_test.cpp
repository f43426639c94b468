// SetpointIk driving the project's CVODE twin (tt::dynamics) the way the DDS loop does in sim time: a command per
// 2 ms setpoint, which the twin follows as a ramp l_cmd + rate (t - t_k) until the next one, over two goals.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tt/dynamics/dynamics.hpp"
#include "tt/dynamics/simulator.hpp"
#include "tt/ik/setpoint_ik.hpp"
#include "tt/planning/goal_paths.hpp"

namespace tt::ik {

using namespace tt::feedforward;

namespace {

constexpr std::int64_t kPeriodNs = 2'000'000;

CentroidSample move(const Vec3& r0, const Vec3& r1, double duration, double t) {
  const double u = std::clamp(t / duration, 0.0, 1.0);
  const double s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
  const double ds = 30.0 * u * u * (1.0 - u) * (1.0 - u) / duration;
  const double dds = 60.0 * u * (1.0 - 3.0 * u + 2.0 * u * u) / (duration * duration);
  return {r0 + s * (r1 - r0), ds * (r1 - r0), dds * (r1 - r0)};
}

struct Models {
  dynamics::Model twin;
  FeedForwardModel ff;
};

Models hydraulic(double no_load_speed) {
  Models m;
  m.twin.actuator.kind = ActuatorKind::hydraulic;
  m.twin.actuator.hydraulic.no_load_speed = no_load_speed;
  m.ff = paper_servo_model();
  m.ff.actuator = m.twin.actuator;
  return m;
}

struct GoalErrors {
  double first{0.0};   ///< max |r_twin - r_setpoint| during goal A [m]
  double second{0.0};  ///< during goal B, which starts where goal A left the pressures [m]
};

GoalErrors two_goals(const Models& m) {
  const Vec3 home{0.0, 0.0, 0.5}, r_a{0.2, 0.1, 0.42}, r_b{-0.15, 0.2, 0.68};
  SetpointIk ik{m.ff};
  dynamics::Simulator sim(m.twin, dynamics::equilibrium_state(m.twin, home), dynamics::CommandSchedule{});
  GoalErrors out;
  std::int64_t stamp = 0;
  const auto run = [&](const char* goal, const Vec3& from, const Vec3& to, double& max_error) {
    for (int k = 0; k <= 450; ++k) {  // 0.6 s move, then 0.3 s at rest
      const CentroidSample c = move(from, to, 0.6, k * 2e-3);
      const double t = static_cast<double>(stamp) * 1e-9;
      max_error = std::max(max_error, (sim.state().r_world - c.position).norm());
      const SetpointAnswer a = ik.on_setpoint({.goal_id = goal, .stamp_ns = stamp, .centroid = c});
      EXPECT_TRUE(a.accepted()) << a.reason_text;
      if (!a.accepted()) return;
      sim.set_command(a.command->length_commanded, a.command->length_rate_commanded);
      const dynamics::AdvanceResult r = sim.advance_to(t + 2e-3);
      EXPECT_TRUE(r.ok()) << r.message;
      if (!r.ok()) return;
      stamp += kPeriodNs;
    }
  };
  run("a", home, r_a, out.first);
  run("b", r_a, r_b, out.second);
  return out;
}

Models servo() {
  Models m;
  m.twin.actuator.kind = ActuatorKind::servo;
  m.ff = paper_servo_model();
  m.ff.actuator = m.twin.actuator;
  return m;
}

// Goal B starts where goal A left the rig (pressures included) and moves faster (0.48 m in 0.6 s, up to 1.5 m/s).
// Most of what remains is the twin's 2 ms ramp between commands, not the feed-forward (README: continuous
// commands track to 1e-9 m).
TEST(SetpointIkOnCvodeTwin, ServoTwinTracksTwoGoalsWithinATenthOfAMillimetre) {
  const GoalErrors e = two_goals(servo());
  std::printf("servo twin, 2 ms ramps: goal A %.3g m, goal B %.3g m\n", e.first, e.second);
  EXPECT_LT(e.first, 1e-4);
  EXPECT_LT(e.second, 1e-4);
}

TEST(SetpointIkOnCvodeTwin, HydraulicTwinTracksTwoGoalsWithinTwoMillimetres) {
  const GoalErrors e = two_goals(hydraulic(3.0));
  std::printf("hydraulic twin (3 m/s valve), 2 ms ramps: goal A %.3g m, goal B %.3g m\n", e.first, e.second);
  EXPECT_LT(e.first, 2e-3);
  EXPECT_LT(e.second, 2e-3);
}

// The planner's eq. 31 goal as tt-planner sends it to the main job (lead-in, phase ramp-up, 3 periods, ramp-down,
// every 2 ms), answered by SetpointIk and followed by the hydraulic twin as tt-twin does (started at rest with
// the holding command, first-order hold per setpoint).
struct Eq31Run {
  double max_error{0.0};            ///< max |r_twin - r_setpoint| [m]
  double min_tension{1e9};          ///< least top-cable tension, at the 2 ms samples [N]
  double max_offset_step{0.0};      ///< max change of l_cmd - l between consecutive setpoints [m]
  std::vector<dynamics::SlackEvent> slack;
  bool all_accepted{true};
};

Eq31Run planners_eq31(const Models& m, bool with_twin) {
  const Vec3 home{0.0, 0.0, 0.5};
  const planning::Path path = planning::plan_periodic(home, planning::paper_eq31_goal(1.0, 3), planning::MotionLimits{});
  SetpointIk ik{m.ff};
  Vec3 force;
  const dynamics::State start = dynamics::equilibrium_state(m.twin, home, &force);
  dynamics::Simulator sim(m.twin, start,
                          dynamics::CommandSchedule::constant(dynamics::holding_command(m.twin, start, force)));
  Eq31Run out;
  Vec3 last_offset = Vec3::Zero();
  const auto steps = static_cast<int>(path.duration() / 2e-3) + 25;
  for (int k = 0; k <= steps; ++k) {
    const double t = k * 2e-3;
    const SetpointAnswer a = ik.on_setpoint({.goal_id = "eq31", .stamp_ns = k * kPeriodNs, .centroid = path.sample(t)});
    if (!a.accepted()) {
      ADD_FAILURE() << "t " << t << ": " << a.reason_text;
      out.all_accepted = false;
      return out;
    }
    const Vec3 offset = a.command->length_commanded - a.evaluation.length;
    if (k > 0) out.max_offset_step = std::max(out.max_offset_step, (offset - last_offset).cwiseAbs().maxCoeff());
    last_offset = offset;
    if (!with_twin) continue;
    sim.set_command(a.command->length_commanded, a.command->length_rate_commanded);
    const dynamics::AdvanceResult r = sim.advance_to(t + 2e-3);
    EXPECT_TRUE(r.ok()) << r.message;
    if (!r.ok()) return out;
    out.slack.insert(out.slack.end(), r.slack_events.begin(), r.slack_events.end());
    const dynamics::Sample s = sim.sample();
    out.max_error = std::max(out.max_error, (s.r_world - path.sample(t + 2e-3).position).norm());
    out.min_tension = std::min(out.min_tension, s.tension.minCoeff());
  }
  return out;
}

// Regression (main-job-hydraulic faulted with "cable 2 slack at t = 3.472 s"): at each actuator's velocity
// reversal the plant's Coulomb friction flips within ~0.1 ms. Inverted exactly, that spike of force rate, far
// inside one 2 ms setpoint, was aliased into a step of the command offset l_cmd - l (about 1 mm), the oil column
// rang (+-90 N) and the computed tension touched zero. The feed-forward spreads the reversal
// (FeedForwardModel::friction_reversal_speed); the exact inversion is kept as the counter-check that the step is
// what this test catches.
TEST(SetpointIkOnCvodeTwin, CommandOffsetDoesNotStepAtHydraulicFrictionReversals) {
  Models exact = hydraulic(3.0);
  exact.ff.friction_reversal_speed = 0.0;
  const Eq31Run stepped = planners_eq31(exact, false);
  const Eq31Run smooth = planners_eq31(hydraulic(3.0), false);
  std::printf("max step of l_cmd - l per 2 ms: exact friction %.3g m, spread reversal %.3g m\n",
              stepped.max_offset_step, smooth.max_offset_step);
  EXPECT_GT(stepped.max_offset_step, 3e-4);
  EXPECT_LT(smooth.max_offset_step, 1e-4);
}

TEST(SetpointIkOnCvodeTwin, HydraulicTwinRunsPlannersEq31WithoutSlackWithinHalfAMillimetre) {
  const Eq31Run run = planners_eq31(hydraulic(3.0), true);
  std::printf("hydraulic twin, planner's eq. 31: max error %.3g m, least tension %.3g N, %zu slack events\n",
              run.max_error, run.min_tension, run.slack.size());
  ASSERT_TRUE(run.all_accepted);
  for (const dynamics::SlackEvent& e : run.slack) ADD_FAILURE() << "cable " << e.cable << " slack event at t = " << e.t;
  EXPECT_GT(run.min_tension, 20.0);  // the rig's 50 N, swung by the platform's tilt (PHYSICS.md §2, §5)
  EXPECT_LT(run.max_error, 5e-4);
}

}  // namespace
}  // namespace tt::ik
