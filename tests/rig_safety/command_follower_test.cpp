// tt::rig::CommandFollower against closed forms: the parabola then the tangent of a late stream, the linear
// decay of a blended step, the hold at the command timeout; its rate against finite differences of its length.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "tt/rig_safety/command_follower.hpp"

using tt::Vec3;
using tt::rig::CommandFollower;

namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr double kTimeout = 0.2;

Vec3 all(double v) { return Vec3::Constant(v); }

double length_at(const CommandFollower& f, std::int64_t t_ns) { return f.target(t_ns).value().length.x(); }
double rate_at(const CommandFollower& f, std::int64_t t_ns) { return f.target(t_ns).value().rate.x(); }

/// Central difference of the target length around t_ns over +-h_ns [m/s].
double length_slope(const CommandFollower& f, std::int64_t t_ns, std::int64_t h_ns = 10'000) {
  return (length_at(f, t_ns + h_ns) - length_at(f, t_ns - h_ns)) / (2e-9 * static_cast<double>(h_ns));
}

}  // namespace

TEST(CommandFollower, NoTargetBeforeTheFirstCommandNorAfterAReset) {
  CommandFollower f(kTimeout);
  EXPECT_FALSE(f.target(0).has_value());
  f.on_command(all(0.5), all(0.0), 1 * kMs, 1 * kMs, 0);
  EXPECT_TRUE(f.target(2 * kMs).has_value());
  f.reset();
  EXPECT_FALSE(f.target(3 * kMs).has_value());
}

TEST(CommandFollower, ALateStreamFollowsItsParabolaForTheAccelerationHoldThenItsTangent) {
  CommandFollower f(kTimeout);
  // Two commands 2 ms apart by stamp: a = (r1 - r0) / 2 ms = 10 m/s^2. The second is 100 mm off the first's
  // extrapolation (more than kBlendMax): taken as it comes, so the target is the closed form from its arrival.
  const double l1 = 0.45, r0 = 0.10, r1 = 0.12, a = (r1 - r0) / 2e-3;
  f.on_command(all(0.35), all(r0), 100 * kMs, 100 * kMs, 0);
  const std::int64_t late = 7 * kMs, arrival = 102 * kMs + late;
  f.on_command(all(l1), all(r1), 102 * kMs, arrival, late);
  EXPECT_NEAR(f.acceleration().x(), a, 1e-9);
  const double hold = CommandFollower::kAccelerationHold;
  for (double tau = 0.007; tau < kTimeout; tau += 0.0013) {  // tau: time since the instant the command is for
    const auto t_ns = 102 * kMs + static_cast<std::int64_t>(std::llround(tau * 1e9));
    const double tau_exact = static_cast<double>(t_ns - 102 * kMs) * 1e-9;
    const double s = std::min(tau_exact, hold);
    const double length_expected = l1 + r1 * tau_exact + a * s * (tau_exact - 0.5 * s);
    const double rate_expected = r1 + a * s;
    EXPECT_NEAR(length_at(f, t_ns), length_expected, 1e-12) << "tau " << tau_exact;
    EXPECT_NEAR(rate_at(f, t_ns), rate_expected, 1e-12) << "tau " << tau_exact;
    EXPECT_NEAR(length_slope(f, t_ns), rate_expected, 1e-6) << "tau " << tau_exact;
    EXPECT_DOUBLE_EQ(f.age(t_ns), tau_exact);
  }
}

TEST(CommandFollower, CommandsTooFarApartOrUnstampedGiveNoAcceleration) {
  CommandFollower f(kTimeout);
  f.on_command(all(0.5), all(0.0), 100 * kMs, 100 * kMs, 0);
  f.on_command(all(0.5), all(0.1), 151 * kMs, 151 * kMs, 0);  // 51 ms > kAccelerationGapMax
  EXPECT_EQ(f.acceleration(), Vec3::Zero());
  f.on_command(all(0.5), all(0.2), 0, 152 * kMs, 0);  // no stamp
  EXPECT_EQ(f.acceleration(), Vec3::Zero());
  f.on_command(all(0.5), all(0.2), 153 * kMs, 153 * kMs, 0);
  f.on_command(all(0.5), all(0.3), 153 * kMs, 154 * kMs, 0);  // same stamp: dt = 0
  EXPECT_EQ(f.acceleration(), Vec3::Zero());
}

