// The emulated servo controller (tt-rig-emulator's core) driven through register images, against the hydraulic
// twin model's own answers: holding, following, refusing, and the injected faults.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "tt/rig_emulator/controller.hpp"
#include "tt/rig_emulator/faults.hpp"

namespace mm = tt::modbus_map;
using tt::rig_emulator::Controller;
using tt::rig_emulator::ControllerOptions;

namespace {

ControllerOptions hydraulic_options() {
  ControllerOptions o;
  o.model.actuator.kind = tt::ActuatorKind::hydraulic;
  return o;
}

mm::HoldingImage command_image(std::uint16_t heartbeat, const tt::Vec3& length, std::uint16_t control) {
  mm::HostCommand c;
  c.host_heartbeat = heartbeat;
  for (int i = 0; i < 3; ++i) {
    c.axis[static_cast<std::size_t>(i)].length_target = length[i];
    c.axis[static_cast<std::size_t>(i)].control = control;
  }
  return *mm::encode_command(c, mm::AxisRange{}).value;
}

/// Steps the controller at 1 kHz for `duration` with a fixed image, heartbeat counting; returns the decoded status.
mm::ControllerStatus run(Controller& c, double& t, double duration, const tt::Vec3& length, std::uint16_t control) {
  mm::InputImage image{};
  for (const double end = t + duration; t < end - 1e-12;) {
    t += 1e-3;
    image = c.step(t, command_image(static_cast<std::uint16_t>(t * 1000), length, control));
  }
  mm::AxisRange wide;
  wide.measured_margin = 1.0;
  return *mm::decode_status(image, wide).value;
}

tt::Vec3 lengths(const mm::ControllerStatus& s) {
  return {s.axis[0].length, s.axis[1].length, s.axis[2].length};
}

}  // namespace

TEST(RigEmulator, DisabledAxesHoldWhateverTheTarget) {
  Controller c(hydraulic_options());
  double t = 0;
  const tt::Vec3 start = lengths(run(c, t, 0.01, tt::Vec3::Constant(0.8), 0));
  const tt::Vec3 later = lengths(run(c, t, 0.3, tt::Vec3::Constant(0.6), 0));
  EXPECT_LT((later - start).cwiseAbs().maxCoeff(), 5e-6);
  EXPECT_FALSE(c.enabled(0));
  EXPECT_EQ(c.applied_commands(), 0);
}

TEST(RigEmulator, EnabledAxesFollowATargetAndReportForcesFromPressures) {
  Controller c(hydraulic_options());
  double t = 0;
  const tt::Vec3 start = lengths(run(c, t, 0.01, tt::Vec3::Constant(0.8), 0));
  const tt::Vec3 target = start + tt::Vec3(0.005, -0.003, 0.002);
  const mm::ControllerStatus s = run(c, t, 0.5, target, mm::kControlEnable);
  EXPECT_TRUE(c.enabled(1));
  EXPECT_LT((lengths(s) - target).cwiseAbs().maxCoeff(), 2e-4);
  EXPECT_EQ(s.axis[0].status, mm::kStatusEnabled);
  // Registers against the model itself.
  const tt::dynamics::Sample truth = c.simulator().sample();
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(s.axis[static_cast<std::size_t>(i)].pressure_a, truth.pressure_a[i], 1.0);
    EXPECT_NEAR(s.axis[static_cast<std::size_t>(i)].length, truth.length[i], 1.5e-6);
  }
}

TEST(RigEmulator, EnablingNeedsARisingEdgeAfterAReset) {
  Controller c(hydraulic_options());
  double t = 0;
  const tt::Vec3 start = lengths(run(c, t, 0.01, tt::Vec3::Constant(0.8), 0));
  run(c, t, 0.01, start, mm::kControlEnable);
  run(c, t, 0.01, start, mm::kControlEnable | mm::kControlEstop);
  EXPECT_EQ(c.fault(0), mm::FaultCode::estop);
  run(c, t, 0.01, start, mm::kControlEnable | mm::kControlReset);
  EXPECT_EQ(c.fault(0), mm::FaultCode::none);
  run(c, t, 0.05, start, mm::kControlEnable);
  EXPECT_FALSE(c.enabled(0)) << "ENABLE held through the reset must not re-enable the axis";
  run(c, t, 0.01, start, 0);
  run(c, t, 0.01, start, mm::kControlEnable);
  EXPECT_TRUE(c.enabled(0));
}

TEST(RigEmulator, AnOutOfRangeCommandFaultsAndIsNeverApplied) {
  Controller c(hydraulic_options());
  double t = 0;
  const tt::Vec3 start = lengths(run(c, t, 0.01, tt::Vec3::Constant(0.8), 0));
  run(c, t, 0.01, start, mm::kControlEnable);
  mm::HoldingImage bad = command_image(1, start, mm::kControlEnable);
  mm::put_i32(bad, mm::kCommandBase + mm::kCmdTargetLength, 1'500'000);  // 1.5 m, beyond the stroke
  for (int k = 0; k < 300; ++k) {
    bad[mm::kHostHeartbeat] = static_cast<std::uint16_t>(k);
    t += 1e-3;
    (void)c.step(t, bad);
  }
  EXPECT_EQ(c.fault(0), mm::FaultCode::command_rejected);
  EXPECT_LT((c.simulator().sample().length - start).cwiseAbs().maxCoeff(), 5e-5);
}

