#include <gtest/gtest.h>

#include <cmath>

#include "scorecard.hpp"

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

}  // namespace
}  // namespace tt::mission
