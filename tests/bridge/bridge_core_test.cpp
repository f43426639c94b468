// The bridge's cycle logic without network or DDS: lifecycle, the twin's safety rules, supervision of the
// controller. The controller side is a synthetic status consistent with the unloaded statics (f = k l).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <utility>
#include <vector>

#include "tt/bridge/bridge_core.hpp"

namespace mm = tt::modbus_map;
using tt::bridge::BridgeConfig;
using tt::bridge::BridgeCore;

namespace {

constexpr std::int64_t kMs = 1'000'000;

/// A status at rest at the lengths of the centroid (0, 0, 0.5) with forces k l from the pressures, the length
/// dithered by `dither` counts (a live transducer).
mm::Result<mm::ControllerStatus> status_at_rest(std::uint16_t heartbeat, int dither = 0) {
  const tt::Mechanism mech = tt::paper_mechanism();
  const tt::Vec3 l = tt::inverse_kinematics(mech, tt::Vec3(0, 0, 0.5)).length;
  const tt::HydraulicParams h;
  mm::ControllerStatus s;
  s.heartbeat = heartbeat;
  for (int i = 0; i < 3; ++i) {
    auto& a = s.axis[static_cast<std::size_t>(i)];
    a.length = std::round(l[i] * 1e6) * 1e-6 + dither * 1e-6;
    a.pressure_b = 2.5e6;
    a.pressure_a = (mech.k * l[i] + a.pressure_b * h.area_b()) / h.area_a();
  }
  return {s, {}};
}

tt::ActuatorCommand command(std::uint64_t seq, double length, double rate) {
  tt::ActuatorCommand c;
  c.header().seq(seq);
  c.length_commanded({length, length, length});
  c.length_rate_commanded({rate, rate, rate});
  c.force_feedforward({84.0, 84.0, 84.0});
  return c;
}

std::uint16_t control_of(const mm::HoldingImage& image, int axis) {
  return image[static_cast<std::size_t>(mm::kCommandBase + axis * mm::kCommandStride + mm::kCmdControlWord)];
}

double target_of(const mm::HoldingImage& image, int axis) {
  return mm::get_i32(image, mm::kCommandBase + axis * mm::kCommandStride + mm::kCmdTargetLength) * 1e-6;
}

/// Runs cycles every 2 ms from t_ns up to t_ns + duration, heartbeat and dither alive; returns the last output.
tt::bridge::CycleOutput run(BridgeCore& core, std::int64_t& t_ns, std::uint16_t& hb, std::int64_t duration_ns) {
  tt::bridge::CycleOutput out;
  for (const std::int64_t end = t_ns + duration_ns; t_ns < end; t_ns += 2 * kMs) {
    ++hb;
    out = core.cycle(t_ns, t_ns, status_at_rest(hb, hb % 2));
  }
  return out;
}

}  // namespace

TEST(BridgeCore, UnconfiguredPublishesNothingAndWritesNothing) {
  BridgeCore core(BridgeConfig{});
  const auto out = core.cycle(0, 0, {std::nullopt, "connect: refused"});
  EXPECT_FALSE(out.state.has_value());
  EXPECT_FALSE(out.write.has_value());
  EXPECT_FALSE(core.configured());
}

TEST(BridgeCore, InactiveRefusesCommandsAndKeepsAxesDisabled) {
  BridgeCore core(BridgeConfig{});
  std::int64_t t = 0;
  std::uint16_t hb = 0;
  auto out = run(core, t, hb, 10 * kMs);
  ASSERT_TRUE(out.state);
  EXPECT_EQ(out.state->mode(), tt::RIG_MODE_DISABLED);
  EXPECT_TRUE(out.state->pose_valid());
  EXPECT_NEAR(out.state->position_estimate_base()[2], 0.5, 1e-5);
  EXPECT_FALSE(core.on_command(command(5, 0.9, 0.1), t));
  out = run(core, t, hb, 10 * kMs);
  ASSERT_TRUE(out.write);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(control_of(*out.write, i), 0) << "a disabled rig never enables an axis";
    EXPECT_NEAR(target_of(*out.write, i), out.state->length_measured()[static_cast<std::size_t>(i)], 2e-6);
  }
  EXPECT_EQ(out.state->last_command_seq(), 0U);
  EXPECT_EQ(core.commands_written(), 0);
}

