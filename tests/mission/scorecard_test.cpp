#include <gtest/gtest.h>

#include <cmath>

#include "tt/mission/scorecard.hpp"

namespace tt::mission {
namespace {

// A circle of radius R at angular rate w: position, velocity and acceleration in closed form.
struct Circle {
  double R{0.2}, w{2 * M_PI};
  std::array<double, 3> p(double t) const { return {R * std::cos(w * t), R * std::sin(w * t), 0.4}; }
  std::array<double, 3> v(double t) const { return {-R * w * std::sin(w * t), R * w * std::cos(w * t), 0.0}; }
  std::array<double, 3> a(double t) const { return {-R * w * w * std::cos(w * t), -R * w * w * std::sin(w * t), 0.0}; }
};

constexpr std::int64_t kPeriod = 2'000'000;

TEST(Scorecard, SimTimeStampsCoincideAndAKnownOffsetIsTheError) {
  const Circle c;
  TrajectoryRecorder rec("c");
  for (std::int64_t k = 0; k <= 1000; ++k) {
    const double t = static_cast<double>(k * kPeriod) * 1e-9;
    rec.add_setpoint(k * kPeriod, c.p(t), c.v(t), c.a(t), true);
    auto truth = c.p(t);
    truth[2] += 1e-4;  // the rig 0.1 mm high
    rec.add_truth(k * kPeriod, truth, {70.0 + t, 80.0, 90.0}, {46.0, 45.0 - t, 50.0});
  }
  const TrajectoryScore s = rec.score(1.0);
  EXPECT_EQ(s.samples, 501u);  // t from 1 s to 2 s
  EXPECT_NEAR(s.max_error_m, 1e-4, 1e-12);
  EXPECT_NEAR(s.rms_error_m, 1e-4, 1e-12);
  EXPECT_NEAR(s.force_range_N[0][0], 71.0, 1e-9);
  EXPECT_NEAR(s.force_range_N[0][1], 72.0, 1e-9);
  EXPECT_NEAR(s.min_tension_N, 43.0, 1e-9);
}

TEST(Scorecard, WallTimeTruthBetweenSetpointsIsComparedWithThePathAtItsOwnStamp) {
  const Circle c;
  TrajectoryRecorder rec("c");
  for (std::int64_t k = 0; k <= 1000; ++k) {
    const double t = static_cast<double>(k * kPeriod) * 1e-9;
    rec.add_setpoint(k * kPeriod, c.p(t), c.v(t), c.a(t), true);
  }
  // The twin ticks at 1 kHz with a phase of its own: its truth lies exactly on the circle.
  for (std::int64_t k = 0; k < 2000; ++k) {
    const std::int64_t stamp = k * 1'000'000 + 337'000;
    rec.add_truth(stamp, c.p(static_cast<double>(stamp) * 1e-9), {0, 0, 0}, {0, 0, 0});
  }
  const TrajectoryScore s = rec.score(0.5);
  EXPECT_GT(s.samples, 1400u);
  // Carrying the setpoint by v and a over < 2 ms leaves only the third-order term R w^3 dt^3 / 6.
  EXPECT_LT(s.max_error_m, 0.2 * std::pow(2 * M_PI, 3) * std::pow(2e-3, 3) / 6 * 1.01);
  // A truth sample after a gap in the setpoints is not scored.
  TrajectoryRecorder gap("g");
  gap.add_setpoint(0, c.p(0), c.v(0), c.a(0), true);
  gap.add_setpoint(1'000'000'000, c.p(1), c.v(1), c.a(1), true);
  gap.add_truth(500'000'000, {9, 9, 9}, {0, 0, 0}, {0, 0, 0});
  EXPECT_EQ(gap.score(0.0).samples, 0u);
}

TEST(Scorecard, LatencyPercentiles) {
  std::vector<double> v;
  for (int i = 1; i <= 100; ++i) v.push_back(i);
  const LatencyStats s = latency_stats(v);
  EXPECT_EQ(s.count, 100u);
  EXPECT_EQ(s.p50_us, 51);
  EXPECT_EQ(s.p99_us, 100);
  EXPECT_EQ(s.max_us, 100);
}

// The rig figures of the rigs section, against closed forms: commands along l_c(t) = L + a sin(w t) at 500 Hz, a
// rig whose measurement lags by a design offset d(t) = b cos(w t) (what tt-ik's compensation looks like), stamped
// with a phase of its own; one disturbance of 2 mm at one state; a pose estimate 0.5 mm off the truth.
TEST(Scorecard, FollowingErrorItsChangeOverAPeriodAndTheEstimateError) {
  constexpr double kL = 0.8, kA = 0.05, kB = 1e-3, kW = 2 * M_PI;
  const auto commanded = [&](double t) { return kL + kA * std::sin(kW * t); };
  const auto rate = [&](double t) { return kA * kW * std::cos(kW * t); };
  const auto offset = [&](double t) { return kB * std::cos(kW * t); };
  TrajectoryRecorder rec("c");
  for (std::int64_t k = 0; k <= 1500; ++k) {
    const double t = static_cast<double>(k * kPeriod) * 1e-9;
    rec.add_setpoint(k * kPeriod, {0, 0, 0.4}, {0, 0, 0}, {0, 0, 0}, true);
    rec.add_command(k * kPeriod, {commanded(t), commanded(t), commanded(t)}, {rate(t), rate(t), rate(t)});
    rec.add_truth(k * kPeriod, {0.01 * t, 0, 0.4}, {0, 0, 0}, {0, 0, 0});
  }
  const std::int64_t disturbed = 1'200'000'000 + 700'000;
  for (std::int64_t k = 0; k < 1500; ++k) {
    const std::int64_t stamp = k * kPeriod + 700'000;
    const double t = static_cast<double>(stamp) * 1e-9;
    const double l = commanded(t) - offset(t) + (stamp == disturbed ? 2e-3 : 0.0);
    rec.add_state(stamp, {l, l, l}, {0.01 * t + 5e-4, 0, 0.4}, true);
  }
  const TrajectoryScore s = rec.score(1.0);
  // States from 1 s to 3 s less the last 0.7 ms; the change needs the state one period before.
  EXPECT_EQ(s.following_error_m.count, 1000u);
  EXPECT_EQ(s.following_error_change_m.count, 1000u);
  // |d| over a period: its median is b cos(pi/4), its max b; Hermite between commands 2 ms apart errs by
  // a w^4 h^4 / 384 ~ 1e-12 m.
  EXPECT_NEAR(s.following_error_m.p50, kB * std::cos(M_PI / 4), 2e-5);
  EXPECT_NEAR(s.following_error_m.max, 2e-3 - offset(static_cast<double>(disturbed) * 1e-9), 1e-9);
  // The design offset repeats; the disturbance does not: the disturbed state and the one a period after it
  // each change by 2 mm, every other state by nothing.
  EXPECT_NEAR(s.following_error_change_m.max, 2e-3, 1e-8);
  EXPECT_LT(s.following_error_change_m.p99, 1e-8);
  EXPECT_NEAR(s.estimate_error_m.p50, 5e-4, 1e-12);
  EXPECT_NEAR(s.estimate_error_m.max, 5e-4, 1e-12);
  EXPECT_EQ(s.estimate_error_m.count, 1000u);
  // No commands: no following error scored (a check without samples must not pass for one with them).
  TrajectoryRecorder bare("b");
  bare.add_setpoint(0, {0, 0, 0.4}, {0, 0, 0}, {0, 0, 0}, true);
  bare.add_setpoint(2'000'000'000, {0, 0, 0.4}, {0, 0, 0}, {0, 0, 0}, true);
  bare.add_state(1'500'000'000, {1, 1, 1}, {0, 0, 0}, false);
  EXPECT_EQ(bare.score(1.0).following_error_m.count, 0u);
  EXPECT_EQ(bare.score(1.0).estimate_error_m.count, 0u);
}

TEST(Scorecard, RigsSectionPutsBothPathsSideBySide) {
  const auto summary = [](const char* backend, double max_error) {
    TrajectoryScore t;
    t.name = "eq31";
    t.max_error_m = max_error;
    t.following_error_m.p99 = 2 * max_error;
    return nlohmann::json{{"label", backend},
                          {"time_base", "wall"},
                          {"rig", {{"backend", backend}, {"actuator_model", "hydraulic"}}},
                          {"trajectories", nlohmann::json::array({to_json(t)})},
                          {"deadline_misses", 3},
                          {"deadline_period_s", 0.002},
                          {"rig_state_deadlines_missed", 0},
                          {"latency_us", to_json(LatencyStats{})}};
  };
  const nlohmann::json rigs = rigs_section(summary("twin", 1e-4), summary("hardware", 3e-4));
  ASSERT_TRUE(rigs.contains("twin"));
  ASSERT_TRUE(rigs.contains("bridge"));
  EXPECT_EQ(rigs["twin"]["trajectories"]["eq31"]["tracking_error_max_m"], 1e-4);
  EXPECT_EQ(rigs["bridge"]["trajectories"]["eq31"]["tracking_error_max_m"], 3e-4);
  EXPECT_EQ(rigs["bridge"]["trajectories"]["eq31"]["following_error_p99_m"], 6e-4);
  EXPECT_EQ(rigs["bridge"]["deadline_misses"], 3);
}

}  // namespace
}  // namespace tt::mission