TEST(RigEmulator, HostWatchdogFaultsAFrozenHost) {
  Controller c(hydraulic_options());
  double t = 0;
  const tt::Vec3 start = lengths(run(c, t, 0.01, tt::Vec3::Constant(0.8), 0));
  run(c, t, 0.01, start, mm::kControlEnable);
  const mm::HoldingImage frozen = command_image(3, start, mm::kControlEnable);
  for (int k = 0; k < 150; ++k) (void)c.step(t += 1e-3, frozen);
  EXPECT_EQ(c.fault(2), mm::FaultCode::host_watchdog);
}

TEST(RigEmulator, FrozenSensorKeepsItsRegistersWhileTheAxisMoves) {
  Controller c(hydraulic_options());
  double t = 0;
  const tt::Vec3 start = lengths(run(c, t, 0.01, tt::Vec3::Constant(0.8), 0));
  run(c, t, 0.01, start, mm::kControlEnable);
  c.freeze_sensor(1);
  const mm::ControllerStatus a = run(c, t, 0.01, start, mm::kControlEnable);
  const mm::ControllerStatus b = run(c, t, 0.3, start + tt::Vec3::Constant(0.01), mm::kControlEnable);
  EXPECT_EQ(a.axis[1].length, b.axis[1].length);
  EXPECT_GT(c.simulator().sample().length[1] - a.axis[1].length, 0.008);
  EXPECT_GT(b.axis[0].length - a.axis[0].length, 0.008);
}

TEST(RigEmulator, BrokenSpringChangesTheForcesAtRest) {
  Controller c(hydraulic_options());
  double t = 0;
  const tt::Vec3 start = lengths(run(c, t, 0.01, tt::Vec3::Constant(0.8), 0));
  const tt::Vec3 before = c.simulator().sample().force;
  c.break_spring(0);
  run(c, t, 0.5, start, 0);
  const tt::Vec3 after = c.simulator().sample().force;
  EXPECT_EQ(c.simulator().model().spring_stiffness_scale, tt::Vec3(0, 1, 1));
  EXPECT_GT((after - before).cwiseAbs().maxCoeff(), 15.0) << after.transpose() << " vs " << before.transpose();
}

TEST(RigEmulator, StuckValveTripsTheFollowingErrorOnItsAxis) {
  Controller c(hydraulic_options());
  double t = 0;
  const tt::Vec3 start = lengths(run(c, t, 0.01, tt::Vec3::Constant(0.8), 0));
  run(c, t, 0.01, start, mm::kControlEnable);
  c.stick_valve(2);
  run(c, t, 0.5, start + tt::Vec3::Constant(0.03), mm::kControlEnable);
  EXPECT_EQ(c.fault(2), mm::FaultCode::following_error);
  EXPECT_LT(std::abs(c.simulator().sample().length[2] - start[2]), 1e-3) << "a stuck axis does not move";
  EXPECT_EQ(c.fault(0), mm::FaultCode::none);
}

// The shadow-mode faults against the hydraulic model's own answers: the weakened spring's share of the static
// force, the leak's pressure equalisation, the drifting reading the loop follows.
// Against the plant's own energy: a spring's stored energy is k_i s_i^2 / 2, so the weakened plant's energy
// is the intact one's less 20 % of that spring's share, at the same state.
TEST(RigEmulator, AWeakenedSpringKeeps80PercentOfItsStiffnessAndAPayloadAddsUp) {
  Controller c(hydraulic_options());
  double t = 0;
  (void)run(c, t, 0.01, tt::Vec3::Constant(0.8), 0);
  const tt::dynamics::Sample intact = c.simulator().sample();
  c.weaken_spring(1, 0.2);
  EXPECT_EQ(c.simulator().model().spring_stiffness_scale, tt::Vec3(1, 0.8, 1));
  const tt::dynamics::Sample weakened = c.simulator().sample();
  const double k = c.simulator().model().mechanism.k;
  const double spring_energy = 0.5 * k * intact.spring_length[1] * intact.spring_length[1];
  EXPECT_NEAR(intact.energy - weakened.energy, 0.2 * spring_energy, 1e-9 * spring_energy);
  c.weaken_spring(1, 0.5);
  EXPECT_DOUBLE_EQ(c.simulator().model().spring_stiffness_scale[1], 0.4) << "losses compound";
  c.add_payload(0.5);
  c.add_payload(0.25);
  EXPECT_DOUBLE_EQ(c.simulator().model().payload_mass, 0.75);
}