TEST(BridgeCore, ActiveWritesTheCommandClampedToTheStroke) {
  BridgeCore core(BridgeConfig{});
  std::int64_t t = 0;
  std::uint16_t hb = 0;
  run(core, t, hb, 10 * kMs);
  EXPECT_EQ(core.on_request(tt::RIG_REQUEST_ENABLE, t), "");
  ASSERT_TRUE(core.on_command(command(42, 0.3, 0.0), t));  // below the 0.5 m stroke end
  const auto out = run(core, t, hb, 4 * kMs);
  ASSERT_TRUE(out.write && out.state);
  EXPECT_EQ(out.state->mode(), tt::RIG_MODE_ENABLED);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(control_of(*out.write, i), mm::kControlEnable);
    EXPECT_DOUBLE_EQ(target_of(*out.write, i), 0.5);
  }
  EXPECT_TRUE(out.state->clamped());
  EXPECT_EQ(out.state->last_command_seq(), 42U);
}

TEST(BridgeCore, CommandTimeoutFaultsOnlyWhenTheLastCommandMoves) {
  BridgeConfig config;
  config.command_timeout = 0.05;
  BridgeCore core(config);
  std::int64_t t = 0;
  std::uint16_t hb = 0;
  run(core, t, hb, 10 * kMs);
  core.on_request(tt::RIG_REQUEST_ENABLE, t);
  core.on_command(command(1, 0.85, 0.0), t);
  auto out = run(core, t, hb, 500 * kMs);
  EXPECT_EQ(out.state->mode(), tt::RIG_MODE_ENABLED) << "a stream may end at rest";
  core.on_command(command(2, 0.85, 1e-2), t);
  out = run(core, t, hb, 40 * kMs);
  EXPECT_EQ(out.state->mode(), tt::RIG_MODE_ENABLED);
  out = run(core, t, hb, 20 * kMs);
  EXPECT_EQ(out.state->mode(), tt::RIG_MODE_FAULT);
  EXPECT_EQ(out.state->fault_flags(), tt::RIG_FAULT_COMMAND_TIMEOUT);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(control_of(*out.write, i), 0) << "fault: axes disabled, controller holds";
  EXPECT_FALSE(core.on_command(command(3, 0.85, 0.0), t));
}

TEST(BridgeCore, AStreamEndingBelowTheMovingRateIsHeldWhereItsRampIsAtTheTimeout) {
  // The feed-forward's last command after a goal follows the settling sway (1.3e-3 m/s after eq. 31): no
  // fault, and the residual rate is not ramped on for ever: the target stops where the command's ramp is at
  // the timeout, l + rate * timeout, with a zero rate target.
  BridgeConfig config;
  config.command_timeout = 0.05;
  BridgeCore core(config);
  std::int64_t t = 0;
  std::uint16_t hb = 0;
  run(core, t, hb, 10 * kMs);
  core.on_request(tt::RIG_REQUEST_ENABLE, t);
  constexpr double kLength = 0.85, kSway = 2e-3;
  ASSERT_LT(kSway, tt::rig::kMovingRate);
  core.on_command(command(1, kLength, kSway), t);
  const std::int64_t sent = t;
  auto out = run(core, t, hb, 20 * kMs);
  ASSERT_TRUE(out.write);
  for (int i = 0; i < 3; ++i)  // still ramping before the timeout (the count is 1 um)
    EXPECT_NEAR(target_of(*out.write, i), kLength + kSway * static_cast<double>(t - 2 * kMs - sent) * 1e-9, 1.5e-6);
  out = run(core, t, hb, 500 * kMs);
  EXPECT_EQ(out.state->mode(), tt::RIG_MODE_ENABLED) << out.state->fault_text();
  ASSERT_TRUE(out.write);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(target_of(*out.write, i), kLength + kSway * config.command_timeout, 1.5e-6)
        << "ramped on it would be at " << kLength + kSway * 0.52;
    EXPECT_EQ(mm::get_i32(*out.write, mm::kCommandBase + i * mm::kCommandStride + mm::kCmdTargetRate), 0);
    EXPECT_EQ(control_of(*out.write, i), mm::kControlEnable);
  }
}

