// tt::twin_rig::TwinRig driven directly, without DDS: lockstep against an offline run of the same commands,
// the stroke-end crossing, the command timeout, the sensor noise, and the reset to a given state.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "tt/core/kinematics.hpp"
#include "tt/core/rest.hpp"
#include "tt/dynamics/simulator.hpp"
#include "tt/twin_rig/twin_rig.hpp"

namespace tt::twin_rig {
namespace {

constexpr double kPeriod = 2e-3;  // tt-ik's command period [s]
constexpr std::int64_t kSteadyStart = 1'000'000'000;

std::int64_t to_ns(double t) { return static_cast<std::int64_t>(std::llround(t * 1e9)); }
double max_abs(const Vec3& v) { return v.cwiseAbs().maxCoeff(); }

Config sim_config(ActuatorKind kind = ActuatorKind::servo) {
  Config c;
  c.model.actuator.kind = kind;
  c.time_base = TimeBase::sim;
  c.enabled = true;
  return c;
}

// The twin's start-up: at rest in equilibrium at the start, holding the command that carries it.
struct StartUp {
  dynamics::State state;
  Vec3 hold;
};
StartUp start_up(const Config& c) {
  Vec3 force;
  const dynamics::State s = dynamics::equilibrium_state(c.model, c.start, &force);
  return {s, dynamics::holding_command(c.model, s, force)};
}

// A 2 ms command stream like tt-ik's, from the hold to the lengths of another centroid (smooth blend), each
// command's rate the slope to the next, so that its first-order hold is the piecewise linear command.
std::vector<Command> stream(const Config& c, const Vec3& hold, double t0, double move, const Vec3& r_to) {
  const Vec3 l_to = inverse_kinematics(c.model.mechanism, r_to).length;
  const auto length_at = [&](double t) {
    const double u = std::clamp((t - t0) / move, 0.0, 1.0);
    return Vec3(hold + u * u * (3.0 - 2.0 * u) * (l_to - hold));
  };
  const int n = static_cast<int>(std::lround(move / kPeriod)) + 25;  // 50 ms at rest at the end
  std::vector<Command> out;
  for (int k = 0; k <= n; ++k) {
    const double t = t0 + k * kPeriod;
    const Vec3 rate = k < n ? Vec3((length_at(t + kPeriod) - length_at(t)) / kPeriod) : Vec3::Zero();
    out.push_back({.seq = static_cast<std::uint64_t>(k + 1), .stamp_ns = to_ns(t), .length = length_at(t), .rate = rate});
  }
  return out;
}

// The per-command calls the lockstep claims to make, on a bare simulator: integrate to the stamp (in whole
// nanoseconds, as the stamp says), then hold the command from there.
void offline_step(dynamics::Simulator& sim, const Command& c) {
  ASSERT_TRUE(sim.advance_to(static_cast<double>(c.stamp_ns) * 1e-9).ok());
  sim.set_command(c.length, c.rate);
}

TEST(TwinRig, LockstepStatesEqualAnOfflineRunOfTheSameCommands) {
  for (const ActuatorKind kind : {ActuatorKind::servo, ActuatorKind::hydraulic}) {
    const Config config = sim_config(kind);
    const StartUp start = start_up(config);
    TwinRig rig(config, kSteadyStart);
    dynamics::Simulator offline(config.model, start.state, dynamics::CommandSchedule::constant(start.hold));
    double worst = 0.0;
    int compared = 0;
    for (const Command& c : stream(config, start.hold, 0.1, 0.3, Vec3(0.06, -0.04, 0.55))) {
      const Outcome out = rig.on_command(c, kSteadyStart + c.stamp_ns, 0);
      EXPECT_FALSE(out.fault) << *out.fault;
      EXPECT_TRUE(out.publish) << "sim time: every command's state is published";
      offline_step(offline, c);
      ASSERT_EQ(rig.now_ns(), c.stamp_ns);
      const dynamics::Sample a = rig.truth(), b = offline.sample();
      worst = std::max({worst, max_abs(a.r_world - b.r_world), max_abs(a.length - b.length),
                        max_abs(a.v_world - b.v_world), max_abs(a.force - b.force) * 1e-3});
      ++compared;
      const Report m = rig.measure();
      EXPECT_EQ(m.last_command_seq, c.seq);
      EXPECT_EQ(m.mode, rig::RigMode::enabled) << m.fault_text;
      // No noise configured: the sensors report the truth.
      ASSERT_EQ(m.measured.length, a.length);
    }
    EXPECT_GT(compared, 150);
    // Same calls, same arithmetic: nothing but round-off may separate them.
    EXPECT_LT(worst, 1e-12) << to_string(kind);
    // The motion was real: the centroid moved by centimetres.
    EXPECT_GT((rig.state().r_world - config.start).norm(), 0.03) << to_string(kind);
  }
}

TEST(TwinRig, CommandsAreRefusedUnlessEnabledAndTheRigStillAdvances) {
  Config config = sim_config();
  config.enabled = false;
  TwinRig rig(config, kSteadyStart);
  const Vec3 hold = rig.command().length;
  const Command c{.seq = 1, .stamp_ns = to_ns(0.1), .length = hold + Vec3(0.01, 0.0, 0.0), .rate = Vec3::Zero()};
  const Outcome out = rig.on_command(c, kSteadyStart + c.stamp_ns, 0);
  EXPECT_TRUE(out.publish);
  EXPECT_EQ(rig.now_ns(), c.stamp_ns) << "lockstep: time follows the stamps even while DISABLED";
  EXPECT_EQ(rig.command().length, hold);
  EXPECT_EQ(rig.measure().last_command_seq, 0u);
  EXPECT_FALSE(rig.on_request(rig::Request::enable).refused);
  const Command d{.seq = 2, .stamp_ns = to_ns(0.2), .length = c.length, .rate = Vec3::Zero()};
  (void)rig.on_command(d, kSteadyStart + d.stamp_ns, 0);
  EXPECT_EQ(rig.command().length, d.length);
  EXPECT_EQ(rig.measure().last_command_seq, 2u);
}

// A ramp toward the stroke end whose stream then stops: the twin integrates to the crossing, holds that
// actuator at the stroke end and goes on, instead of ramping the command past the end stop.
TEST(TwinRig, RampIsHeldAtTheStrokeEndItCrosses) {
  const Config config = sim_config();
  const StartUp start = start_up(config);
  TwinRig rig(config, kSteadyStart);
  const ActuatorLimits& lim = config.model.mechanism.actuator;
  Vec3 rate(0.0, 0.0, 0.0);
  rate[0] = 0.2;  // [m/s]
  const Command c{.seq = 1, .stamp_ns = to_ns(0.1), .length = start.hold, .rate = rate};
  const double t_cross = 0.1 + (lim.length_max - start.hold[0]) / rate[0];
  const double t_next = t_cross + 0.5;
  ASSERT_FALSE(rig.on_command(c, kSteadyStart + c.stamp_ns, 0).fault);
  // The next command comes long after the crossing; it holds where it is stamped.
  const Command next{.seq = 2, .stamp_ns = to_ns(t_next), .length = Vec3::Zero(), .rate = Vec3::Zero()};
  Command held = next;
  held.length = start.hold;
  held.length[0] = lim.length_max;
  const Outcome out = rig.on_command(held, kSteadyStart + next.stamp_ns, 0);
  EXPECT_FALSE(out.fault) << *out.fault;
  const Report m = rig.measure();
  EXPECT_EQ(m.faults, 0u) << m.fault_text;
  EXPECT_FALSE(m.clamped);
  // The oracle: the ramp to the crossing, then that actuator held at the stroke end.
  dynamics::Simulator offline(config.model, start.state, dynamics::CommandSchedule::constant(start.hold));
  ASSERT_TRUE(offline.advance_to(0.1).ok());
  offline.set_command(start.hold, rate);
  ASSERT_TRUE(offline.advance_to(t_cross).ok());
  Vec3 at_end = offline.command().length;
  at_end[0] = lim.length_max;
  offline.set_command(at_end, Vec3::Zero());
  ASSERT_TRUE(offline.advance_to(static_cast<double>(next.stamp_ns) * 1e-9).ok());
  EXPECT_LT(max_abs(rig.state().r_world - offline.state().r_world), 1e-9);
  EXPECT_LT(max_abs(m.measured.length - offline.sample().length), 1e-9);
  // The servo settles within its force / k_a (~1 mm at ~100 N) of the stroke end, inside the 1 mm overrun
  // allowance beyond it; a ramp continued for 0.5 s would have gone 0.1 m past.
  EXPECT_LT(m.measured.length[0], lim.length_max + 1e-3);
  EXPECT_GT(m.measured.length[0], lim.length_max - 3e-3);
}

TEST(TwinRig, MovingStreamThatStopsFaultsAtTheTimeoutAndHolds) {
  const Config config = sim_config();
  TwinRig rig(config, kSteadyStart);
  const Vec3 hold = rig.command().length;
  const Command c{.seq = 1, .stamp_ns = to_ns(0.1), .length = hold, .rate = Vec3(0.05, 0.0, 0.0)};
  const std::int64_t received = kSteadyStart + c.stamp_ns;
  ASSERT_FALSE(rig.on_command(c, received, 0).fault);
  // Within the timeout: nothing.
  const Outcome before = rig.watchdog(received + to_ns(0.9 * config.command_timeout));
  EXPECT_FALSE(before.fault);
  EXPECT_EQ(rig.lifecycle().mode(), rig::RigMode::enabled);
  const Outcome after = rig.watchdog(received + to_ns(1.1 * config.command_timeout));
  ASSERT_TRUE(after.fault);
  EXPECT_NE(after.fault->find("no command"), std::string::npos) << *after.fault;
  EXPECT_TRUE(after.publish);
  EXPECT_EQ(rig.lifecycle().mode(), rig::RigMode::fault);
  EXPECT_EQ(rig.lifecycle().faults() & rig::fault::command_timeout, rig::fault::command_timeout);
  EXPECT_EQ(rig.command().rate, Vec3::Zero()) << "holding";
  // A second timeout does not report a new fault (it is the same one).
  EXPECT_FALSE(rig.watchdog(received + to_ns(2.0 * config.command_timeout)).fault);
  // Only a reset leaves FAULT, into DISABLED.
  EXPECT_TRUE(rig.on_request(rig::Request::enable).refused);
  EXPECT_FALSE(rig.on_request(rig::Request::reset).refused);
  EXPECT_EQ(rig.lifecycle().mode(), rig::RigMode::disabled);
}

TEST(TwinRig, StreamThatEndsAtRestIsHeldWithoutAFault) {
  const Config config = sim_config();
  TwinRig rig(config, kSteadyStart);
  const Vec3 hold = rig.command().length;
  // Below rig::kMovingRate: the settling sway of a goal's last command.
  const Command c{.seq = 1, .stamp_ns = to_ns(0.1), .length = hold, .rate = Vec3(1e-3, 0.0, 0.0)};
  const std::int64_t received = kSteadyStart + c.stamp_ns;
  ASSERT_FALSE(rig.on_command(c, received, 0).fault);
  EXPECT_FALSE(rig.watchdog(received + to_ns(1.5 * config.command_timeout)).fault);
  EXPECT_EQ(rig.lifecycle().mode(), rig::RigMode::enabled);
  EXPECT_EQ(rig.command().rate, Vec3::Zero()) << "the residual rate is not ramped on for ever";
}

// Sensor noise: zero-mean normal with the configured standard deviations, one sequence per seed.
TEST(TwinRig, SensorNoiseHasTheConfiguredStatisticsAndFollowsTheSeed) {
  Config config = sim_config();
  config.noise_length = 1e-4;
  config.noise_force = 0.5;
  config.seed = 7;
  TwinRig rig(config, kSteadyStart);
  const dynamics::Sample truth = rig.truth();
  constexpr int kSamples = 4000;
  double sum_l = 0, sum_l2 = 0, sum_f = 0, sum_f2 = 0;
  std::vector<double> first;
  for (int k = 0; k < kSamples; ++k) {
    const Report m = rig.measure();
    for (int i = 0; i < 3; ++i) {
      const double el = m.measured.length[i] - truth.length[i], ef = m.measured.force[i] - truth.force[i];
      sum_l += el;
      sum_l2 += el * el;
      sum_f += ef;
      sum_f2 += ef * ef;
      if (k < 10) first.push_back(el);
    }
  }
  constexpr double n = 3.0 * kSamples;
  // Sampling spreads: sigma / sqrt(n) for the mean, sigma / sqrt(2 n) (0.6 %) for the standard deviation;
  // the bounds are about 5 of those.
  EXPECT_LT(std::abs(sum_l / n), 5.0 * config.noise_length / std::sqrt(n));
  EXPECT_LT(std::abs(sum_f / n), 5.0 * config.noise_force / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sum_l2 / n), config.noise_length, 0.035 * config.noise_length);
  EXPECT_NEAR(std::sqrt(sum_f2 / n), config.noise_force, 0.035 * config.noise_force);