TEST(CommandFollower, AStepOffTheExtrapolationIsBlendedInDecayingLinearlyToZeroInTheBlendTime) {
  CommandFollower f(kTimeout);
  f.on_command(all(0.5), all(0.0), 1 * kMs, 1 * kMs, 0);
  const std::int64_t arrival = 10 * kMs;
  const double step = 0.005;  // the new command is 5 mm above where the target stood
  const double before = length_at(f, arrival);
  f.on_command(all(0.5 + step), all(0.0), 2 * kMs, arrival, 0);
  EXPECT_NEAR(length_at(f, arrival), before, 1e-15) << "no step at the arrival";
  const double blend = CommandFollower::kBlendTime;
  for (std::int64_t dt = 0; dt <= 60 * kMs; dt += kMs / 2) {
    const double s = static_cast<double>(dt) * 1e-9;
    const double left = s < blend ? 1.0 - s / blend : 0.0;  // fraction of the step still blended
    EXPECT_NEAR(length_at(f, arrival + dt), 0.5 + step - step * left, 1e-12) << "after " << s << " s";
    EXPECT_NEAR(rate_at(f, arrival + dt), s < blend ? step / blend : 0.0, 1e-12) << "after " << s << " s";
    if (s > 1e-4 && std::abs(s - blend) > 1e-4) {  // the slope away from the kinks at the blend's ends
      EXPECT_NEAR(length_slope(f, arrival + dt), rate_at(f, arrival + dt), 1e-6);
    }
  }
}

TEST(CommandFollower, AStepLargerThanTheBlendMaximumIsTakenAsItComes) {
  CommandFollower f(kTimeout);
  f.on_command(all(0.5), all(0.0), 1 * kMs, 1 * kMs, 0);
  f.on_command(all(0.5 + 1.5 * CommandFollower::kBlendMax), all(0.0), 2 * kMs, 10 * kMs, 0);
  EXPECT_NEAR(length_at(f, 10 * kMs), 0.5 + 1.5 * CommandFollower::kBlendMax, 1e-15);
  EXPECT_EQ(f.target(10 * kMs)->rate, Vec3::Zero());
}