TEST(BridgeCore, ConnectionLossFaultsAndOnlyResetLeavesIt) {
  BridgeCore core(BridgeConfig{});
  std::int64_t t = 0;
  std::uint16_t hb = 0;
  run(core, t, hb, 10 * kMs);
  core.on_request(tt::RIG_REQUEST_ENABLE, t);
  const long written = (run(core, t, hb, 10 * kMs), core.commands_written());
  auto out = core.cycle(t, t, {std::nullopt, "read: Connection reset by peer"});
  ASSERT_TRUE(out.state);
  EXPECT_EQ(out.state->mode(), tt::RIG_MODE_FAULT);
  EXPECT_EQ(out.state->fault_flags(), tt::RIG_FAULT_COMMUNICATION);
  EXPECT_FALSE(out.state->pose_valid());
  EXPECT_FALSE(out.write);
  out = run(core, t, hb, 100 * kMs);  // reconnected
  EXPECT_EQ(out.state->mode(), tt::RIG_MODE_FAULT) << "a reconnect is no reset";
  EXPECT_NE(core.on_request(tt::RIG_REQUEST_ENABLE, t), "");
  EXPECT_EQ(core.commands_written(), written) << "no command written after the fault";
  for (int i = 0; i < 3; ++i) EXPECT_EQ(control_of(*out.write, i), 0);
  core.on_request(tt::RIG_REQUEST_RESET, t);
  out = run(core, t, hb, 4 * kMs);
  EXPECT_EQ(out.state->mode(), tt::RIG_MODE_DISABLED);
  EXPECT_EQ(control_of(*out.write, 0), mm::kControlReset);
  EXPECT_EQ(core.on_request(tt::RIG_REQUEST_ENABLE, t), "");
  out = run(core, t, hb, 40 * kMs);
  EXPECT_EQ(out.state->mode(), tt::RIG_MODE_ENABLED);
}

TEST(BridgeCore, StaleHeartbeatFaultsWithinTheTimeout) {
  BridgeCore core(BridgeConfig{});
  std::int64_t t = 0;
  std::uint16_t hb = 0;
  run(core, t, hb, 10 * kMs);
  tt::bridge::CycleOutput out;
  std::int64_t faulted_after = -1;
  for (int k = 0; k < 100 && faulted_after < 0; ++k, t += 2 * kMs) {
    out = core.cycle(t, t, status_at_rest(hb, k % 2));  // heartbeat no longer counts
    if (out.state->mode() == tt::RIG_MODE_FAULT) faulted_after = 2 * (k + 1);  // ms since the last change
  }
  EXPECT_EQ(out.state->fault_flags(), tt::RIG_FAULT_CONTROLLER);
  EXPECT_GT(faulted_after, 50);
  EXPECT_LE(faulted_after, 54);
}

TEST(BridgeCore, FrozenTransducerFaults) {
  BridgeCore core(BridgeConfig{});
  std::int64_t t = 0;
  std::uint16_t hb = 0;
  run(core, t, hb, 10 * kMs);
  tt::bridge::CycleOutput out;
  for (int k = 0; k < 150; ++k, t += 2 * kMs) out = core.cycle(t, t, status_at_rest(++hb, 0));
  EXPECT_EQ(out.state->mode(), tt::RIG_MODE_FAULT);
  EXPECT_EQ(out.state->fault_flags(), tt::RIG_FAULT_CONTROLLER);
  EXPECT_NE(out.state->fault_text().find("frozen"), std::string::npos) << out.state->fault_text();
}

TEST(BridgeCore, ForcesAtRestThatDisagreeWithTheMechanismFault) {
  BridgeCore core(BridgeConfig{});
  std::int64_t t = 0;
  std::uint16_t hb = 0;
  run(core, t, hb, 10 * kMs);
  tt::bridge::CycleOutput out;
  for (int k = 0; k < 100; ++k, t += 2 * kMs) {
    auto s = status_at_rest(++hb, k % 2);
    s.value->axis[1].pressure_a += 30.0 / tt::HydraulicParams{}.area_a();  // +30 N on actuator 1
    out = core.cycle(t, t, s);
  }
  EXPECT_EQ(out.state->mode(), tt::RIG_MODE_FAULT);
  EXPECT_EQ(out.state->fault_flags(), tt::RIG_FAULT_FORCE_LIMIT);
}

