// Physical properties of the twin checked against independent oracles: conservation of energy, the core's
// loaded statics, the closed-form cable tension k D, finite differences, and determinism of a state value.

#include <cmath>
#include <gtest/gtest.h>
#include "tt/core/kinematics.hpp"
#include "tt/core/statics.hpp"
#include "tt/dynamics/simulator.hpp"

namespace tt::dynamics {
namespace {

Model undamped(ActuatorKind kind) {
  Model m{};
  m.mechanism.spring_damping = 0.0;
  m.actuator.kind = kind;
  m.actuator.servo.c_a = 0.0;
  m.integrator.relative_tolerance = 1e-11;
  m.integrator.absolute_tolerance_position = 1e-13;
  m.integrator.absolute_tolerance_velocity = 1e-11;
  return m;
}

// A start away from rest: centroid velocity and spin of the order of the eq. 31 motion.
State kicked_state(const Model& model, const Vec3& r) {
  State s = equilibrium_state(model, r);
  s.v_world = Vec3(0.05, -0.03, 0.02);
  s.omega_body = Vec3(0.3, -0.2, 0.5);
  return s;
}

void expect_energy_conserved(ActuatorKind kind, bool gravity) {
  Model model = undamped(kind);
  model.gravity = gravity;
  Vec3 force;
  const State start = equilibrium_state(model, Vec3(0.05, -0.02, 0.45), &force);
  const Vec3 hold = holding_command(model, start, force);
  State kicked = start;
  kicked.v_world = Vec3(0.05, -0.03, 0.02);
  kicked.omega_body = Vec3(0.3, -0.2, 0.5);
  Simulator sim(model, kicked, CommandSchedule::constant(hold));
  const double e0 = sim.sample().energy;
  double worst = 0.0;
  double moved = 0.0;
  for (int k = 1; k <= 100; ++k) {
    ASSERT_TRUE(sim.advance_to(0.1 * k).ok());
    worst = std::max(worst, std::abs(sim.sample().energy - e0) / std::abs(e0));
    moved = std::max(moved, (sim.state().r_world - start.r_world).norm());
  }
  EXPECT_LT(worst, 1e-6) << "initial energy " << e0;
  // The kick must actually move the platform, or the check above could not fail.
  EXPECT_GT(moved, 1e-3);
}

TEST(Energy, ServoWithoutDampingConservesEnergyOverTenSeconds) { expect_energy_conserved(ActuatorKind::servo, false); }
TEST(Energy, RigidWithoutDampingConservesEnergyOverTenSeconds) { expect_energy_conserved(ActuatorKind::rigid, false); }
TEST(Energy, ServoWithGravityWithoutDampingConservesEnergy) { expect_energy_conserved(ActuatorKind::servo, true); }

TEST(Energy, SpringDampingDissipates) {
  Model model{};
  model.actuator.kind = ActuatorKind::rigid;
  const State start = kicked_state(model, Vec3(0.0, 0.0, 0.4));
  const Vec3 hold = holding_command(model, start, Vec3::Zero());
  Simulator sim(model, start, CommandSchedule::constant(hold));
  double previous = sim.sample().energy;
  for (int k = 1; k <= 20; ++k) {
    ASSERT_TRUE(sim.advance_to(0.1 * k).ok());
    const double e = sim.sample().energy;
    EXPECT_LE(e, previous + 1e-9);
    previous = e;
  }
}

// Gravity on, command held: the platform comes to rest at the core's loaded forward statics.
void expect_settles_at_forward_statics(ActuatorKind kind) {
  Model model{};
  model.actuator.kind = kind;
  model.gravity = true;
  model.payload_mass = 1.5;
  model.mechanism.spring_damping = 40.0;  // the 4-5 Hz modes then decay with a time constant of about 1 s
  // A claim at 1e-6 m needs the integration error well below it.
  model.integrator.relative_tolerance = 1e-9;
  model.integrator.absolute_tolerance_position = 1e-12;
  model.integrator.absolute_tolerance_velocity = 1e-10;
  const Vec3 r0(0.08, -0.05, 0.45);
  const Loading unloaded = inverse_kinematics(model.mechanism, r0);
  State start{};
  start.r_world = r0;
  const Vec3 command = kind == ActuatorKind::servo ? unloaded.length * 1.001 : unloaded.length;
  Simulator sim(model, start, CommandSchedule::constant(command));
  ASSERT_TRUE(sim.advance_to(30.0).ok());
  const Sample s = sim.sample();
  EXPECT_LT(s.v_world.norm(), 1e-6);
  // The rigid actuators hold the command; the servo sits at l = l_cmd - f / k_a.
  const Vec3 lengths = kind == ActuatorKind::rigid ? command : s.length;
  if (kind == ActuatorKind::servo) {
    EXPECT_LT((command - s.length - s.force / model.actuator.servo.k_a).cwiseAbs().maxCoeff(), 1e-9);
  }
  const Wrench load{Vec3(0.0, 0.0, -model.total_mass() * model.gravity_acceleration), Vec3::Zero()};
  const StaticsResult statics = forward_statics(model.mechanism, lengths, load);
  ASSERT_TRUE(statics.converged);
  EXPECT_LT((s.r_world - statics.pose.r_world).norm(), 1e-6);
  const Mat3 A = s.q_world_platform.toRotationMatrix();
  EXPECT_LT((A - statics.pose.A_world_platform).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((s.force - statics.loading.force).cwiseAbs().maxCoeff(), 1e-4);
  // At rest the dynamic cable tensions are the core's static ones.
  EXPECT_LT((s.tension - cable_tensions(model.mechanism, statics.pose, statics.loading.force, load)).cwiseAbs().maxCoeff(),
            1e-4);
  // And it did move: gravity twists and lowers the platform (PHYSICS.md §4).
  EXPECT_GT((s.r_world - r0).norm(), 1e-3);
}

TEST(Statics, RigidWithGravitySettlesAtLoadedForwardStatics) { expect_settles_at_forward_statics(ActuatorKind::rigid); }
TEST(Statics, ServoWithGravitySettlesAtLoadedForwardStatics) { expect_settles_at_forward_statics(ActuatorKind::servo); }

TEST(CableTensions, UnloadedTranslationCarriesKDInEveryCable) {
  Model model{};
  for (const Vec3& r : {Vec3(0.0, 0.0, 0.4), Vec3(0.15, -0.1, 0.6), Vec3(-0.2, 0.05, 0.3)}) {
    const State s = equilibrium_state(model, r);
    const Vec3 force = model.mechanism.k * actuator_lengths(model.mechanism, Pose{r, Mat3::Identity()});
    const Sample out = make_sample(model, s, CommandSample{holding_command(model, s, force)});
    ASSERT_LT((out.force - force).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((out.tension - Vec3::Constant(model.mechanism.k * model.mechanism.D)).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(CableTensions, SlackEventIsFoundWhereTheTensionCrossesZero) {
  // A strong lateral push makes a cable go slack (PHYSICS.md §4: about 90-135 N).
  Model model{};
  model.actuator.kind = ActuatorKind::servo;
  model.pushes.push_back(TimedWrench{Wrench{Vec3(400.0, 0.0, 0.0), Vec3::Zero()}, 0.1, 0.6});
  Vec3 force;
  const State start = equilibrium_state(model, Vec3(0.0, 0.0, 0.4), &force);
  const CommandSchedule hold = CommandSchedule::constant(holding_command(model, start, force));
  Simulator sim(model, start, hold);
  ASSERT_TRUE(sim.advance_to(1.0).ok());
  ASSERT_FALSE(sim.slack_events().empty());
  const SlackEvent first = sim.slack_events().front();
  EXPECT_TRUE(first.slack);
  EXPECT_GE(first.t, 0.1);
  // A second run stopped at the event time sees that cable's tension at zero.
  Simulator probe(model, start, hold);
  ASSERT_TRUE(probe.advance_to(first.t).ok());
  EXPECT_NEAR(probe.sample().tension[first.cable], 0.0, 1e-3);
}

TEST(Simulator, StateValueRestartsTheSameTrajectory) {
  Model model{};
  const State start = kicked_state(model, Vec3(0.0, 0.05, 0.5));
  const CommandSchedule hold = CommandSchedule::constant(holding_command(model, start, Vec3::Constant(80.0)));
  Simulator a(model, start, hold);
  ASSERT_TRUE(a.advance_to(0.5).ok());
  const State snapshot = a.state();
  ASSERT_TRUE(a.advance_to(1.0).ok());
  Simulator b(model, start, hold);
  b.reset(snapshot);
  ASSERT_TRUE(b.advance_to(1.0).ok());
  // Equal within the integration tolerance (the restarted integrator takes other steps).
  EXPECT_LT((a.state().r_world - b.state().r_world).norm(), 1e-7);
}

TEST(Simulator, StepwiseSetCommandMatchesTheEquivalentSchedule) {
  // The DDS twin's path (set the command of the next interval, advance) against one piecewise-linear schedule.
  Model model{};
  const State start = equilibrium_state(model, Vec3(0.0, 0.0, 0.4));
  const Vec3 l0 = holding_command(model, start, model.mechanism.k * actuator_lengths(model.mechanism, Pose{start.r_world, Mat3::Identity()}));
  const Vec3 rate(0.05, -0.02, 0.03);
  std::vector<double> t;
  std::vector<Vec3> l;
  for (int k = 0; k <= 50; ++k) {
    t.push_back(0.01 * k);
    l.push_back(l0 + rate * (0.01 * k) * std::sin(0.2 * k));
  }
  Simulator whole(model, start, CommandSchedule(t, l));
  Simulator stepped(model, start, CommandSchedule::constant(l0));
  for (int k = 0; k < 50; ++k) {
    stepped.set_command(l[k], (l[k + 1] - l[k]) / 0.01);
    ASSERT_TRUE(stepped.advance_to(t[k + 1]).ok());
  }
  ASSERT_TRUE(whole.advance_to(0.5).ok());
  EXPECT_LT((whole.state().r_world - stepped.state().r_world).norm(), 1e-7);
}

TEST(Simulator, RefusesToGoBackInTime) {
  Model model{};
  Simulator sim(model, equilibrium_state(model, Vec3(0.0, 0.0, 0.4)), CommandSchedule::constant(Vec3::Constant(0.79)));
  ASSERT_TRUE(sim.advance_to(0.1).ok());
  EXPECT_EQ(sim.advance_to(0.05).status, AdvanceResult::Status::invalid_request);
}

TEST(Model, InvalidParametersAreRejectedByName) {
  Model model{};
  model.actuator.servo.k_a = -1.0;
  try {
    Simulator sim(model, State{}, CommandSchedule::constant(Vec3::Constant(0.8)));
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("k_a"), std::string::npos);
  }
}

}  // namespace
}  // namespace tt::dynamics