TEST(RigEmulator, ALeakGrowsAndTheLoopHoldsTheLengthByOpeningTheValve) {
  Controller c(hydraulic_options());
  double t = 0;
  const tt::Vec3 start = lengths(run(c, t, 0.01, tt::Vec3::Constant(0.8), 0));
  run(c, t, 0.05, start, mm::kControlEnable);
  const double spool_before = std::abs(c.simulator().state().spool[0]);
  c.start_leak(0, 2e-12, t);
  run(c, t, 1.0, start, mm::kControlEnable);
  EXPECT_NEAR(c.simulator().model().leakage_coefficient[0], 2e-12, 2e-14);
  EXPECT_EQ(c.simulator().model().leakage_coefficient[1], 0.0);
  EXPECT_LT(std::abs(c.simulator().sample().length[0] - start[0]), 2e-3) << "the loop holds it";
  EXPECT_GT(std::abs(c.simulator().state().spool[0]), spool_before + 1e-4) << "by opening the valve to make up the leak";
}

TEST(RigEmulator, ADriftingTransducerReadsOnTargetWhileTheCylinderMovesTheOtherWay) {
  Controller c(hydraulic_options());
  double t = 0;
  const tt::Vec3 start = lengths(run(c, t, 0.01, tt::Vec3::Constant(0.8), 0));
  run(c, t, 0.05, start, mm::kControlEnable);
  c.start_drift(2, 0.01, t);
  const mm::ControllerStatus s = run(c, t, 1.0, start, mm::kControlEnable);
  EXPECT_NEAR(s.axis[2].length, start[2], 1e-3) << "the reading stays on target";
  EXPECT_NEAR(c.simulator().sample().length[2], start[2] - 0.01, 1.5e-3) << "the true length moved by the drift";
  EXPECT_NEAR(c.simulator().sample().length[0], start[0], 1e-4);
}

TEST(RigEmulatorFaults, SpecsParseAndBadOnesAreRefusedWithTheirText) {
  using tt::rig_emulator::Fault;
  const Fault f = tt::rig_emulator::parse_fault("latency:30@1.5+2");
  EXPECT_EQ(f.kind, Fault::Kind::latency);
  EXPECT_DOUBLE_EQ(f.latency_s, 0.03);
  EXPECT_TRUE(f.active(2.0));
  EXPECT_FALSE(f.active(3.6));
  EXPECT_EQ(tt::rig_emulator::parse_fault("break:2@0").index, 2);
  const Fault w = tt::rig_emulator::parse_fault("weaken:1:0.2@3");
  EXPECT_EQ(w.kind, Fault::Kind::weaken);
  EXPECT_EQ(w.index, 1);
  EXPECT_DOUBLE_EQ(w.size, 0.2);
  EXPECT_DOUBLE_EQ(tt::rig_emulator::parse_fault("payload:0.5@1").size, 0.5);
  EXPECT_DOUBLE_EQ(tt::rig_emulator::parse_fault("drift:0:-0.002@1").size, -0.002);
  EXPECT_EQ(tt::rig_emulator::parse_fault("leak:2:1e-12@1").kind, Fault::Kind::leak);
  for (const char* bad : {"break:3@1", "freeze@1", "drop@x", "drop@1+2", "melt@1", "refuse", "stick:1@-1", "weaken:1@1",
                          "weaken:0:1.5@1", "leak:3:1e-12@1", "drift:0:x@1", "payload:-1@1", "weaken:0:0.2@1+2"}) {
    try {
      (void)tt::rig_emulator::parse_fault(bad);
      ADD_FAILURE() << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
}

TEST(RigEmulator, ATargetIsInterpolatedFromWhenTheHostWroteItNotFromWhenACycleSawIt) {
  // A cycle running 30 ms late catches up in quick 1 ms steps with a target the host wrote at 0.100 s (rate
  // 0.1 m/s): at every step the axis is commanded to where that target stands at the step's own time,
  // l + rate (t_step - 0.100), never 30 ms of motion (3 mm) ahead of it.
  Controller c(hydraulic_options());
  double t = 0;
  const tt::Vec3 start = lengths(run(c, t, 0.05, tt::Vec3::Constant(0.8), 0));
  (void)run(c, t, 0.02, start, mm::kControlEnable);  // enabled, holding
  ASSERT_TRUE(c.enabled(0));
  mm::HostCommand cmd;
  cmd.host_heartbeat = 1234;
  for (int i = 0; i < 3; ++i) {
    cmd.axis[static_cast<std::size_t>(i)].length_target = start[i];
    cmd.axis[static_cast<std::size_t>(i)].rate_target = 0.1;
    cmd.axis[static_cast<std::size_t>(i)].control = mm::kControlEnable;
  }
  const mm::HoldingImage image = *mm::encode_command(cmd, mm::AxisRange{}).value;
  const double written_t = 0.100;
  double worst = 0.0;
  for (; t < 0.130 - 1e-12;) {  // steps standing for 0.071..0.130 s: some before the write, most after
    t += 1e-3;
    (void)c.step(t, image, written_t);
    // The command the model holds now (a first-order ramp from where the step began).
    const tt::dynamics::CommandSample applied = c.simulator().command();
    const double expected_now = start[0] + 0.1 * (c.simulator().state().t - written_t);
    worst = std::max(worst, std::abs(applied.length[0] - expected_now));
  }
  EXPECT_LT(worst, 1e-9);
}