TEST(BridgeCore, RejectedRegisterValueFaultsWithoutMotion) {
  BridgeCore core(BridgeConfig{});
  std::int64_t t = 0;
  std::uint16_t hb = 0;
  run(core, t, hb, 10 * kMs);
  core.on_request(tt::RIG_REQUEST_ENABLE, t);
  core.on_command(command(9, 0.9, 0.0), t);
  run(core, t, hb, 4 * kMs);
  const long written = core.commands_written();
  mm::InputImage raw = *mm::encode_status(*status_at_rest(++hb).value).value;
  mm::put_i32(raw, mm::kStatusBase + mm::kStLength, 3'000'000);  // 3 m: outside the stroke
  mm::Result<mm::ControllerStatus> decoded = mm::decode_status(raw, core.range());
  ASSERT_FALSE(decoded.ok());
  decoded.error = std::string(tt::bridge::kRejectedPrefix) + decoded.error;
  auto out = core.cycle(t, t, decoded);
  ASSERT_TRUE(out.write) << "the link is up: the bridge disables the axes at once";
  for (int i = 0; i < 3; ++i) EXPECT_EQ(control_of(*out.write, i), 0);
  EXPECT_EQ(out.state->mode(), tt::RIG_MODE_FAULT);
  EXPECT_EQ(out.state->fault_flags(), tt::RIG_FAULT_CONTROLLER);
  out = run(core, t, hb, 10 * kMs);
  EXPECT_EQ(core.commands_written(), written);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(control_of(*out.write, i), 0);
}

TEST(BridgeCore, EstopHoldsAndSetsTheEstopBit) {
  BridgeCore core(BridgeConfig{});
  std::int64_t t = 0;
  std::uint16_t hb = 0;
  run(core, t, hb, 10 * kMs);
  core.on_request(tt::RIG_REQUEST_ENABLE, t);
  core.on_request(tt::RIG_REQUEST_ESTOP, t);
  const auto out = run(core, t, hb, 4 * kMs);
  EXPECT_EQ(out.state->mode(), tt::RIG_MODE_ESTOP);
  EXPECT_EQ(out.state->fault_flags(), tt::RIG_FAULT_ESTOP);
  EXPECT_EQ(out.state->fault_text(), "e-stop");
  for (int i = 0; i < 3; ++i) EXPECT_EQ(control_of(*out.write, i), mm::kControlEstop);
}

TEST(BridgeCore, EveryCauseIsNamedOnceUntilTheReset) {
  BridgeConfig config;
  config.command_timeout = 0.02;
  BridgeCore core(config);
  std::int64_t t = 0;
  std::uint16_t hb = 0;
  run(core, t, hb, 10 * kMs);
  core.on_request(tt::RIG_REQUEST_ENABLE, t);
  core.on_command(command(1, 0.85, 1e-2), t);
  run(core, t, hb, 100 * kMs);  // the moving stream stopped: timeout
  tt::bridge::CycleOutput out;
  for (int k = 0; k < 60; ++k, t += 2 * kMs) out = core.cycle(t, t, status_at_rest(hb, k % 2));  // heartbeat stuck
  EXPECT_EQ(out.state->fault_flags(), tt::RIG_FAULT_COMMAND_TIMEOUT | tt::RIG_FAULT_CONTROLLER);
  const std::string text = out.state->fault_text();
  EXPECT_NE(text.find("no command"), std::string::npos) << text;
  EXPECT_EQ(text.find("heartbeat"), text.rfind("heartbeat")) << "named once: " << text;
  // A second cause under a bit already set is named too.
  for (int k = 0; k < 150; ++k, t += 2 * kMs) out = core.cycle(t, t, status_at_rest(hb, 0));  // and frozen lengths
  EXPECT_NE(out.state->fault_text().find("transducer frozen"), std::string::npos) << out.state->fault_text();
  core.on_request(tt::RIG_REQUEST_RESET, t);
  out = run(core, t, hb, 4 * kMs);
  EXPECT_EQ(out.state->fault_flags(), 0U);
  EXPECT_EQ(out.state->fault_text(), "");
}

