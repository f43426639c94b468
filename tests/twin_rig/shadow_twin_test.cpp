// tt::twin_rig::ShadowTwin against rigs it must predict (a twin rig with the same model, sensor noise and its
// own estimator) and rigs it must not follow (a plant whose spring broke, an ideal estimate of it).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "tt/core/kinematics.hpp"
#include "tt/dynamics/simulator.hpp"
#include "tt/twin_rig/shadow_twin.hpp"
#include "tt/twin_rig/twin_rig.hpp"

namespace tt::twin_rig {
namespace {

constexpr double kPeriod = 2e-3;  // tt-ik's command period [s]

std::int64_t to_ns(double t) { return static_cast<std::int64_t>(std::llround(t * 1e9)); }
double max_abs(const Vec3& v) { return v.cwiseAbs().maxCoeff(); }

// Commands every 2 ms through a few smooth moves between centroids (each rate the slope to the next command).
std::vector<Command> moves(const Mechanism& mechanism, const Vec3& hold, double t0) {
  const std::vector<Vec3> to = {{0.06, -0.04, 0.55}, {-0.05, 0.05, 0.45}, {0.0, 0.07, 0.52}, {0.0, 0.0, 0.5}};
  const double move = 0.4;
  std::vector<Vec3> knots = {hold};
  for (const Vec3& r : to) knots.push_back(inverse_kinematics(mechanism, r).length);
  const auto length_at = [&](double t) {
    const double s = std::max(0.0, (t - t0) / move);
    const std::size_t k = std::min(static_cast<std::size_t>(s), knots.size() - 2);
    const double u = std::clamp(s - static_cast<double>(k), 0.0, 1.0);
    return Vec3(knots[k] + u * u * (3.0 - 2.0 * u) * (knots[k + 1] - knots[k]));
  };
  std::vector<Command> out;
  const int n = static_cast<int>(std::lround((move * static_cast<double>(to.size()) + 0.2) / kPeriod));
  for (int k = 0; k <= n; ++k) {
    const double t = t0 + k * kPeriod;
    out.push_back({.seq = static_cast<std::uint64_t>(k + 1),
                   .stamp_ns = to_ns(t),
                   .length = length_at(t),
                   .rate = (length_at(t + kPeriod) - length_at(t)) / kPeriod});
  }
  return out;
}

RigMeasurement measurement_of(const Report& r, std::int64_t stamp_ns) {
  return {.stamp_ns = stamp_ns,
          .measured = r.measured,
          .pressure_a = r.pressure_a,
          .pressure_b = r.pressure_b,
          .estimate = r.estimate,
          .enabled = r.mode == rig::RigMode::enabled,
          .last_command_seq = r.last_command_seq};
}

struct Residuals {
  double length{0.0};
  double force{0.0};
  int samples{0};
};

// A twin rig in lockstep as the rig, its sensors noisy and its pose from its own estimator; the shadow runs the
// same model on the same commands and the rig's reports. The noise-free prediction's error is what the noise
// and the resets to an estimated state leave.
Residuals healthy_run(ActuatorKind kind, double resync_period) {
  Config rc;
  rc.model.actuator.kind = kind;
  rc.time_base = TimeBase::sim;
  rc.enabled = true;
  rc.noise_length = 1e-5;
  rc.noise_force = 0.5;
  TwinRig rig(rc, 0);
  (void)rig.start();
  ShadowTwin shadow({.model = rc.model, .resync_period = resync_period});
  EXPECT_FALSE(shadow.on_measurement(measurement_of(rig.measure(), rig.now_ns()))) << "the first one starts it";
  EXPECT_TRUE(shadow.started());
  Residuals worst;
  for (const Command& c : moves(rc.model.mechanism, rig.command().length, 0.1)) {
    shadow.on_command(c);
    EXPECT_FALSE(rig.on_command(c, c.stamp_ns, 0).fault);
    const Report r = rig.measure();
    const std::optional<Prediction> p = shadow.on_measurement(measurement_of(r, rig.now_ns()));
    if (!p) {
      ADD_FAILURE() << "no prediction at " << r.t << " s";
      continue;
    }
    EXPECT_EQ(p->stamp_ns, rig.now_ns());
    EXPECT_EQ(p->last_command_seq, c.seq);
    worst.length = std::max(worst.length, max_abs(r.measured.length - p->predicted.length));
    worst.force = std::max(worst.force, max_abs(r.measured.force - p->predicted.force));
    ++worst.samples;
  }
  EXPECT_EQ(shadow.restarts(), 0U) << shadow.failure();
  return worst;
}

TEST(ShadowTwin, PredictsAHealthyRigToItsSensorNoiseAndDoesNotDrift) {
  for (const ActuatorKind kind : {ActuatorKind::servo, ActuatorKind::hydraulic}) {
    for (const double resync : {0.0, 0.25}) {
      const Residuals r = healthy_run(kind, resync);
      std::printf("%s, resync %.2f s: worst |length residual| %.3g m, |force residual| %.3g N over %d samples\n",
                  to_string(kind).c_str(), resync, r.length, r.force, r.samples);
      ASSERT_GT(r.samples, 800);
      // Noise of 1e-5 m and 0.5 N standard deviation over 3 x 900 samples reaches about 4 sigma (measured 4.2e-5 m,
      // 1.8 N on the servo). The hydraulic forces also carry what the reset cannot know: the spool, and the
      // pressures' response to the estimate's orientation error (measured 6.2 to 7.6 N).
      EXPECT_LT(r.length, 8e-5) << to_string(kind) << " resync " << resync;
      EXPECT_LT(r.force, kind == ActuatorKind::hydraulic ? 15.0 : 4.0) << to_string(kind) << " resync " << resync;
    }
  }
}

// A plant whose spring 0 broke at t = 0 in the healthy equilibrium, sensed without noise and estimated ideally
// (its true pose): the shadow, reset to it every window, shows the missing spring again in every window.
TEST(ShadowTwin, ABrokenSpringShowsInEveryWindowInsteadOfBeingFollowed) {
  dynamics::Model nominal;
  nominal.actuator.kind = ActuatorKind::servo;
  dynamics::Model broken = nominal;
  broken.spring_stiffness_scale[0] = 0.0;
  Vec3 force;
  const dynamics::State s0 = dynamics::equilibrium_state(nominal, Vec3(0.0, 0.0, 0.5), &force);
  dynamics::Simulator plant(broken, s0, dynamics::CommandSchedule::constant(dynamics::holding_command(nominal, s0, force)));
  const double resync = 0.1;
  ShadowTwin shadow({.model = nominal, .resync_period = resync});
  const auto measure = [&] {
    const dynamics::Sample s = plant.sample();
    estimation::Estimate e;
    e.kind = estimation::EstimateKind::dynamic;
    e.r_world = s.r_world;
    e.q_world_platform = s.q_world_platform;
    e.v_world = s.v_world;
    e.omega_body = s.omega_body;
    return RigMeasurement{.stamp_ns = to_ns(s.t), .measured = sensed(broken, s), .estimate = e, .enabled = true};
  };
  EXPECT_FALSE(shadow.on_measurement(measure()));
  double first_over = -1.0;
  std::vector<double> window_worst;
  double worst = 0.0;
  const double bound = 5.0;  // [N]: ten times the force noise of the healthy test
  for (int k = 1; k <= 1000; ++k) {
    ASSERT_TRUE(plant.advance_to(k * 1e-3).ok());
    const RigMeasurement m = measure();
    const std::optional<Prediction> p = shadow.on_measurement(m);
    ASSERT_TRUE(p);
    const double r = max_abs(m.measured.force - p->predicted.force);
    worst = std::max(worst, r);
    if (first_over < 0 && r > bound) first_over = k * 1e-3;
    if (p->resynced) {
      window_worst.push_back(worst);
      worst = 0.0;
    }
  }
  std::printf("broken spring: force residual over %.0f N after %.3f s; worst per %.1f s window:", bound, first_over, resync);
  for (const double w : window_worst) std::printf(" %.1f", w);
  std::printf(" N\n");
  EXPECT_GT(first_over, 0.0);
  EXPECT_LT(first_over, 0.02) << "a broken spring shows within 20 ms";
  ASSERT_GE(window_worst.size(), 9U);
  for (std::size_t w = 1; w < window_worst.size(); ++w) EXPECT_GT(window_worst[w], bound) << "window " << w;
  EXPECT_EQ(shadow.resyncs(), window_worst.size() + 1);
}

TEST(ShadowTwin, StartsOnAPoseIgnoresStaleMeasurementsAndDropsCommandsTheRigRefused) {
  dynamics::Model model;
  Vec3 force;
  const dynamics::State s0 = dynamics::equilibrium_state(model, Vec3(0.0, 0.0, 0.5), &force);
  const dynamics::Sample sample = dynamics::make_sample(model, s0, {.length = dynamics::holding_command(model, s0, force)});
  RigMeasurement m{.stamp_ns = 1'000'000, .measured = sensed(model, sample), .estimate = {}, .enabled = false};
  ShadowTwin shadow({.model = model, .resync_period = 0.0});
  EXPECT_FALSE(shadow.on_measurement(m));
  EXPECT_FALSE(shadow.started()) << "no pose to start from";
  m.estimate.kind = estimation::EstimateKind::quasi_static;
  m.estimate.r_world = s0.r_world;
  m.estimate.q_world_platform = s0.q_world_platform;
  EXPECT_FALSE(shadow.on_measurement(m));
  EXPECT_TRUE(shadow.started());
  EXPECT_FALSE(shadow.on_measurement(m)) << "the same stamp again";
  // A disabled rig refuses this command: the shadow holds.
  shadow.on_command({.seq = 7, .stamp_ns = m.stamp_ns + 1'000'000, .length = sample.length + Vec3::Constant(0.05)});
  m.stamp_ns += 50'000'000;
  const std::optional<Prediction> p = shadow.on_measurement(m);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->last_command_seq, 0U);
  EXPECT_LT(max_abs(p->predicted.length - sample.length), 1e-6);
  shadow.on_command({.seq = 8, .stamp_ns = m.stamp_ns, .length = Vec3::Constant(std::nan(""))});
  EXPECT_EQ(shadow.dropped_commands(), 1U);
  EXPECT_THROW(ShadowTwin({.model = model, .resync_period = -1.0}), std::invalid_argument);
}

// The rig's own sequence numbers say when a command took effect: a command the rig reports applying only 30 ms
// after its stamp (it came late) takes effect then in the shadow too, along its ramp from its stamp; and a
// stream that stops holds its last ramp at stamp + command timeout, as the rig's follower does.
TEST(ShadowTwin, AppliesCommandsWhenTheRigSaysItDidAndHoldsAStoppedStreamAfterTheTimeout) {
  dynamics::Model model;
  Vec3 force;
  const dynamics::State s0 = dynamics::equilibrium_state(model, Vec3(0.0, 0.0, 0.5), &force);
  const Vec3 hold = dynamics::holding_command(model, s0, force);
  const dynamics::Sample sample = dynamics::make_sample(model, s0, {.length = hold});
  estimation::Estimate e;
  e.kind = estimation::EstimateKind::dynamic;
  e.r_world = s0.r_world;
  e.q_world_platform = s0.q_world_platform;
  RigMeasurement m{.stamp_ns = 0, .measured = sensed(model, sample), .estimate = e, .enabled = true, .last_command_seq = 0};
  ShadowTwin shadow({.model = model, .resync_period = 0.0, .command_timeout = 0.2});
  EXPECT_FALSE(shadow.on_measurement(m));
  const Vec3 rate = Vec3::Constant(0.01);
  shadow.on_command({.seq = 1, .stamp_ns = 5'000'000, .length = hold, .rate = Vec3::Zero()});
  shadow.on_command({.seq = 2, .stamp_ns = 10'000'000, .length = hold, .rate = rate});
  const auto at = [&](std::int64_t stamp_ns, std::uint64_t seq) {
    m.stamp_ns = stamp_ns;
    m.last_command_seq = seq;
    const std::optional<Prediction> p = shadow.on_measurement(m);
    EXPECT_TRUE(p);
    return p ? p->plant.command : dynamics::CommandSample{};
  };
  EXPECT_LT(max_abs(at(20'000'000, 1).length - hold), 1e-12) << "seq 2 not applied yet by the rig: the shadow holds";
  const dynamics::CommandSample late = at(40'000'000, 2);
  EXPECT_LT(max_abs(late.length - (hold + rate * 0.030)), 1e-9) << "applied at 40 ms along its ramp from 10 ms";
  EXPECT_EQ(late.rate, rate);
  EXPECT_LT(max_abs(at(200'000'000, 2).length - (hold + rate * 0.190)), 1e-9);
  const dynamics::CommandSample held = at(500'000'000, 2);
  EXPECT_LT(max_abs(held.length - (hold + rate * 0.200)), 1e-9) << "held at stamp + timeout";
  EXPECT_EQ(held.rate, Vec3::Zero());
  EXPECT_LT(max_abs(at(900'000'000, 2).length - (hold + rate * 0.200)), 1e-9);
}

}  // namespace
}  // namespace tt::twin_rig
