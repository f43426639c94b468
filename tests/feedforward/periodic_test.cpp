// The periodic orientation motion along the paper's trajectories (PHYSICS.md §5): the shooting solution
// repeats, it is what the damped forward integration settles to, and it reproduces the published facts
// (exact feed-forward tilts 3.7-7.1 deg, 11.2 deg with gravity on eq. 31, actuators in compression 69-110 N).

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <gtest/gtest.h>

#include "tt/feedforward/periodic.hpp"

namespace tt::feedforward {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

double rotation_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return Eigen::AngleAxisd(a.conjugate() * b).angle();
}

struct Ranges {
  double tilt_max{0.0};
  double force_min{1e300};
  double force_max{-1e300};
};

/// Tilt and force ranges over one period sampled at 1 kHz from a periodic state.
Ranges ranges_over_period(const FeedForwardModel& model, const CentroidPath& path, OrientationState s) {
  Ranges out;
  const double t0 = s.time;
  for (int i = 0; i <= 1000; ++i) {
    const double t = t0 + i * 1e-3;
    if (i > 0) s = advance_along(model, s, path, t);
    const Evaluation e = evaluate(model, s, path(t));
    EXPECT_EQ(e.status, Status::ok);
    out.tilt_max = std::max(out.tilt_max, e.tilt);
    out.force_min = std::min(out.force_min, e.force.minCoeff());
    out.force_max = std::max(out.force_max, e.force.maxCoeff());
  }
  return out;
}

PeriodicResult solve(const FeedForwardModel& model, const CentroidPath& path) {
  const PeriodicResult result =
      find_periodic_orientation(model, path, 0.0, 1.0, equilibrium_state(model, path(0.0)));
  EXPECT_TRUE(result.converged);
  return result;
}

FeedForwardModel with_gravity() {
  FeedForwardModel model = paper_servo_model();
  model.gravity = true;
  return model;
}

// Re-integrate one period with a different (finer) step than the search used: the motion must repeat.
TEST(PeriodicOrientation, ShootingSolutionRepeatsAfterOnePeriod) {
  for (const auto& path : {paper_eq31_path(), paper_eq32_path()}) {
    const FeedForwardModel model = paper_servo_model();
    const PeriodicResult result = solve(model, path);
    const OrientationState end = advance_along(model, result.state, path, 1.0, 2.5e-4);
    EXPECT_LT(rotation_between(result.state.q_world_platform, end.q_world_platform), 1e-9);
    EXPECT_LT((end.omega_platform - result.state.omega_platform).norm(), 1e-8);
    // Not trivially periodic: the orientation really moves during the period.
    const OrientationState half = advance_along(model, result.state, path, 0.5);
    EXPECT_GT(rotation_between(result.state.q_world_platform, half.q_world_platform), 0.01);
  }
}

// The spring dampers make the periodic motion attracting: plain forward integration from rest, with no
// Newton at all, settles onto the shooting solution (eq. 31 contracts by ~0.88 per period).
TEST(PeriodicOrientation, DampedForwardIntegrationFromRestSettlesOntoShootingSolution) {
  const FeedForwardModel model = paper_servo_model();
  const CentroidPath path = paper_eq31_path();
  const PeriodicResult result = solve(model, path);
  EXPECT_LT(result.floquet_moduli.maxCoeff(), 0.95);
  OrientationState s = equilibrium_state(model, path(0.0));
  const double initial_gap = rotation_between(s.q_world_platform, result.state.q_world_platform);
  constexpr int kPeriods = 200;
  s = advance_along(model, s, path, static_cast<double>(kPeriods));
  EXPECT_GT(initial_gap, 1e-2);
  EXPECT_LT(rotation_between(s.q_world_platform, result.state.q_world_platform), 1e-8);
  EXPECT_LT((s.omega_platform - result.state.omega_platform).norm(), 1e-7);
}

TEST(PeriodicOrientation, FloquetModuliBelowOneOnBothPaperTrajectories) {
  for (const auto& path : {paper_eq31_path(), paper_eq32_path()}) {
    const PeriodicResult result = solve(paper_servo_model(), path);
    EXPECT_LT(result.floquet_moduli.maxCoeff(), 1.0);
    EXPECT_GT(result.floquet_moduli.minCoeff(), 0.0);
  }
}

TEST(PeriodicOrientation, Eq31TiltsAtMostAbout7Point1DegAndKeepsActuatorsInCompression) {
  const FeedForwardModel model = paper_servo_model();
  const CentroidPath path = paper_eq31_path();
  const Ranges r = ranges_over_period(model, path, solve(model, path).state);
  EXPECT_NEAR(r.tilt_max, 7.1 * kDeg, 0.2 * kDeg);
  EXPECT_NEAR(r.force_min, 69.0, 1.0);
  EXPECT_GT(r.force_min, 0.0);
}

TEST(PeriodicOrientation, Eq32TiltsAtMostAbout3Point7Deg) {
  const FeedForwardModel model = paper_servo_model();
  const CentroidPath path = paper_eq32_path();
  const Ranges r = ranges_over_period(model, path, solve(model, path).state);
  EXPECT_NEAR(r.tilt_max, 3.7 * kDeg, 0.2 * kDeg);
  EXPECT_GT(r.force_min, 69.0);
  EXPECT_LT(r.force_max, 110.0);
}

TEST(PeriodicOrientation, GravityOnEq31TiltsAbout11Point2Deg) {
  const FeedForwardModel model = with_gravity();
  const CentroidPath path = paper_eq31_path();
  const Ranges r = ranges_over_period(model, path, solve(model, path).state);
  EXPECT_NEAR(r.tilt_max, 11.2 * kDeg, 0.2 * kDeg);
  EXPECT_GT(r.force_min, 69.0);
  EXPECT_LT(r.force_max, 110.0);
}

TEST(PeriodicOrientation, GravityOnEq32PeaksAbout110N) {
  const FeedForwardModel model = with_gravity();
  const CentroidPath path = paper_eq32_path();
  const Ranges r = ranges_over_period(model, path, solve(model, path).state);
  EXPECT_NEAR(r.force_max, 110.0, 1.0);
  EXPECT_GT(r.force_min, 69.0);
}

TEST(PeriodicOrientation, RejectsNonPositivePeriod) {
  const FeedForwardModel model = paper_servo_model();
  EXPECT_THROW((void)find_periodic_orientation(model, paper_eq31_path(), 0.0, 0.0, OrientationState{}),
               std::invalid_argument);
  EXPECT_THROW((void)find_periodic_orientation(model, paper_eq31_path(), 0.0, std::nan(""), OrientationState{}),
               std::invalid_argument);
}

// A path that runs through a singular pose (all actuators in the base plane at z = 0) is reported, not
// iterated on forever.
TEST(PeriodicOrientation, PathThroughSingularPoseReportsNoConvergence) {
  const FeedForwardModel model = paper_servo_model();
  const CentroidPath through_base = [](double t) {
    PathPoint p;
    p.time = t;
    const double w = 2.0 * std::numbers::pi;
    p.centroid.position = {0.0, 0.0, 0.2 * std::cos(w * t)};
    p.centroid.velocity = {0.0, 0.0, -0.2 * w * std::sin(w * t)};
    p.centroid.acceleration = {0.0, 0.0, -0.2 * w * w * std::cos(w * t)};
    return p;
  };
  const PeriodicResult result = find_periodic_orientation(model, through_base, 0.0, 1.0, OrientationState{});
  EXPECT_FALSE(result.converged);
}

}  // namespace
}  // namespace tt::feedforward