namespace {

/// A status of axes moving together at `velocity` through lengths `length`, whose chambers deliver the
/// platform force `f_platform` plus the described cylinder friction at that velocity (what a healthy
/// cylinder's pressures show while it moves).
mm::Result<mm::ControllerStatus> status_moving(std::uint16_t heartbeat, const tt::Vec3& length, double velocity,
                                               const tt::Vec3& f_platform) {
  const tt::HydraulicParams h;
  const double friction = h.viscous_friction * velocity + h.coulomb_friction * std::tanh(velocity / h.coulomb_speed);
  mm::ControllerStatus s;
  s.heartbeat = heartbeat;
  for (int i = 0; i < 3; ++i) {
    auto& a = s.axis[static_cast<std::size_t>(i)];
    a.length = std::round(length[i] * 1e6) * 1e-6 + (heartbeat % 2) * 1e-6;  // a live transducer's last count
    a.velocity = velocity;
    a.pressure_b = 2.5e6;
    a.pressure_a = (f_platform[i] + friction + a.pressure_b * h.area_b()) / h.area_a();
  }
  return {s, {}};
}

/// Enabled, then a moving stream: every 2 ms a command l0 + rate t with feed-forward k l, and a status that
/// follows it exactly with chamber forces k l + friction + `extra_force(t)`. Returns the first faulted output
/// (or the last one) and the time of that cycle since the stream started [s].
std::pair<tt::bridge::CycleOutput, double> follow_stream(BridgeCore& core, double rate, double duration,
                                                         const std::function<tt::Vec3(double)>& extra_force,
                                                         const std::function<double(double)>& lag = {}) {
  const tt::Mechanism mech = tt::paper_mechanism();
  std::int64_t t = 0;
  std::uint16_t hb = 0;
  run(core, t, hb, 10 * kMs);
  EXPECT_EQ(core.on_request(tt::RIG_REQUEST_ENABLE, t), "");
  const tt::Vec3 l0 = tt::inverse_kinematics(mech, tt::Vec3(0, 0, 0.5)).length;
  tt::bridge::CycleOutput out;
  double elapsed = 0.0;
  for (int k = 0; elapsed < duration; ++k, t += 2 * kMs) {
    elapsed = 2e-3 * k;
    const tt::Vec3 l = l0 + tt::Vec3::Constant(rate * elapsed);
    tt::ActuatorCommand c;
    c.header().seq(static_cast<std::uint64_t>(k + 1));
    c.length_commanded({l[0], l[1], l[2]});
    c.length_rate_commanded({rate, rate, rate});
    c.force_feedforward({mech.k * l[0], mech.k * l[1], mech.k * l[2]});
    core.on_command(c, t);
    const tt::Vec3 l_measured = lag ? l0 + tt::Vec3::Constant(lag(elapsed)) : l;
    out = core.cycle(t, t, status_moving(++hb, l_measured, lag ? 0.0 : rate, mech.k * l_measured + extra_force(elapsed)));
    if (out.state->mode() == tt::RIG_MODE_FAULT) break;
  }
  return {out, elapsed};
}

}  // namespace

TEST(BridgeCore, FrictionThePressuresCarryWhileMovingIsNoForceMismatch) {
  // At 0.5 m/s the chambers carry 20 N s/m * 0.5 m/s + 10 N = 20 N of friction beyond the feed-forward: more
  // than the 15 N bound, so this passes only if the described friction is taken off.
  BridgeCore core(BridgeConfig{});
  const auto [out, t] = follow_stream(core, 0.5, 0.4, [](double) { return tt::Vec3::Zero(); });
  EXPECT_EQ(out.state->mode(), tt::RIG_MODE_ENABLED) << out.state->fault_text();
}

TEST(BridgeCore, ForcesThatDisagreeWithTheFeedForwardWhileMovingFault) {
  BridgeCore core(BridgeConfig{});
  // Spring 0 breaks at 0.3 s: actuator 1's force drops by 20 N, 5 N inside the bound on the others.
  const auto [out, t] = follow_stream(core, 0.05, 1.0, [](double s) {
    return s < 0.3 ? tt::Vec3::Zero() : tt::Vec3(-5.0, -20.0, 5.0);
  });
  ASSERT_EQ(out.state->mode(), tt::RIG_MODE_FAULT);
  EXPECT_EQ(out.state->fault_flags(), tt::RIG_FAULT_FORCE_LIMIT);
  EXPECT_NE(out.state->fault_text().find("feed-forward while moving by 20.0 N"), std::string::npos)
      << out.state->fault_text();
  EXPECT_GE(t, 0.3 + 0.1);  // force_mismatch_time
  EXPECT_LE(t, 0.3 + 0.1 + 0.004);
}