  TwinRig same(config, kSteadyStart);
  config.seed = 8;
  TwinRig other(config, kSteadyStart);
  std::size_t j = 0, equal_other = 0;
  for (int k = 0; k < 10; ++k) {
    const Report a = same.measure(), b = other.measure();
    for (int i = 0; i < 3; ++i, ++j) {
      EXPECT_EQ(a.measured.length[i] - truth.length[i], first[j]);
      if (b.measured.length[i] - truth.length[i] == first[j]) ++equal_other;
    }
  }
  EXPECT_EQ(equal_other, 0u);
}

TEST(TwinRig, HydraulicForceIsTheChamberForceWithoutFriction) {
  const Config config = sim_config(ActuatorKind::hydraulic);
  TwinRig rig(config, kSteadyStart);
  const StartUp start = start_up(config);
  for (const Command& c : stream(config, start.hold, 0.1, 0.2, Vec3(0.05, 0.03, 0.52))) {
    (void)rig.on_command(c, kSteadyStart + c.stamp_ns, 0);
    if (c.seq % 20 != 0) continue;
    const Report m = rig.measure();
    const dynamics::Sample s = rig.truth();
    const HydraulicParams& h = config.model.actuator.hydraulic;
    const Vec3 chamber = s.pressure_a * h.area_a() - s.pressure_b * h.area_b();
    EXPECT_EQ(m.measured.force, chamber);
    EXPECT_EQ(m.pressure_a, s.pressure_a);
  }
}

// The twin reset to a state (here another run's, as shadow mode resets it to the rig's measured one) goes on
// exactly as a fresh simulator started from that state with the same command.
TEST(TwinRig, ResetToAStateThenAdvanceEqualsAFreshSimulatorFromThatState) {
  const Config config = sim_config();
  const StartUp start = start_up(config);
  const std::vector<Command> commands = stream(config, start.hold, 0.1, 0.3, Vec3(0.06, -0.04, 0.55));
  const std::size_t half = commands.size() / 2;
  const auto run = [&](TwinRig& rig, std::size_t from, std::size_t to) {
    for (std::size_t k = from; k < to; ++k) {
      const Outcome out = rig.on_command(commands[k], kSteadyStart + commands[k].stamp_ns, 0);
      ASSERT_FALSE(out.fault) << *out.fault;
    }
  };
  // The state to reset to: mid-motion, as the rig measured it, here off the twin's own by a push of 2 cm/s
  // and 0.1 rad/s (what a shadow twin sees when the rig departs from its prediction).
  TwinRig rig(config, kSteadyStart);
  run(rig, 0, half);
  dynamics::State measured = rig.state();
  ASSERT_GT(measured.v_world.norm(), 0.01) << "a state in motion";
  measured.v_world += Vec3(0.02, 0.0, 0.0);
  measured.omega_body += Vec3(0.0, 0.1, 0.0);
  const dynamics::CommandSample held = rig.command();
  rig.reset(measured);
  EXPECT_EQ(rig.now_ns(), to_ns(measured.t));
  EXPECT_EQ(rig.state().v_world, measured.v_world);
  EXPECT_EQ(rig.command().length, held.length) << "the command goes on from the reset";
  EXPECT_EQ(rig.command().rate, held.rate);

  dynamics::Simulator fresh(config.model, measured, dynamics::CommandSchedule::constant(held.length));
  fresh.set_command(held.length, held.rate);
  double worst = 0.0, departed = 0.0;
  TwinRig undisturbed(config, kSteadyStart);
  run(undisturbed, 0, half);
  for (std::size_t k = half; k < commands.size(); ++k) {
    run(rig, k, k + 1);
    run(undisturbed, k, k + 1);
    offline_step(fresh, commands[k]);
    const dynamics::Sample a = rig.truth(), b = fresh.sample();
    worst = std::max({worst, max_abs(a.r_world - b.r_world), max_abs(a.v_world - b.v_world),
                      max_abs(a.omega_body - b.omega_body), max_abs(a.length - b.length)});
    departed = std::max(departed, max_abs(a.r_world - undisturbed.truth().r_world));
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_GT(departed, 1e-4) << "the push was real: the reset run departs from the undisturbed one";

  // A reset to the state it already has goes on as if nothing happened, within the integrator's tolerance
  // (the CVODE history differs: it restarted).
  TwinRig again(config, kSteadyStart), never(config, kSteadyStart);
  run(again, 0, half);
  run(never, 0, half);
  again.reset(again.state());
  run(again, half, commands.size());
  run(never, half, commands.size());
  EXPECT_LT(max_abs(again.state().r_world - never.state().r_world), 1e-8);

  dynamics::State bad = measured;
  bad.v_world.x() = std::nan("");
  EXPECT_THROW(rig.reset(bad), std::invalid_argument);
}

// Sim time: only commands move the twin's clock, so nothing would run its estimator between goals, and a fresh
// (or restarted) estimator reports the quasi-static pose, whose velocity is not estimated (the planner refuses
// goals on it). start() and settle_held_plant() run it to the dynamic estimate.
TEST(TwinRig, StartRunsTheEstimatorToTheDynamicEstimateWithoutMovingTheClock) {
  Config config = sim_config();
  config.noise_length = 1e-5;
  config.noise_force = 0.1;
  TwinRig cold(config, kSteadyStart);
  EXPECT_EQ(cold.measure().estimate.kind, estimation::EstimateKind::quasi_static) << "a fresh estimator";
  TwinRig rig(config, kSteadyStart);
  const Outcome out = rig.start();
  EXPECT_TRUE(out.publish);
  ASSERT_EQ(out.notes.size(), 1u);
  EXPECT_NE(out.notes[0].text.find("converged after"), std::string::npos) << out.notes[0].text;
  EXPECT_EQ(rig.now_ns(), 0) << "the clock did not move";
  double position_error = 0.0, speed = 0.0;
  for (int k = 0; k < 10; ++k) {  // repeated reports at the same instant (the sim-time heartbeat)
    const Report r = rig.measure();
    ASSERT_EQ(r.estimate.kind, estimation::EstimateKind::dynamic) << estimation::to_string(r.estimate.reason);
    position_error = std::max(position_error, (r.estimate.r_world - rig.truth().r_world).norm());
    speed = std::max(speed, r.estimate.v_world.norm());
  }
  RecordProperty("position_error_m", std::to_string(position_error));
  RecordProperty("speed_m_s", std::to_string(speed));
  // Measured 1.6e-5 m and 2.4e-4 m/s; bounds 5x (the estimate at rest: tests/estimation).
  EXPECT_LT(position_error, 1e-4);
  EXPECT_LT(speed, 1.2e-3);
}

TEST(TwinRig, AFaultMidMotionSettlesThePlantAndRunsTheEstimatorOnBeforeTheNextReport) {
  Config config = sim_config();
  config.noise_length = 1e-5;
  config.noise_force = 0.1;
  TwinRig rig(config, kSteadyStart);
  (void)rig.start();
  const StartUp start = start_up(config);
  const std::vector<Command> commands = stream(config, start.hold, 0.1, 0.3, Vec3(0.06, -0.04, 0.55));
  for (std::size_t k = 0; k < commands.size() / 2; ++k)
    ASSERT_FALSE(rig.on_command(commands[k], kSteadyStart + commands[k].stamp_ns, 0).fault);
  ASSERT_GT(rig.truth().v_world.norm(), 0.05) << "caught mid-motion";
  const double t_fault = rig.state().t;
  const Outcome out = rig.watchdog(rig.last_command_steady_ns() + to_ns(2.0 * config.command_timeout));
  ASSERT_TRUE(out.fault);
  ASSERT_TRUE(out.settle);
  EXPECT_EQ(rig.state().t, t_fault) << "the settling waits for the process to publish the fault first";

  const Settling s = rig.settle_held_plant();
  RecordProperty("settling_s", std::to_string(s.duration));
  RecordProperty("estimator_s", std::to_string(s.estimator_time));
  EXPECT_GT(s.duration, 1.0);
  EXPECT_NEAR(rig.state().t - t_fault, s.duration + s.estimator_time, 1e-9);
  const dynamics::Sample truth = rig.truth();
  EXPECT_LT(truth.v_world.norm(), RestThresholds{}.speed / 4);
  EXPECT_LT(truth.omega_body.norm(), RestThresholds{}.angular_speed / 4);
  EXPECT_TRUE(s.estimator_converged);
  const Report r = rig.measure();
  EXPECT_EQ(r.mode, rig::RigMode::fault);
  ASSERT_EQ(r.estimate.kind, estimation::EstimateKind::dynamic);
  EXPECT_LT(r.estimate.v_world.norm(), RestThresholds{}.speed);
  EXPECT_LT(r.estimate.omega_body.norm(), RestThresholds{}.angular_speed);
  EXPECT_EQ(rig.command().rate, Vec3::Zero()) << "holding";
}

TEST(TwinRig, WallTimeTicksIntegrateToTheSteadyClockAlongTheFollowersTarget) {
  Config config = sim_config();
  config.time_base = TimeBase::wall;
  TwinRig rig(config, kSteadyStart);
  EXPECT_TRUE(rig.start().notes.empty()) << "wall time: the estimator runs on the ticks";
  Vec3 target = rig.command().length;
  target[0] += 5e-3;
  const Command c{.seq = 1, .stamp_ns = 0, .length = target, .rate = Vec3::Zero()};
  const Outcome first = rig.tick(kSteadyStart + to_ns(0.1));
  EXPECT_TRUE(first.publish);
  ASSERT_FALSE(rig.on_command(c, kSteadyStart + to_ns(0.1), 0).publish) << "wall time: the tick publishes";
  int ticks = 0;
  for (double t = 0.102; t <= 1.0 + 1e-9; t += 2e-3, ++ticks) {
    const Outcome out = rig.tick(kSteadyStart + to_ns(t));
    ASSERT_FALSE(out.fault) << *out.fault;
  }
  EXPECT_GT(ticks, 400);
  EXPECT_EQ(rig.now_ns(), kSteadyStart + to_ns(1.0));
  EXPECT_LT(max_abs(rig.command().length - target), 1e-12) << "the command reached the follower's target";
  // The servo carries its force on its own spring: the length sits force / k_a short of the command.
  const dynamics::Sample s = rig.truth();
  EXPECT_LT(max_abs(s.length - (target - s.force / config.model.actuator.servo.k_a)), 1e-5);
  EXPECT_EQ(rig.measure().last_command_seq, 1u);
}

TEST(TwinRig, CommandStampedFarAheadIsRefusedWithoutIntegrating) {
  const Config config = sim_config();
  TwinRig rig(config, kSteadyStart);
  const Command c{.seq = 1, .stamp_ns = to_ns(config.max_lockstep_jump + 1.0), .length = rig.command().length,
                  .rate = Vec3::Zero()};
  const Outcome out = rig.on_command(c, kSteadyStart, 0);
  EXPECT_TRUE(out.publish);
  EXPECT_EQ(rig.now_ns(), 0);
  EXPECT_EQ(rig.measure().last_command_seq, 0u);
}

TEST(TwinRig, InvalidConfigurationIsRefused) {
  Config config = sim_config();
  config.noise_length = -1.0;
  EXPECT_THROW(TwinRig(config, 0), std::invalid_argument);
  config = sim_config();
  config.command_timeout = 0.0;
  EXPECT_THROW(TwinRig(config, 0), std::invalid_argument);
  config = sim_config();
  config.model.actuator.servo.k_a = -1.0;
  EXPECT_THROW(TwinRig(config, 0), std::invalid_argument);
}

}  // namespace
}  // namespace tt::twin_rig
