// The hydraulic actuator model: holding, settling at the core's statics, valve and chamber physics.

#include <cmath>
#include <cstdio>
#include <numbers>
#include <gtest/gtest.h>
#include "tt/core/kinematics.hpp"
#include "tt/core/statics.hpp"
#include "tt/core/trajectory.hpp"
#include "tt/dynamics/simulator.hpp"

namespace tt::dynamics {
namespace {

Model hydraulic_model() {
  Model m{};
  m.actuator.kind = ActuatorKind::hydraulic;
  return m;
}

TEST(Hydraulic, ValveCoefficientGivesTheNoLoadSpeed) {
  // Closed form of the unloaded extension with the valve open: flows through both lands, force balance.
  const HydraulicParams h{};
  const double k_v = h.valve_coefficient();
  const double v = h.no_load_speed;
  const double p_a = h.supply_pressure - std::pow(h.area_a() * v / k_v, 2);
  const double p_b = std::pow(h.area_b() * v / k_v, 2);
  EXPECT_NEAR(p_a * h.area_a(), p_b * h.area_b(), 1e-9 * h.supply_pressure * h.area_a());
}

TEST(Hydraulic, EquilibriumPressuresHoldThePlatformAtRest) {
  Model model = hydraulic_model();
  Vec3 force;
  const State start = equilibrium_state(model, Vec3(0.05, 0.02, 0.5), &force);
  Simulator sim(model, start, CommandSchedule::constant(holding_command(model, start, force)));
  ASSERT_TRUE(sim.advance_to(1.0).ok());
  EXPECT_LT((sim.state().r_world - start.r_world).norm(), 1e-9);
  EXPECT_LT((sim.sample().force - force).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(Hydraulic, HeldCommandWithGravitySettlesAtLoadedStaticsWithinServoError) {
  Model model = hydraulic_model();
  model.gravity = true;
  model.payload_mass = 1.0;
  model.mechanism.spring_damping = 40.0;
  // A claim at 1e-6 m needs the integration error well below it.
  model.integrator.relative_tolerance = 1e-9;
  model.integrator.absolute_tolerance_position = 1e-12;
  model.integrator.absolute_tolerance_velocity = 1e-10;
  const Vec3 r0(0.05, -0.08, 0.45);
  State start{};
  start.r_world = r0;
  const Vec3 command = inverse_kinematics(model.mechanism, r0).length;
  // The chambers start out carrying the unloaded forces: gravity then drops the platform onto the oil.
  set_pressures_for_force(model, start, model.mechanism.k * command);
  Simulator sim(model, start, CommandSchedule::constant(command));
  ASSERT_TRUE(sim.advance_to(30.0).ok());
  const Sample s = sim.sample();
  // The position loop holds the commanded lengths (a critically lapped valve leaks nothing at null).
  EXPECT_LT((s.length - command).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT(s.v_world.norm(), 1e-6);
  const Wrench load{Vec3(0.0, 0.0, -model.total_mass() * model.gravity_acceleration), Vec3::Zero()};
  const StaticsResult statics = forward_statics(model.mechanism, s.length, load);
  ASSERT_TRUE(statics.converged);
  EXPECT_LT((s.r_world - statics.pose.r_world).norm(), 1e-6);
  EXPECT_LT((s.force - statics.loading.force).cwiseAbs().maxCoeff(), 1e-3);
  // The pressures carry the static forces: p_A A_A - p_B A_B = f (no motion, so no friction).
  const HydraulicParams& h = model.actuator.hydraulic;
  const Vec3 piston = s.pressure_a * h.area_a() - s.pressure_b * h.area_b();
  EXPECT_LT((piston - statics.loading.force).cwiseAbs().maxCoeff(), 1e-2);
  EXPECT_GT((s.r_world - r0).norm(), 1e-3);  // gravity did move it
}

TEST(Hydraulic, TracksEq31WithinAFewMillimetresOfTheServoModel) {
  // Same commands into the servo and the hydraulic model: both follow the lengths; their lengths agree to
  // the hydraulic loop's tracking error.
  Model model = hydraulic_model();
  const CommandSchedule commands = ik_command_schedule(model.mechanism, [](double t) { return paper_eq31(t, 2.0); });
  Vec3 force;
  const State start = equilibrium_state(model, paper_eq31(0.0, 2.0).position, &force);
  Simulator sim(model, start, commands);
  double worst = 0.0;
  for (int k = 1; k <= 400; ++k) {
    ASSERT_TRUE(sim.advance_to(0.005 * k).ok());
    worst = std::max(worst, (sim.sample().length - commands.at(0.005 * k).length).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 5e-3);
  // Pressures stay between tank and supply away from the stroke ends.
  EXPECT_GE(sim.state().pressure_a.minCoeff(), 0.0);
  EXPECT_LE(sim.state().pressure_a.maxCoeff(), model.actuator.hydraulic.supply_pressure);
}

// The step response of the position loop against its linearisation: with the oil column rigid (three
// orders of magnitude stiffer than anything else) the actuator rate is v_0 x_v and the spool follows
// tau x_v' = K_p e - x_v, so a step is the response of tau s^2 + s + K_p v_0 = 0: w_n^2 = K_p v_0 / tau,
// zeta = 1 / (2 sqrt(tau K_p v_0)) (0.645 with the defaults: 7.0 % overshoot).
TEST(Hydraulic, StepResponseFollowsTheLinearisedPositionLoop) {
  Model model = hydraulic_model();
  model.integrator.relative_tolerance = 1e-9;
  model.integrator.absolute_tolerance_position = 1e-12;
  model.integrator.absolute_tolerance_velocity = 1e-10;
  const HydraulicParams& h = model.actuator.hydraulic;
  Vec3 force;
  const State start = equilibrium_state(model, Vec3(0.0, 0.0, 0.4), &force);
  const Vec3 l0 = holding_command(model, start, force);
  const double step = 0.01;
  Simulator sim(model, start, CommandSchedule({0.0, 0.0}, {l0, l0 + Vec3(step, 0.0, 0.0)}));
  const double dt = 1e-4;
  double t10 = -1.0, t90 = -1.0, peak = 0.0, settled = 0.0;
  for (int n = 1; n <= 3000; ++n) {
    ASSERT_TRUE(sim.advance_to(n * dt).ok());
    const double rise = sim.sample().length[0] - l0[0];
    if (t10 < 0.0 && rise >= 0.1 * step) t10 = n * dt;
    if (t90 < 0.0 && rise >= 0.9 * step) t90 = n * dt;
    peak = std::max(peak, rise);
    if (std::abs(rise - step) > 0.02 * step) settled = n * dt;
  }
  // The second-order response y(t) = 1 - exp(-zeta w t) (cos w_d t + zeta / sqrt(1 - zeta^2) sin w_d t).
  const double w = std::sqrt(h.position_gain * h.no_load_speed / h.spool_time_constant);
  const double zeta = 1.0 / (2.0 * std::sqrt(h.spool_time_constant * h.position_gain * h.no_load_speed));
  const double w_d = w * std::sqrt(1.0 - zeta * zeta);
  auto y = [&](double t) {
    return 1.0 - std::exp(-zeta * w * t) * (std::cos(w_d * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(w_d * t));
  };
  auto first_time_at = [&](double level) {
    double lo = 0.0, hi = std::numbers::pi / w_d;  // y rises monotonically up to its first peak
    for (int k = 0; k < 100; ++k) (y(0.5 * (lo + hi)) < level ? lo : hi) = 0.5 * (lo + hi);
    return lo;
  };
  const double rise_linear = first_time_at(0.9) - first_time_at(0.1);
  const double overshoot_linear = std::exp(-zeta * std::numbers::pi / std::sqrt(1.0 - zeta * zeta));
  std::printf("rise time %.2f ms (linearised %.2f ms), overshoot %.2f %% (%.2f %%), 2 %% settled at %.1f ms\n",
              1e3 * (t90 - t10), 1e3 * rise_linear, 100.0 * (peak - step) / step, 100.0 * overshoot_linear,
              1e3 * settled);
  // The loaded valve (pressure drops of 20-30 bar instead of none) and the oil column move the figures a
  // little: measured 12.9 ms and 6.4 % against 12.7 ms and 7.0 %.
  EXPECT_NEAR(t90 - t10, rise_linear, 0.1 * rise_linear);
  EXPECT_NEAR((peak - step) / step, overshoot_linear, 0.02);
  EXPECT_LT(settled, 0.06);
  // And it holds the step within the servo error (the smoothed Coulomb friction creeps the last micrometre).
  EXPECT_LT(std::abs(sim.sample().length[0] - l0[0] - step), 1e-5);
}

TEST(Hydraulic, EndStopHoldsTheStroke) {
  Model model = hydraulic_model();
  Vec3 force;
  const State start = equilibrium_state(model, Vec3(0.0, 0.0, 0.4), &force);
  // Command far past the longest stroke: the actuators run into their stops.
  Simulator sim(model, start, CommandSchedule({0.0, 0.5}, {holding_command(model, start, force), Vec3::Constant(1.5)}));
  ASSERT_TRUE(sim.advance_to(2.0).ok());
  EXPECT_LT(sim.sample().length.maxCoeff(), model.mechanism.actuator.length_max + 1e-3);
}

}  // namespace
}  // namespace tt::dynamics