TEST(BridgeCore, ForceMismatchBelowTheBoundWhileMovingIsTolerated) {
  BridgeCore core(BridgeConfig{});
  const auto [out, t] = follow_stream(core, 0.05, 0.6, [](double) { return tt::Vec3(14.0, -14.0, 0.0); });
  EXPECT_EQ(out.state->mode(), tt::RIG_MODE_ENABLED) << out.state->fault_text();
  const auto st = core.take_statistics();
  EXPECT_NEAR(st.force_mismatch_moving_max, 14.0, 0.05);
}

TEST(BridgeCore, AnAxisThatStopsFollowingItsTargetFaults) {
  BridgeCore core(BridgeConfig{});
  // The axes follow for 0.2 s, then stop (a stuck valve): the target runs away at 0.1 m/s, so the error passes
  // 30 mm at 0.5 s and the fault is due 0.1 s later.
  const auto [out, t] = follow_stream(
      core, 0.1, 2.0, [](double) { return tt::Vec3::Zero(); }, [](double s) { return 0.1 * std::min(s, 0.2); });
  ASSERT_EQ(out.state->mode(), tt::RIG_MODE_FAULT);
  EXPECT_EQ(out.state->fault_flags(), tt::RIG_FAULT_CONTROLLER) << out.state->fault_text();
  EXPECT_NE(out.state->fault_text().find("axis 0 does not follow"), std::string::npos) << out.state->fault_text();
  EXPECT_GE(t, 0.5 + 0.1);
  EXPECT_LE(t, 0.5 + 0.1 + 0.006);
  ASSERT_TRUE(out.write);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(control_of(*out.write, i), 0) << "the fault's own cycle writes no command";
}

TEST(BridgeCore, RepliesSlowerThanTheRoundTripBoundForItsTimeFault) {
  BridgeConfig config;  // 10 ms for 0.2 s
  BridgeCore core(config);
  std::int64_t t = 0;
  std::uint16_t hb = 0;
  run(core, t, hb, 10 * kMs);
  // Under the bound, or over it now and then (a starved cycle): no fault.
  tt::bridge::CycleOutput out;
  for (int k = 0; k < 500; ++k, t += 2 * kMs) out = core.cycle(t, t, status_at_rest(++hb, k % 2), k % 5 == 0 ? 0.05 : 0.009);
  EXPECT_EQ(out.state->mode(), tt::RIG_MODE_DISABLED) << out.state->fault_text();
  // Every read 15 ms (one each 30 ms, as a 15 ms reply and a 15 ms write take): fault after 0.2 s.
  double faulted_after = -1.0;
  for (int k = 0; k < 20 && faulted_after < 0; ++k, t += 30 * kMs) {
    out = core.cycle(t, t, status_at_rest(++hb, k % 2), 0.015);
    if (out.state->mode() == tt::RIG_MODE_FAULT) faulted_after = 0.03 * k;
  }
  EXPECT_EQ(out.state->fault_flags(), tt::RIG_FAULT_COMMUNICATION);
  EXPECT_NE(out.state->fault_text().find("replies late: Modbus round trip 15.0 ms, over 10.0 ms"), std::string::npos)
      << out.state->fault_text();
  EXPECT_GE(faulted_after, 0.2);
  EXPECT_LE(faulted_after, 0.2 + 0.03);
}

TEST(BridgeCore, ALateCommandIsExtrapolatedFromTheInstantItIsFor) {
  // Length 0.85 m at 0.1 m/s, arriving 10 ms after its stamp: the target written at arrival is where the
  // command stands now, 0.851 m (the twin's l + rate (now - stamp)); without a comparable stamp, 0.85 m.
  for (const auto& [late_ns, expected] : std::vector<std::pair<std::int64_t, double>>{
           {10 * kMs, 0.851}, {0, 0.85}, {-5 * kMs, 0.85}, {2000 * kMs, 0.85}}) {
    BridgeCore core(BridgeConfig{});
    std::int64_t t = 0;
    std::uint16_t hb = 0;
    run(core, t, hb, 10 * kMs);
    ASSERT_EQ(core.on_request(tt::RIG_REQUEST_ENABLE, t), "");
    ASSERT_TRUE(core.on_command(command(7, 0.85, 0.1), t, late_ns));
    const auto out = core.cycle(t, t, status_at_rest(++hb, 1));
    ASSERT_TRUE(out.write);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(target_of(*out.write, i), expected, 1.5e-6) << "late " << late_ns << " ns";
  }
}