TEST(CommandFollower, AStoppedStreamHoldsWhereItsRampIsAtTheTimeout) {
  CommandFollower f(kTimeout);
  const double rate = 3e-3;
  const std::int64_t late = 4 * kMs, arrival = 1000 * kMs;
  f.on_command(all(0.5), all(rate), arrival - late, arrival, late);
  const std::int64_t for_ns = arrival - late;
  for (std::int64_t dt = 0; dt <= 190 * kMs; dt += 10 * kMs) {
    EXPECT_NEAR(length_at(f, for_ns + dt), 0.5 + rate * static_cast<double>(dt) * 1e-9, 1e-12);
    EXPECT_DOUBLE_EQ(rate_at(f, for_ns + dt), rate);
  }
  for (const std::int64_t dt : {201 * kMs, 500 * kMs, 10'000 * kMs}) {
    EXPECT_NEAR(length_at(f, for_ns + dt), 0.5 + rate * kTimeout, 1e-12);
    EXPECT_EQ(f.target(for_ns + dt)->rate, Vec3::Zero());
  }
}

TEST(CommandFollower, AStreamResumingAfterTheHoldIsBlendedInFromTheHeldTarget) {
  // The settling sway of a finished goal (4 mm/s) held at the timeout; the next goal starts 2 s later 1 mm
  // from the held target. Its first command starts from the held target, not from where the old ramp would be
  // by then (8 mm further: a step).
  CommandFollower f(kTimeout);
  f.on_command(all(0.5), all(4e-3), 1 * kMs, 1 * kMs, 0);
  const double held = 0.5 + 4e-3 * kTimeout;
  const std::int64_t arrival = 2001 * kMs;
  f.on_command(all(held + 1e-3), all(0.0), arrival, arrival, 0);
  EXPECT_NEAR(length_at(f, arrival), held, 1e-12);
  EXPECT_NEAR(length_at(f, arrival + 15 * kMs), held + 0.5e-3, 1e-12);
  EXPECT_NEAR(length_at(f, arrival + 30 * kMs), held + 1e-3, 1e-12);
}

TEST(CommandFollower, ALatenessOutsideItsRangeIsTakenAsNone) {
  for (const std::int64_t late : {std::int64_t{-5} * kMs, CommandFollower::kLateMax + 1}) {
    CommandFollower f(kTimeout);
    f.on_command(all(0.5), all(0.1), 1 * kMs, 1000 * kMs, late);
    EXPECT_NEAR(length_at(f, 1000 * kMs), 0.5, 1e-15) << "late " << late;
    EXPECT_DOUBLE_EQ(f.age(1010 * kMs), 0.01);
  }
  CommandFollower f(kTimeout);
  f.on_command(all(0.5), all(0.1), 1 * kMs, 1000 * kMs, CommandFollower::kLateMax);
  EXPECT_NEAR(length_at(f, 1000 * kMs), 0.5 + 0.1 * 0.1, 1e-12);
}

TEST(CommandFollower, AResetForgetsTheAccelerationAndTheBlend) {
  CommandFollower f(kTimeout);
  f.on_command(all(0.5), all(0.0), 1 * kMs, 1 * kMs, 0);
  f.on_command(all(0.501), all(0.02), 2 * kMs, 2 * kMs, 0);
  ASSERT_NE(f.acceleration(), Vec3::Zero());
  f.reset();
  EXPECT_EQ(f.acceleration(), Vec3::Zero());
  f.on_command(all(0.502), all(0.04), 3 * kMs, 3 * kMs, 0);
  EXPECT_EQ(f.acceleration(), Vec3::Zero());
  EXPECT_NEAR(length_at(f, 3 * kMs), 0.502, 1e-15);
  EXPECT_NEAR(rate_at(f, 3 * kMs), 0.04, 1e-15);
}

TEST(CommandFollower, ANonPositiveOrNonFiniteTimeoutIsAConfigurationError) {
  for (const double t : {0.0, -0.1, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()})
    EXPECT_THROW((void)CommandFollower{t}, std::invalid_argument) << t;
}

TEST(CommandFollower, AStreamAtRestIsExtrapolatedAlongItsTangentOnly) {
  // The settling sway after a goal: rates below the moving rate, accelerating at 0.5 m/s^2. The stream ended:
  // 0.1 s on, the target is the tangent's l + r t (0.2 mm), not the parabola's 2.7 mm.
  CommandFollower f(kTimeout);
  const double r1 = 0.002;
  ASSERT_LT(r1, tt::rig::kMovingRate);
  f.on_command(all(0.5), all(0.001), 1 * kMs, 1 * kMs, 0);
  f.on_command(all(0.5), all(r1), 3 * kMs, 3 * kMs, 0);
  EXPECT_EQ(f.acceleration(), Vec3::Zero());
  EXPECT_NEAR(length_at(f, 103 * kMs), 0.5 + r1 * 0.1, 1e-12);
  EXPECT_NEAR(rate_at(f, 103 * kMs), r1, 1e-15);
  // One actuator still moving: the stream moves, and its acceleration is followed.
  f.on_command(all(0.5), Vec3(0.002, 0.003, 1.01 * tt::rig::kMovingRate), 5 * kMs, 5 * kMs, 0);
  EXPECT_GT(f.acceleration().z(), 1.0);
}

TEST(CommandFollower, AStepOfMicronsIsTakenAtOnceNotBlended) {
  // A consistent stream's own extrapolation error: blended, steps like it would add up to a lag.
  CommandFollower f(kTimeout);
  f.on_command(all(0.5), all(0.0), 1 * kMs, 1 * kMs, 0);
  const double step = 0.5 * CommandFollower::kBlendMin;
  f.on_command(all(0.5 + step), all(0.0), 2 * kMs, 10 * kMs, 0);
  EXPECT_NEAR(length_at(f, 10 * kMs), 0.5 + step, 1e-15);
  EXPECT_EQ(f.target(10 * kMs)->rate, Vec3::Zero());
}
