// SetpointIk driving the project's CVODE twin (tt::dynamics) the way the DDS loop does in sim time: a command per
// 2 ms setpoint, which the twin follows as a ramp l_cmd + rate (t - t_k) until the next one, over two goals.

#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "tt/dynamics/dynamics.hpp"
#include "tt/dynamics/simulator.hpp"
#include "tt/feedforward/setpoint_ik.hpp"

namespace tt::feedforward {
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
  m.twin.actuator.model = dynamics::ActuatorModel::hydraulic;
  m.twin.actuator.hydraulic.no_load_speed = no_load_speed;
  m.ff = paper_servo_model();
  m.ff.actuator = ActuatorKind::hydraulic;
  const dynamics::HydraulicParams& h = m.twin.actuator.hydraulic;
  HydraulicAxis& a = m.ff.hydraulic;
  a.bore_diameter = h.bore_diameter;
  a.rod_diameter = h.rod_diameter;
  a.dead_volume = h.dead_volume;
  a.bulk_modulus = h.bulk_modulus;
  a.supply_pressure = h.supply_pressure;
  a.tank_pressure = h.tank_pressure;
  a.no_load_speed = h.no_load_speed;
  a.spool_time_constant = h.spool_time_constant;
  a.position_gain = h.position_gain;
  a.feedforward_gain = h.feedforward_gain;
  a.viscous_friction = h.viscous_friction;
  a.coulomb_friction = h.coulomb_friction;
  a.coulomb_speed = h.coulomb_speed;
  a.pressure_smoothing = h.pressure_smoothing;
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
  m.twin.actuator.model = dynamics::ActuatorModel::servo;
  m.ff = paper_servo_model();
  m.ff.actuator_stiffness = m.twin.actuator.servo.k_a;
  m.ff.actuator_damping = m.twin.actuator.servo.c_a;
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

}  // namespace
}  // namespace tt::feedforward