TEST(BridgeCore, ALateStreamIsExtrapolatedAlongItsParabolaForAWhileThenItsTangent) {
  // Two commands 2 ms apart on l(t) = 0.85 + 0.5 a t^2 with a = 10 m/s^2 (rates 0 and 0.02 m/s), the second
  // stamped t1 = 2 ms. Extrapolated 30 ms on: the parabola's own value (a kAccelerationHold of 50 ms covers
  // it), not the tangent's (4.5 mm short); 100 ms on: the parabola for 50 ms, then that tangent.
  const double a = 10.0;
  const double t1 = 0.002;
  auto l_path = [&](double t) { return 0.85 + 0.5 * a * t * t; };
  for (const auto& [ahead_ms, expected] : std::vector<std::pair<int, double>>{
           {30, l_path(t1 + 0.030)},
           {100, l_path(t1 + 0.050) + a * (t1 + 0.050) * 0.050}}) {
    BridgeCore core(BridgeConfig{});
    std::int64_t t = 0;
    std::uint16_t hb = 0;
    run(core, t, hb, 10 * kMs);
    ASSERT_EQ(core.on_request(tt::RIG_REQUEST_ENABLE, t), "");
    tt::ActuatorCommand c0 = command(1, l_path(0.0), 0.0);
    c0.header().stamp_ns(1'000 * kMs);
    tt::ActuatorCommand c1 = command(2, l_path(t1), a * t1);
    c1.header().stamp_ns(1'000 * kMs + 2 * kMs);
    ASSERT_TRUE(core.on_command(c0, t));
    ASSERT_TRUE(core.on_command(c1, t));
    t += ahead_ms * kMs;
    const auto out = core.cycle(t, t, status_at_rest(++hb, 1));
    ASSERT_TRUE(out.write);
    EXPECT_NEAR(target_of(*out.write, 0), expected, 1.5e-6) << ahead_ms << " ms on";
  }
}

TEST(BridgeCore, AStreamThatResumesOffItsExtrapolationIsBlendedInNotStepped) {
  // A stream at 0.1 m/s stops (the target goes on along the tangent), then resumes with a command 5 mm behind
  // where the tangent got to: the written target starts where it was, reaches the new command's path
  // kBlendTime later, moving monotonically towards it, never a 5 mm step between two cycles.
  BridgeCore core(BridgeConfig{});
  std::int64_t t = 0;
  std::uint16_t hb = 0;
  run(core, t, hb, 10 * kMs);
  ASSERT_EQ(core.on_request(tt::RIG_REQUEST_ENABLE, t), "");
  ASSERT_TRUE(core.on_command(command(1, 0.85, 0.1), t));
  t += 40 * kMs;  // 4 mm along the tangent
  double before = target_of(*core.cycle(t, t, status_at_rest(++hb, 1)).write, 0);
  EXPECT_NEAR(before, 0.854, 1.5e-6);
  ASSERT_TRUE(core.on_command(command(2, 0.849, 0.1), t));  // the path is 5 mm behind: 0.849 now
  const double step_max = 0.1 * 2e-3 + 0.005 * 2e-3 / tt::bridge::BridgeCore::kBlendTime + 2e-6;
  for (int k = 0; k <= 20; ++k, t += 2 * kMs) {
    const double target = target_of(*core.cycle(t, t, status_at_rest(++hb, k % 2)).write, 0);
    const double path = 0.849 + 0.1 * 2e-3 * k;
    if (k == 0) {
      EXPECT_NEAR(target, before, 1.5e-6) << "continuous at the resume";
    }
    if (2e-3 * k >= tt::bridge::BridgeCore::kBlendTime) {
      EXPECT_NEAR(target, path, 1.5e-6) << k;
    }
    EXPECT_LE(std::abs(target - before), step_max) << "cycle " << k;
    before = target;
  }
}
