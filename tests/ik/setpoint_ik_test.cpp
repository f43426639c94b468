// The per-setpoint logic of tt-ik (SetpointIk): a stream of setpoints through it drives the test's independent
// servo plant onto the path; restarts happen where the contract says; every limit is refused with its reason;
// no accepted command is outside the rig's limits; acceptances are reported sparsely, rejections always.

#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "servo_plant.hpp"
#include "tt/core/kinematics.hpp"
#include "tt/ik/setpoint_ik.hpp"

namespace tt::ik {

using namespace tt::feedforward;

namespace {

constexpr std::int64_t kPeriodNs = 2'000'000;                 // 500 Hz
constexpr std::int64_t kEpochNs = 1'700'000'000'000'000'000;  // a wall-clock stamp, as in a deployment

// Minimum-jerk move from rest at r0 to rest at r1 over `duration`, then holding: C2, so it starts at rest.
CentroidSample move(const Vec3& r0, const Vec3& r1, double duration, double t) {
  const double u = std::clamp(t / duration, 0.0, 1.0);
  const double s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
  const double ds = (t >= 0.0 && t <= duration) ? 30.0 * u * u * (1.0 - u) * (1.0 - u) / duration : 0.0;
  const double dds = (t >= 0.0 && t <= duration) ? 60.0 * u * (1.0 - 3.0 * u + 2.0 * u * u) / (duration * duration) : 0.0;
  return {r0 + s * (r1 - r0), ds * (r1 - r0), dds * (r1 - r0)};
}

SetpointInput at(std::int64_t stamp_ns, const CentroidSample& c, std::string_view goal = "g") {
  return {.goal_id = goal, .stamp_ns = stamp_ns, .centroid = c, .payload_mass = 0.0};
}

CentroidSample rest(const Vec3& r) { return {r, Vec3::Zero(), Vec3::Zero()}; }

const Vec3 kHome{0.0, 0.0, 0.5};

TEST(SetpointIk, StreamOfSetpointsDrivesAnIndependentServoPlantOntoThePath) {
  // The plant (servo_plant.hpp, no code shared with the feed-forward) starts at rest at the first setpoint, as
  // equilibrium_state() assumes, and interpolates the commands by cubic Hermite between setpoints.
  SetpointIk ik{paper_servo_model()};
  const Vec3 r1{0.15, -0.1, 0.62};
  const double duration = 0.6;
  tt::test::PlantParams plant;
  tt::test::PlantState s;
  s.r = kHome;
  SetpointAnswer a0 = ik.on_setpoint(at(kEpochNs, rest(kHome)));
  ASSERT_TRUE(a0.accepted()) << a0.reason_text;
  EXPECT_TRUE(a0.restarted);
  double max_error = 0.0;
  constexpr int kSub = 20;
  for (int k = 1; k <= 500; ++k) {
    const double t = k * 2e-3;
    const SetpointAnswer a1 = ik.on_setpoint(at(kEpochNs + k * kPeriodNs, move(kHome, r1, duration, t)));
    ASSERT_TRUE(a1.accepted()) << k << ": " << a1.reason_text;
    ASSERT_FALSE(a1.restarted) << k;
    const IkCommand& c0 = *a0.command;
    const IkCommand& c1 = *a1.command;
    const double H = 2e-3;
    const auto l_cmd = [&](double tau) {
      const double u = tau / H;
      const double h00 = 2 * u * u * u - 3 * u * u + 1, h10 = u * u * u - 2 * u * u + u;
      const double h01 = -2 * u * u * u + 3 * u * u, h11 = u * u * u - u * u;
      return Vec3(h00 * c0.length_commanded + h10 * H * c0.length_rate_commanded + h01 * c1.length_commanded +
                  h11 * H * c1.length_rate_commanded);
    };
    const double h = H / kSub;
    for (int j = 0; j < kSub; ++j)
      s = tt::test::plant_step(plant, s, h, l_cmd(j * h), l_cmd((j + 0.5) * h), l_cmd((j + 1) * h));
    max_error = std::max(max_error, (s.r - move(kHome, r1, duration, t).position).norm());
    a0 = a1;
  }
  EXPECT_LT(max_error, 1e-6) << "max centroid error " << max_error << " m";
}

TEST(SetpointIk, AnswersDependOnStampDifferencesNotOnTheEpoch) {
  SetpointIk near_zero{paper_servo_model()};
  SetpointIk at_epoch{paper_servo_model()};
  const Vec3 r1{-0.1, 0.2, 0.45};
  for (int k = 0; k <= 200; ++k) {
    const CentroidSample c = move(kHome, r1, 0.6, k * 2e-3);
    const SetpointAnswer a = near_zero.on_setpoint(at(k * kPeriodNs, c));
    const SetpointAnswer b = at_epoch.on_setpoint(at(kEpochNs + k * kPeriodNs, c));
    ASSERT_TRUE(a.accepted() && b.accepted()) << k << ": " << a.reason_text << " / " << b.reason_text;
    EXPECT_LT((a.command->length_commanded - b.command->length_commanded).norm(), 1e-12) << k;
    EXPECT_LT((a.command->force_feedforward - b.command->force_feedforward).norm(), 1e-9) << k;
  }
}

TEST(SetpointIk, RestartsAtRestOnNewGoalBackwardStampLongGapAndPayloadChange) {
  SetpointIk ik{paper_servo_model(), {.max_gap = 0.01}};
  std::int64_t t = kEpochNs;
  EXPECT_TRUE(ik.on_setpoint(at(t, rest(kHome))).restarted);
  EXPECT_FALSE(ik.on_setpoint(at(t += kPeriodNs, rest(kHome))).restarted);
  const SetpointAnswer next_goal = ik.on_setpoint(at(t += kPeriodNs, rest(kHome), "other"));
  EXPECT_FALSE(next_goal.restarted) << "a new goal without a gap continues the motion";
  EXPECT_TRUE(next_goal.first_of_goal);
  EXPECT_TRUE(next_goal.report);
  EXPECT_FALSE(ik.on_setpoint(at(t += kPeriodNs, rest(kHome), "other")).restarted);
  EXPECT_TRUE(ik.on_setpoint(at(t - 5 * kPeriodNs, rest(kHome), "other")).restarted) << "stamp backwards";
  t -= 5 * kPeriodNs;
  EXPECT_FALSE(ik.on_setpoint(at(t += 5 * kPeriodNs, rest(kHome), "other")).restarted) << "10 ms is no gap yet";
  EXPECT_TRUE(ik.on_setpoint(at(t += 6 * kPeriodNs, rest(kHome), "other")).restarted) << "12 ms gap";
  SetpointInput heavier = at(t += kPeriodNs, rest(kHome), "other");
  heavier.payload_mass = 0.5;
  EXPECT_TRUE(ik.on_setpoint(heavier).restarted) << "payload changed";
  SetpointIk strict{paper_servo_model(), {.continue_across_goals = false}};
  EXPECT_TRUE(strict.on_setpoint(at(kEpochNs, rest(kHome))).restarted);
  EXPECT_TRUE(strict.on_setpoint(at(kEpochNs + kPeriodNs, rest(kHome), "other")).restarted) << "new goal id";
}

TEST(SetpointIk, ARepeatedSetpointMidMotionGetsTheSameCommandAndLeavesTheStreamAsWithoutIt) {
  // The planner re-sends a setpoint whose state has not come back (sim time). The oracle is a second SetpointIk
  // fed the same stream without the repeats.
  SetpointIk with_repeats{paper_servo_model()};
  SetpointIk without{paper_servo_model()};
  const Vec3 r1{0.15, -0.1, 0.62};
  for (int k = 0; k <= 300; ++k) {
    const SetpointInput sp = at(kEpochNs + k * kPeriodNs, move(kHome, r1, 0.6, k * 2e-3));
    const SetpointAnswer a = with_repeats.on_setpoint(sp);
    const SetpointAnswer b = without.on_setpoint(sp);
    ASSERT_TRUE(a.accepted() && b.accepted()) << k << ": " << a.reason_text << b.reason_text;
    ASSERT_LT((a.command->length_commanded - b.command->length_commanded).norm(), 1e-12) << k;
    ASSERT_LT((a.command->length_rate_commanded - b.command->length_rate_commanded).norm(), 1e-12) << k;
    if (k % 50 == 25) {  // mid-motion: the centroid moves at up to 0.4 m/s here
      for (int repeat = 0; repeat < 3; ++repeat) {
        const SetpointAnswer r = with_repeats.on_setpoint(sp);
        ASSERT_TRUE(r.accepted()) << k << ": " << r.reason_text;
        EXPECT_TRUE(r.repeated);
        EXPECT_FALSE(r.restarted);
        EXPECT_FALSE(r.report);
        EXPECT_EQ(r.command->length_commanded, a.command->length_commanded);
        EXPECT_EQ(r.command->length_rate_commanded, a.command->length_rate_commanded);
        EXPECT_EQ(r.command->force_feedforward, a.command->force_feedforward);
      }
    }
  }
}

// A horizontal circle of radius 0.15 m at z = 0.5 m, period 1 s, its phase ramped up over the first second.
CentroidSample circle(double t) {
  constexpr double kRadius = 0.15, kOmega = 2.0 * std::numbers::pi, kRamp = 1.0;
  const double phi = t < kRamp ? kOmega * t * t / (2.0 * kRamp) : kOmega * (t - kRamp / 2.0);
  const double dphi = t < kRamp ? kOmega * t / kRamp : kOmega;
  const double ddphi = t < kRamp ? kOmega / kRamp : 0.0;
  const Vec3 radial{std::cos(phi), std::sin(phi), 0.0}, tangent{-std::sin(phi), std::cos(phi), 0.0};
  return {kHome + kRadius * radial, kRadius * dphi * tangent,
          kRadius * (ddphi * tangent - dphi * dphi * radial)};
}

TEST(SetpointIk, AStreamThatLosesSetpointsMidMotionContinuesCloseToTheUnbrokenOne) {
  // Under load (wall time) or on a lossy link setpoints go missing for tens of milliseconds mid-motion. The
  // default max_gap integrates the orientation across such a gap; the oracle is the unbroken stream. A restart
  // at rest there (max_gap 10 ms) leaves the orientation oscillation uncompensated: it must differ visibly.
  struct Case {
    int lost;          // setpoints lost at full speed
    double bound;      // on the commanded lengths' distance from the unbroken stream's [m]
  };
  for (const Case c : {Case{40, 1e-6}, Case{100, 1e-4}}) {
    SetpointIk unbroken{paper_servo_model()};
    SetpointIk broken{paper_servo_model()};
    SetpointIk restarting{paper_servo_model(), {.max_gap = 0.01}};
    double worst_continued = 0.0, worst_restarted = 0.0;
    for (int k = 0; k <= 2500; ++k) {
      const SetpointInput sp = at(kEpochNs + k * kPeriodNs, circle(k * 2e-3));
      const SetpointAnswer u = unbroken.on_setpoint(sp);
      ASSERT_TRUE(u.accepted()) << k << ": " << u.reason_text;
      if (k > 1500 && k <= 1500 + c.lost) continue;
      const SetpointAnswer b = broken.on_setpoint(sp);
      const SetpointAnswer r = restarting.on_setpoint(sp);
      ASSERT_TRUE(b.accepted()) << k << ": " << b.reason_text;
      if (k > 0) {
        EXPECT_FALSE(b.restarted) << k;
      }
      if (k > 1500) {
        worst_continued = std::max(worst_continued, (b.command->length_commanded - u.command->length_commanded).norm());
        if (r.accepted())
          worst_restarted = std::max(worst_restarted, (r.command->length_commanded - u.command->length_commanded).norm());
      }
    }
    std::printf("after %d ms lost: continued |dl_cmd| <= %.3g m, restarted at rest %.3g m\n", 2 * c.lost,
                worst_continued, worst_restarted);
    EXPECT_LT(worst_continued, c.bound) << c.lost;
    EXPECT_GT(worst_restarted, 1e-3) << c.lost;
  }
}

TEST(SetpointIk, ANewGoalThatStartsAtRestAfterAnAbortedOneRestartsAsAFreshStartWould) {
  // The planner aborts a goal mid-circle, the rig holds, and the next goal starts at rest where the rig is, one
  // period later in sim time (no stamp gap). Stepping the old motion into it would give commanded rates of
  // metres per second; the oracle is a SetpointIk that never saw the first goal.
  SetpointIk ik{paper_servo_model()};
  int k = 0;
  for (; k <= 1500; ++k) ASSERT_TRUE(ik.on_setpoint(at(kEpochNs + k * kPeriodNs, circle(k * 2e-3))).accepted()) << k;
  const CentroidSample held = rest(circle((k - 1) * 2e-3).position + Vec3{0.002, -0.001, 0.0});
  const SetpointInput next = at(kEpochNs + k * kPeriodNs, held, "after-abort");
  const SetpointAnswer a = ik.on_setpoint(next);
  ASSERT_TRUE(a.accepted()) << a.reason_text;
  EXPECT_TRUE(a.restarted);
  EXPECT_NE(a.reason_text.find("does not continue"), std::string::npos) << a.reason_text;
  SetpointIk fresh{paper_servo_model()};
  const SetpointAnswer f = fresh.on_setpoint(next);
  ASSERT_TRUE(f.accepted()) << f.reason_text;
  EXPECT_LT((a.command->length_commanded - f.command->length_commanded).norm(), 1e-12);
  EXPECT_LT((a.command->length_rate_commanded - f.command->length_rate_commanded).norm(), 1e-12);
}

TEST(SetpointIk, ASetpointAtTheSameStampWithAnotherCentroidIsNoRepeat) {
  SetpointIk ik{paper_servo_model()};
  const Vec3 r1{0.15, -0.1, 0.62};
  for (int k = 0; k <= 100; ++k)
    ASSERT_TRUE(ik.on_setpoint(at(kEpochNs + k * kPeriodNs, move(kHome, r1, 0.6, k * 2e-3))).accepted());
  const std::int64_t last_ns = kEpochNs + 100 * kPeriodNs;
  const SetpointAnswer moved = ik.on_setpoint(at(last_ns, move(kHome, r1, 0.6, 0.2 + 1e-4)));
  EXPECT_FALSE(moved.repeated);
  EXPECT_TRUE(moved.restarted) << "stamp did not advance";
  const SetpointAnswer other_goal = ik.on_setpoint(at(last_ns, move(kHome, r1, 0.6, 0.2 + 1e-4), "other"));
  EXPECT_FALSE(other_goal.repeated) << "a repeat is of the same goal";
}

TEST(SetpointIk, ANewGoalWithoutAGapContinuesTheOrientationAsOneLongGoalWould) {
  // Two goals back to back give the same commands as one goal over the same setpoints (the time re-basing
  // costs at most rounding).
  SetpointIk one{paper_servo_model()};
  SetpointIk two{paper_servo_model()};
  const Vec3 r1{0.1, 0.1, 0.45};
  for (int k = 0; k <= 300; ++k) {
    const CentroidSample c = move(kHome, r1, 0.3, k * 2e-3);
    const SetpointAnswer a = one.on_setpoint(at(kEpochNs + k * kPeriodNs, c, "g"));
    const SetpointAnswer b = two.on_setpoint(at(kEpochNs + k * kPeriodNs, c, k < 160 ? "first" : "second"));
    ASSERT_TRUE(a.accepted() && b.accepted());
    EXPECT_LT((a.command->length_commanded - b.command->length_commanded).norm(), 1e-11) << k;
    EXPECT_LT((a.command->force_feedforward - b.command->force_feedforward).norm(), 1e-8) << k;
  }
}

TEST(SetpointIk, RestartMidMotionCommandsTheRestStateAtThatSetpoint) {
  // A restart at a moving setpoint: A = I, omega = 0 there, and the translational balance with the setpoint's
  // acceleration m a = S f + springs (no jump in the centroid the rig is asked for).
  SetpointIk ik{paper_servo_model()};
  const CentroidSample c{{0.05, 0.02, 0.55}, {0.3, -0.1, 0.0}, {1.0, 2.0, -0.5}};
  const SetpointAnswer a = ik.on_setpoint(at(kEpochNs, c));
  ASSERT_TRUE(a.accepted()) << a.reason_text;
  EXPECT_NEAR(a.evaluation.tilt, 0.0, 1e-15);
  const Mechanism m = paper_mechanism();
  Vec3 sum = Vec3::Zero();
  for (int i = 0; i < 3; ++i) {
    const Vec3 p_i = c.position + m.platform_node_local(i);
    const Vec3 p_j = c.position + m.platform_node_local((i + 1) % 3);
    const Vec3 s_i = (p_j - m.base_node(i)).normalized();
    const Vec3 e_s = (p_i - m.base_node(i)).normalized();
    sum += a.command->force_feedforward[i] * s_i - m.k * (p_i - m.base_node(i)) -
           m.spring_damping * e_s.dot(c.velocity) * e_s;
  }
  EXPECT_LT((sum - m.platform.mass * c.acceleration).norm(), 1e-9);
}

TEST(SetpointIk, NonFiniteSetpointIsRejectedWithoutCommandAndTheNextRestarts) {
  SetpointIk ik{paper_servo_model()};
  ASSERT_TRUE(ik.on_setpoint(at(kEpochNs, rest(kHome))).accepted());
  CentroidSample bad = rest(kHome);
  bad.velocity.y() = std::numeric_limits<double>::quiet_NaN();
  const SetpointAnswer a = ik.on_setpoint(at(kEpochNs + kPeriodNs, bad));
  EXPECT_EQ(a.reason, IkReason::not_finite);
  EXPECT_FALSE(a.command);
  EXPECT_TRUE(a.report);
  SetpointInput heavy = at(kEpochNs + 2 * kPeriodNs, rest(kHome));
  heavy.payload_mass = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ik.on_setpoint(heavy).reason, IkReason::not_finite);
  const SetpointAnswer next = ik.on_setpoint(at(kEpochNs + 3 * kPeriodNs, rest(kHome)));
  EXPECT_TRUE(next.accepted());
  EXPECT_TRUE(next.restarted);
}

TEST(SetpointIk, OutOfStrokeIsRejectedNamingTheActuatorAndLimit) {
  for (IkMode mode : {IkMode::dynamic, IkMode::quasi_static}) {
    SetpointIk ik{paper_servo_model(), {.mode = mode}};
    // l = |r + U_{i+1} - b_i| at z = 1.3 exceeds length_max = 1.2 m for every actuator.
    const SetpointAnswer a = ik.on_setpoint(at(kEpochNs, rest({0.0, 0.0, 1.3})));
    EXPECT_EQ(a.reason, IkReason::out_of_stroke) << to_string(mode) << ": " << a.reason_text;
    EXPECT_NE(a.reason_text.find("length_max"), std::string::npos) << a.reason_text;
    EXPECT_FALSE(a.command);
    // The mirror pose below the base plane has lengths within the stroke, but is no pose of the rig.
    const SetpointAnswer below = ik.on_setpoint(at(kEpochNs + kPeriodNs, rest({0.0, 0.0, -0.5})));
    EXPECT_EQ(below.reason, IkReason::out_of_stroke) << below.reason_text;
    EXPECT_NE(below.reason_text.find("base plane"), std::string::npos) << below.reason_text;
  }
}

TEST(SetpointIk, SpeedAndAccelerationOverTheLimitsAreRejected) {
  for (IkMode mode : {IkMode::dynamic, IkMode::quasi_static}) {
    SetpointIk ik{paper_servo_model(), {.mode = mode}};
    const SetpointAnswer fast = ik.on_setpoint(at(kEpochNs, {kHome, {0.0, 0.0, 4.0}, Vec3::Zero()}));
    EXPECT_EQ(fast.reason, IkReason::speed_limit) << fast.reason_text;
    EXPECT_NE(fast.reason_text.find("speed_max"), std::string::npos) << fast.reason_text;
    const SetpointAnswer jerky = ik.on_setpoint(at(kEpochNs + kPeriodNs, {kHome, Vec3::Zero(), {0.0, 0.0, 60.0}}));
    EXPECT_EQ(jerky.reason, IkReason::speed_limit) << jerky.reason_text;
    EXPECT_NE(jerky.reason_text.find("acceleration_max"), std::string::npos) << jerky.reason_text;
  }
}

TEST(SetpointIk, ForceTensionAndConditioningLimitsAreRejectedWithTheirReasons) {
  struct Case {
    const char* name;
    void (*tweak)(Mechanism&);
    IkReason expected;
  };
  const Case cases[] = {
      {"force_min above f = k l", [](Mechanism& m) { m.actuator.force_min = 200.0; }, IkReason::actuator_pulls},
      {"force_max below f = k l", [](Mechanism& m) { m.actuator.force_max = 30.0; }, IkReason::force_limit},
      {"cable_tension_min above T = k D", [](Mechanism& m) { m.cable_tension_min = 60.0; }, IkReason::cable_slack},
      {"condition_number_max 1.0001", [](Mechanism& m) { m.condition_number_max = 1.0001; }, IkReason::near_singularity},
  };
  for (const Case& c : cases) {
    for (IkMode mode : {IkMode::dynamic, IkMode::quasi_static}) {
      FeedForwardModel model = paper_servo_model();
      c.tweak(model.mechanism);
      SetpointIk ik{model, {.mode = mode}};
      const SetpointAnswer a = ik.on_setpoint(at(kEpochNs, rest(kHome)));
      EXPECT_EQ(a.reason, c.expected) << c.name << ", " << to_string(mode) << ": " << a.reason_text;
      EXPECT_FALSE(a.command);
    }
  }
  // At rest, T = k D = 50 N (PHYSICS.md §2): a bound just below passes in both modes, also through the
  // d'Alembert balance of the dynamic mode.
  for (IkMode mode : {IkMode::dynamic, IkMode::quasi_static}) {
    FeedForwardModel model = paper_servo_model();
    model.mechanism.cable_tension_min = 49.9;
    SetpointIk ik{model, {.mode = mode}};
    EXPECT_TRUE(ik.on_setpoint(at(kEpochNs, rest(kHome))).accepted()) << to_string(mode);
  }
}

TEST(SetpointIk, PayloadTheActuatorsCannotLiftIsAForceLimit) {
  // 5 t at the centroid: the loaded statics exists, but the actuators would have to push ~28 kN each.
  for (IkMode mode : {IkMode::dynamic, IkMode::quasi_static}) {
    FeedForwardModel model = paper_servo_model();
    model.gravity = true;
    SetpointIk ik{model, {.mode = mode}};
    SetpointInput light = at(kEpochNs, rest(kHome));
    light.payload_mass = 0.5;
    EXPECT_TRUE(ik.on_setpoint(light).accepted()) << to_string(mode);
    SetpointInput heavy = at(kEpochNs + kPeriodNs, rest(kHome));
    heavy.payload_mass = 5000.0;
    const SetpointAnswer a = ik.on_setpoint(heavy);
    EXPECT_EQ(a.reason, IkReason::force_limit) << to_string(mode) << ": " << a.reason_text;
    EXPECT_NE(a.reason_text.find("force_max"), std::string::npos) << a.reason_text;
    EXPECT_FALSE(a.command);
  }
}

TEST(SetpointIk, QuasiStaticUnloadedIsTheClosedFormEq30) {
  SetpointIk ik{paper_servo_model(), {.mode = IkMode::quasi_static}};
  const Vec3 r{0.1, -0.05, 0.6};
  const SetpointAnswer a = ik.on_setpoint(at(kEpochNs, rest(r)));
  ASSERT_TRUE(a.accepted()) << a.reason_text;
  const Loading closed = inverse_kinematics(paper_mechanism(), r);
  const double k_over_ka = 100.0 / 1e5;
  EXPECT_LT((a.command->length_commanded - closed.length * (1.0 + k_over_ka)).norm(), 1e-12);
  EXPECT_LT((a.command->force_feedforward - 100.0 * closed.length).norm(), 1e-9);
}

TEST(SetpointIk, QuasiStaticWithPayloadBalancesGravity) {
  FeedForwardModel model = paper_servo_model();
  model.gravity = true;
  SetpointIk ik{model, {.mode = IkMode::quasi_static}};
  const Vec3 r{0.05, 0.05, 0.55};
  SetpointInput sp = at(kEpochNs, rest(r));
  sp.payload_mass = 1.5;
  const SetpointAnswer a = ik.on_setpoint(sp);
  ASSERT_TRUE(a.accepted()) << a.reason_text;
  // Force and moment balance of the plate at the reported pose (A from its ZYX Euler angles), from the lengths
  // of springs and actuators computed here: the actuators and springs carry the weight of plate and payload.
  const Mechanism m = paper_mechanism();
  const Vec3& e = a.evaluation.euler_zyx;
  const Mat3 A = (Eigen::AngleAxisd(e[0], Vec3::UnitZ()) * Eigen::AngleAxisd(e[1], Vec3::UnitY()) *
                  Eigen::AngleAxisd(e[2], Vec3::UnitX())).toRotationMatrix();
  Vec3 force = Vec3(0.0, 0.0, -(m.platform.mass + 1.5) * 9.81);
  Vec3 moment = Vec3::Zero();
  for (int i = 0; i < 3; ++i) {
    const Vec3 u_i = A * m.platform_node_local(i);
    const Vec3 u_j = A * m.platform_node_local((i + 1) % 3);
    const Vec3 actuator = a.command->force_feedforward[i] * (r + u_j - m.base_node(i)).normalized();
    const Vec3 spring = -m.k * (r + u_i - m.base_node(i));
    force += actuator + spring;
    moment += u_j.cross(actuator) + u_i.cross(spring);
  }
  EXPECT_LT(force.norm(), 1e-6) << force.transpose();
  EXPECT_LT(moment.norm(), 1e-6) << moment.transpose();
  EXPECT_GT(a.evaluation.tilt, 1e-4) << "the payload off the symmetric pose tilts the plate";
}

TEST(SetpointIk, NoAcceptedCommandLeavesTheRigsLimits) {
  // Random setpoints across and beyond the workspace, at and beyond the speed and acceleration limits: whatever
  // is accepted is within stroke, speed and force limits; every rejection names a reason and carries no command.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(-0.5, 0.5), z(-0.1, 1.3), v(-1.2, 1.2), acc(-20.0, 20.0);
  const Mechanism mech = paper_mechanism();
  const ActuatorLimits& lim = mech.actuator;
  for (IkMode mode : {IkMode::dynamic, IkMode::quasi_static}) {
    SetpointIk ik{paper_servo_model(), {.mode = mode}};
    int accepted = 0;
    int rejected = 0;
    std::map<std::string, int> reasons;
    for (int k = 0; k < 3000; ++k) {
      const CentroidSample c{{xy(rng), xy(rng), z(rng)}, {v(rng), v(rng), v(rng)}, {acc(rng), acc(rng), acc(rng)}};
      const SetpointAnswer a = ik.on_setpoint(at(kEpochNs + k * 100 * kPeriodNs, c));
      if (!a.accepted()) {
        ++rejected;
        ++reasons[to_string(a.reason)];
        EXPECT_FALSE(a.command);
        EXPECT_FALSE(a.reason_text.empty());
        EXPECT_TRUE(a.report);
        continue;
      }
      ++accepted;
      const IkCommand& cmd = *a.command;
      for (int i = 0; i < 3; ++i) {
        EXPECT_GE(cmd.length_commanded[i], lim.length_min);
        EXPECT_LE(cmd.length_commanded[i], lim.length_max);
        EXPECT_LE(std::abs(cmd.length_rate_commanded[i]), lim.speed_max);
        EXPECT_GE(cmd.force_feedforward[i], lim.force_min);
        EXPECT_LE(cmd.force_feedforward[i], lim.force_max);
      }
    }
    std::string histogram;
    for (const auto& [name, n] : reasons) histogram += name + " " + std::to_string(n) + ", ";
    EXPECT_GT(accepted, 50) << to_string(mode) << ": rejected " << histogram;
    EXPECT_GT(rejected, 50) << to_string(mode);
  }
}

TEST(SetpointIk, AcceptancesAreReportedOnStartsChangesAndAtMostPeriodicallyRejectionsAlways) {
  SetpointIk ik{paper_servo_model(), {.report_period = 0.2}};
  int reports = 0;
  for (int k = 0; k < 500; ++k) reports += ik.on_setpoint(at(kEpochNs + k * kPeriodNs, rest(kHome))).report ? 1 : 0;
  EXPECT_EQ(reports, 5) << "the start, then every 0.2 s of 1 s";
  const SetpointAnswer bad = ik.on_setpoint(at(kEpochNs + 500 * kPeriodNs, rest({0.0, 0.0, 1.3})));
  const SetpointAnswer bad2 = ik.on_setpoint(at(kEpochNs + 501 * kPeriodNs, rest({0.0, 0.0, 1.3})));
  EXPECT_TRUE(bad.report && bad2.report);
  EXPECT_TRUE(ik.on_setpoint(at(kEpochNs + 502 * kPeriodNs, rest(kHome))).report) << "back to accepted";
  EXPECT_FALSE(ik.on_setpoint(at(kEpochNs + 503 * kPeriodNs, rest(kHome))).report);
}

TEST(SetpointIk, SaturatedHydraulicValveIsAcceptedAndNoted) {
  // Eq. 31 at 1 Hz needs ~1.56 m/s of actuator speed, beyond the reference valve's 1.5 m/s: the command is
  // within the rig's limits (speed_max 2 m/s), so it is sent, with the saturation reported.
  FeedForwardModel model = paper_servo_model();
  model.actuator.kind = ActuatorKind::hydraulic;
  model.actuator.hydraulic.no_load_speed = 1.5;
  model.actuator.hydraulic.feedforward_gain = 1.0 / 1.5;
  SetpointIk ik{model};
  const CentroidPath path = paper_eq31_path(1.0);
  bool saw_saturation = false;
  bool reported_saturation = false;
  for (int k = 0; k <= 500; ++k) {
    const PathPoint p = path(k * 2e-3);
    const SetpointAnswer a = ik.on_setpoint(at(kEpochNs + k * kPeriodNs, p.centroid));
    ASSERT_TRUE(a.accepted()) << k << ": " << a.reason_text;
    if (a.evaluation.saturated) {
      saw_saturation = true;
      EXPECT_NE(a.reason_text.find("saturated"), std::string::npos);
      if (a.report) reported_saturation = true;
    }
  }
  EXPECT_TRUE(saw_saturation);
  EXPECT_TRUE(reported_saturation);
}

TEST(SetpointIk, ModeNamesAndBadOptions) {
  EXPECT_EQ(parse_ik_mode("dynamic"), IkMode::dynamic);
  EXPECT_EQ(parse_ik_mode("quasi-static"), IkMode::quasi_static);
  EXPECT_THROW((void)parse_ik_mode("static"), std::invalid_argument);
  EXPECT_THROW((SetpointIk{paper_servo_model(), {.max_gap = 0.0}}), std::invalid_argument);
  FeedForwardModel bad = paper_servo_model();
  bad.actuator.servo.k_a = -1.0;
  EXPECT_THROW((SetpointIk{bad}), std::invalid_argument);
}

}  // namespace
}  // namespace tt::ik
