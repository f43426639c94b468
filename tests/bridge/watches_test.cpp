// The bridge's supervision watches one by one: each returns its fault once its condition has held for its
// time, not before, and forgets on reset (the whole cycle is bridge_core_test's).
#include <gtest/gtest.h>

#include "tt/modbus_map/register_map.hpp"
#include "tt/msgs/RigState.h"
#include "tt/bridge/watches.hpp"

namespace tt::bridge {
namespace {

constexpr std::int64_t kMs = 1'000'000;

TEST(Watches, HeartbeatFaultsOnlyAfterItsTimeoutAndDatesARepeatedMeasurementByItsFirstRead) {
  HeartbeatWatch w(0.05);
  w.restart(7, 0, 1000);
  EXPECT_FALSE(w.update(7, 50 * kMs, 2000));  // exactly the timeout: not over it
  EXPECT_EQ(w.measurement_stamp_ns(), 1000);   // a repeat keeps its first stamp
  const auto f = w.update(7, 51 * kMs, 3000);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->cause, FaultCause::heartbeat);
  EXPECT_EQ(f->bits, tt::RIG_FAULT_CONTROLLER);
  EXPECT_FALSE(w.update(8, 52 * kMs, 4000));
  EXPECT_EQ(w.measurement_stamp_ns(), 4000);
  w.reset(200 * kMs);
  EXPECT_FALSE(w.update(8, 240 * kMs, 5000));
}

// A controller cycling at 1 kHz read every 2 ms: each state is stamped at the instant of the cycle that took it.
TEST(Watches, HeartbeatDatesAMeasurementByTheControllerCycleThatTookIt) {
  HeartbeatWatch w(0.05, 1e-3);
  const std::int64_t t0 = 1'000'000'000;  // cycle 65530 at t0 + 65530 ms; the register wraps on the way
  std::uint16_t hb = 65530;
  w.restart(hb, 0, t0 + 300'000);  // read 0.3 ms after that cycle: the earliest instant the reads allow so far
  const std::int64_t first = w.measurement_stamp_ns();
  for (int k = 1; k <= 5; ++k) {
    hb = static_cast<std::uint16_t>(hb + 2);
    // Later reads lag the cycle by 0.1 ms: the dating moves to the earlier offset (0.2 ms earlier).
    EXPECT_FALSE(w.update(hb, k * 2 * kMs, t0 + k * 2 * kMs + 100'000));
    EXPECT_NEAR(static_cast<double>(w.measurement_stamp_ns()), static_cast<double>(t0 + k * 2 * kMs + 100'000), 1e3);
  }
  EXPECT_EQ(first, t0 + 300'000);
  // The controller's cycles ran late: the read at 12 ms finds the cycle of 11 ms, not that of 12 ms; the plant
  // it reports is the plant at 11 ms.
  hb = static_cast<std::uint16_t>(65530 + 11);
  EXPECT_FALSE(w.update(hb, 12 * kMs, t0 + 12 * kMs + 100'000));
  EXPECT_NEAR(static_cast<double>(w.measurement_stamp_ns()), static_cast<double>(t0 + 11 * kMs + 100'000), 1e3);
  // Caught up: the next read is on time again. (Within 1 us: the offset may drift by 1e-4 of the time between
  // reads.)
  hb = static_cast<std::uint16_t>(65530 + 14);
  EXPECT_FALSE(w.update(hb, 14 * kMs, t0 + 14 * kMs + 100'000));
  EXPECT_NEAR(static_cast<double>(w.measurement_stamp_ns()), static_cast<double>(t0 + 14 * kMs + 100'000), 1e3);
  // A controller restarted (heartbeat from 0): far behind the offset, the dating starts again from the read.
  EXPECT_FALSE(w.update(0, 500 * kMs, t0 + 500 * kMs));
  EXPECT_NEAR(static_cast<double>(w.measurement_stamp_ns()), static_cast<double>(t0 + 500 * kMs), 1e3);
  // Without a period the stamp is the read's.
  HeartbeatWatch plain(0.05);
  plain.restart(1, 0, 123);
  EXPECT_FALSE(plain.update(2, 2 * kMs, 456));
  EXPECT_EQ(plain.measurement_stamp_ns(), 456);
}

TEST(Watches, RoundTripNeedsThreeSlowReadsOverItsTime) {
  RoundTripWatch w(0.01, 0.2);
  EXPECT_FALSE(w.update(0.02, 0));
  EXPECT_FALSE(w.update(0.02, 300 * kMs));  // two reads: not a trend yet
  const auto f = w.update(0.02, 301 * kMs);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->cause, FaultCause::late_replies);
  EXPECT_EQ(f->bits, tt::RIG_FAULT_COMMUNICATION);
  EXPECT_FALSE(w.update(0.001, 302 * kMs));  // a fast read resets
  EXPECT_FALSE(w.update(0.02, 303 * kMs));
  RoundTripWatch off(0.0, 0.2);
  for (int k = 0; k < 10; ++k) EXPECT_FALSE(off.update(1.0, k * 100 * kMs));
}

TEST(Watches, StalenessCountsInTransducerCounts) {
  StalenessWatch w(2, 0.2);
  w.restart(0.8, 0);
  for (int k = 1; k < StalenessWatch::kStaleReadsMin; ++k) EXPECT_FALSE(w.update(0.8, k * kMs));
  EXPECT_FALSE(w.update(0.8 + 0.4 * modbus_map::kLengthPerCount, 200 * kMs));  // the same count
  const auto f = w.update(0.8, 201 * kMs);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->cause, FaultCause::sensor_frozen);
  EXPECT_EQ(f->axis, 2);
  EXPECT_FALSE(w.update(0.8 + modbus_map::kLengthPerCount, 202 * kMs));  // one count: alive
  EXPECT_FALSE(w.update(0.8 + modbus_map::kLengthPerCount, 402 * kMs));
  StalenessWatch off(0, 0.0);
  off.restart(0.8, 0);
  EXPECT_FALSE(off.update(0.8, 10'000 * kMs));
}

// Replies 14 ms late and more: few reads in the stale time. A still plant's count standing over 7 of them is
// no frozen transducer; over as many reads as a live one dithers within, it is.
TEST(Watches, StalenessNeedsEnoughReadsNotOnlyTime) {
  StalenessWatch w(1, 0.2);
  w.restart(0.8, 0);
  for (int k = 1; k <= 8; ++k) EXPECT_FALSE(w.update(0.8, k * 28 * kMs));  // 224 ms, 8 reads
  std::optional<tt::bridge::Fault> f;
  for (int k = 9; k <= StalenessWatch::kStaleReadsMin && !f; ++k) f = w.update(0.8, k * 28 * kMs);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->cause, FaultCause::sensor_frozen);
}

TEST(Watches, ForceMismatchMustHoldForItsTimeAndAnUncheckedCycleResetsIt) {
  ForceWatch w(0.1);
  EXPECT_FALSE(w.update(20.0, 15.0, true, 0));
  EXPECT_FALSE(w.update(20.0, 15.0, true, 99 * kMs));
  auto f = w.update(20.0, 15.0, true, 100 * kMs);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->bits, tt::RIG_FAULT_FORCE_LIMIT);
  EXPECT_NE(f->reason.find("while moving by 20.0 N"), std::string::npos) << f->reason;
  EXPECT_FALSE(w.update(std::nullopt, 15.0, false, 150 * kMs));  // no check this cycle
  EXPECT_FALSE(w.update(20.0, 15.0, false, 160 * kMs));
  f = w.update(20.0, 15.0, false, 260 * kMs);
  ASSERT_TRUE(f);
  EXPECT_NE(f->reason.find("at rest by 20.0 N"), std::string::npos) << f->reason;
}

TEST(Watches, FollowingErrorPerAxisAndOffWhenNotFollowing) {
  FollowingWatch w(1, 0.03, 0.1);
  EXPECT_FALSE(w.update(0.84, 0.80, 0));
  EXPECT_FALSE(w.update(0.84, 0.80, 99 * kMs));
  const auto f = w.update(0.84, 0.80, 100 * kMs);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->cause, FaultCause::following_error);
  EXPECT_EQ(f->axis, 1);
  EXPECT_FALSE(w.update(std::nullopt, 0.80, 101 * kMs));  // disabled: forgets
  EXPECT_FALSE(w.update(0.84, 0.80, 150 * kMs));
  EXPECT_FALSE(w.update(0.82, 0.80, 300 * kMs));  // within the bound: forgets
}

}  // namespace
}  // namespace tt::bridge
