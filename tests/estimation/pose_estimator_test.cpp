// The pose estimator against an independent oracle: the CVODE twin (tt::dynamics, servo and hydraulic) driven
// along the paper's trajectories at full speed by the exact feed-forward, its sensors sampled at 500 Hz with
// Gaussian noise of a fixed seed (plant_run.hpp). The estimator shares no code with the plant: its own
// rigid-body model, its own RK4, forces as inputs.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "plant_run.hpp"
#include "tt/core/statics.hpp"
#include "tt/estimation/pose_estimator.hpp"

namespace tt::estimation {
namespace {

using oracle::Noise;
using oracle::PlantSample;
using oracle::Rig;

// The twin's sensor noise in these tests (tt-twin --sensor-noise-length 1e-5 --sensor-noise-force 0.5):
// 10 um on a length transducer, 0.5 N on a force reading; rates as the twin reports them (exact).
constexpr Noise kSensorNoise{1e-5, 0.5, 0.0};

struct Score {
  int samples{0};
  int dynamic_samples{0};
  double error_max{0.0};          ///< |r_est - r_true| [m]
  double error_p50{0.0};
  double quasi_static_max{0.0};   ///< the fallback's error over the same samples [m]
  double velocity_error_max{0.0}; ///< |v_est - v_true| [m/s]
};

std::string fmt_sci(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3e", x);
  return text;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

// Scores the samples at t >= score_from (the estimator runs from the first sample on).
Score run_estimator(const EstimatorModel& model, const std::vector<PlantSample>& run, double score_from) {
  validate(model);
  EstimatorState state;
  Score score;
  std::vector<double> errors;
  for (const PlantSample& s : run) {
    const Estimate e = update(model, state, s.measurement);
    if (s.truth.t < score_from - 1e-9) continue;
    ++score.samples;
    if (e.kind == EstimateKind::dynamic) ++score.dynamic_samples;
    const double error = (e.r_world - s.truth.r_world).norm();
    errors.push_back(error);
    score.error_max = std::max(score.error_max, error);
    score.velocity_error_max = std::max(score.velocity_error_max, (e.v_world - s.truth.v_world).norm());
    const Estimate q = quasi_static_estimate(model, s.measurement.length);
    score.quasi_static_max = std::max(score.quasi_static_max, (q.r_world - s.truth.r_world).norm());
  }
  score.error_p50 = percentile(errors, 0.5);
  return score;
}

void report(const Score& s) {
  ::testing::Test::RecordProperty("samples", s.samples);
  ::testing::Test::RecordProperty("error_p50_mm", std::to_string(s.error_p50 * 1e3));
  ::testing::Test::RecordProperty("error_max_mm", std::to_string(s.error_max * 1e3));
  ::testing::Test::RecordProperty("quasi_static_max_mm", std::to_string(s.quasi_static_max * 1e3));
  std::printf("samples %d (dynamic %d): error p50 %.4f mm, max %.4f mm; velocity max %.4f m/s; quasi-static max %.3f mm\n",
              s.samples, s.dynamic_samples, s.error_p50 * 1e3, s.error_max * 1e3, s.velocity_error_max,
              s.quasi_static_max * 1e3);
}

Score full_speed(Rig rig, const feedforward::CentroidPath& path) {
  // Another noise sequence on each plant.
  const std::vector<PlantSample> run =
      oracle::run_plant(rig, path, kSensorNoise, 4.0, 0.002, rig == Rig::servo ? 31U : 32U);
  const dynamics::Model plant = oracle::plant_model(rig, oracle::feedforward_model(rig));
  // The filter starts on the first sample, mid-motion, 11-18 mm off at the quasi-static pose; it has
  // converged within two periods. Scored over periods 3-4 (1001 samples).
  const Score s = run_estimator(oracle::estimator_model(rig, plant, kSensorNoise), run, 2.0);
  report(s);
  return s;
}

// Measured (these seeds, 500 Hz, noise 1e-5 m and 0.5 N), max error over periods 3-4: servo eq. 31 0.074 mm
// (p50 0.036), eq. 32 0.157 mm (p50 0.065); hydraulic eq. 31 0.074 mm (p50 0.033), eq. 32 0.146 mm
// (p50 0.061). The quasi-static estimate is 13-18 mm off. Bound: 0.2 mm, the target, 1.3-2.7 times the measured.
constexpr double kErrorBound = 2e-4;

TEST(PoseEstimator, ServoEq31) {
  const Score s = full_speed(Rig::servo, feedforward::paper_eq31_path());
  EXPECT_EQ(s.samples, 1001);
  EXPECT_EQ(s.dynamic_samples, s.samples);
  EXPECT_LT(s.error_max, kErrorBound);
  EXPECT_GT(s.quasi_static_max, 10.0 * kErrorBound);
}

TEST(PoseEstimator, ServoEq32) {
  const Score s = full_speed(Rig::servo, feedforward::paper_eq32_path());
  EXPECT_EQ(s.samples, 1001);
  EXPECT_EQ(s.dynamic_samples, s.samples);
  EXPECT_LT(s.error_max, kErrorBound);
  EXPECT_GT(s.quasi_static_max, 10.0 * kErrorBound);
}

TEST(PoseEstimator, HydraulicEq31) {
  const Score s = full_speed(Rig::hydraulic, feedforward::paper_eq31_path());
  EXPECT_EQ(s.samples, 1001);
  EXPECT_EQ(s.dynamic_samples, s.samples);
  EXPECT_LT(s.error_max, kErrorBound);
}

TEST(PoseEstimator, HydraulicEq32) {
  const Score s = full_speed(Rig::hydraulic, feedforward::paper_eq32_path());
  EXPECT_EQ(s.samples, 1001);
  EXPECT_EQ(s.dynamic_samples, s.samples);
  EXPECT_LT(s.error_max, kErrorBound);
}

// A platform at rest in a loaded equilibrium (gravity, 1 kg payload, off the axis: tilted and twisted): the
// filter's estimate is the forward statics of the lengths, which the plant's rest pose is.
std::vector<PlantSample> at_rest(const dynamics::Model& plant, const Vec3& r, const Noise& noise, double duration) {
  Vec3 force;
  const dynamics::State initial = dynamics::equilibrium_state(plant, r, &force);
  dynamics::Simulator sim(plant, initial,
                          dynamics::CommandSchedule::constant(dynamics::holding_command(plant, initial, force)));
  std::mt19937_64 rng(7);
  std::vector<PlantSample> out;
  for (int k = 0; k <= static_cast<int>(std::lround(duration / 0.002)); ++k) {
    if (k > 0) {
      EXPECT_TRUE(sim.advance_to(k * 0.002).ok());
    }
    const dynamics::Sample s = sim.sample();
    out.push_back({oracle::sense(Rig::servo, plant, s, noise, rng), s});
  }
  return out;
}

dynamics::Model loaded_servo() {
  dynamics::Model plant = oracle::plant_model(Rig::servo, oracle::feedforward_model(Rig::servo));
  plant.gravity = true;
  plant.payload_mass = 1.0;
  return plant;
}

TEST(PoseEstimator, AtRestEqualsForwardStatics) {
  const dynamics::Model plant = loaded_servo();
  const std::vector<PlantSample> run = at_rest(plant, Vec3(0.08, -0.05, 0.45), Noise{}, 2.0);
  EstimatorModel model = oracle::estimator_model(Rig::servo, plant, Noise{});
  validate(model);
  Wrench load;
  load.force.z() = -plant.total_mass() * plant.gravity_acceleration;
  const StaticsResult statics = forward_statics(plant.mechanism, run.back().measurement.length, load);
  ASSERT_TRUE(statics.exists && statics.converged);
  ASSERT_GT(Eigen::AngleAxisd(statics.pose.A_world_platform).angle(), 0.01);  // a real tilt and twist
  EstimatorState state;
  int dynamic = 0;
  double error_max = 0.0;
  for (const PlantSample& s : run) {
    const Estimate e = update(model, state, s.measurement);
    ASSERT_NE(e.kind, EstimateKind::none);
    if (e.kind == EstimateKind::quasi_static) {
      EXPECT_EQ(e.reason, FallbackReason::starting);
    }
    if (e.kind == EstimateKind::dynamic) ++dynamic;
    error_max = std::max(error_max, (e.r_world - statics.pose.r_world).norm());
    error_max = std::max(error_max, Eigen::AngleAxisd(e.q_world_platform.toRotationMatrix().transpose() *
                                                      statics.pose.A_world_platform).angle() * 0.2);
  }
  RecordProperty("error_max_m", fmt_sci(error_max));
  EXPECT_GT(dynamic, 500);
  // Measured 8.5e-15 m; bound 1e-9 m (the plant's integration tolerance and the statics' Newton tolerance).
  EXPECT_LT(error_max, 1e-9);
}

TEST(PoseEstimator, AtRestWithNoiseStaysAtForwardStatics) {
  const dynamics::Model plant = loaded_servo();
  const std::vector<PlantSample> run = at_rest(plant, Vec3(0.08, -0.05, 0.45), kSensorNoise, 2.0);
  const EstimatorModel model = oracle::estimator_model(Rig::servo, plant, kSensorNoise);
  EstimatorState state;
  int scored = 0;
  double error_max = 0.0;
  for (const PlantSample& s : run) {
    const Estimate e = update(model, state, s.measurement);
    if (e.kind != EstimateKind::dynamic) continue;
    ++scored;
    error_max = std::max(error_max, (e.r_world - s.truth.r_world).norm());
  }
  RecordProperty("error_max_m", fmt_sci(error_max));
  EXPECT_GT(scored, 500);
  // Measured 0.096 mm (the twist is seen through the 0.5 N force noise only); bound 0.2 mm.
  EXPECT_LT(error_max, 2e-4);
}

// The filter's dynamics do not depend on the time origin, so neither may its convergence (it once held a
// negative instant for "not yet settled" and never converged on samples before t = 0).
TEST(PoseEstimator, ConvergesWhateverTheTimeOrigin) {
  const dynamics::Model plant = loaded_servo();
  const std::vector<PlantSample> run = at_rest(plant, Vec3(0.08, -0.05, 0.45), kSensorNoise, 2.0);
  const EstimatorModel model = oracle::estimator_model(Rig::servo, plant, kSensorNoise);
  std::vector<int> first_dynamic;
  for (const double origin : {0.0, -10.0, -1.0, 1e4}) {
    EstimatorState state;
    int index = -1;
    for (int k = 0; k < static_cast<int>(run.size()) && index < 0; ++k) {
      Measurement m = run[k].measurement;
      m.t += origin;
      if (update(model, state, m).kind == EstimateKind::dynamic) index = k;
    }
    first_dynamic.push_back(index);
  }
  ASSERT_GT(first_dynamic[0], 0) << "the filter never converged on a plant at rest";
  // One sample either way: the hold time is compared on instants rounded differently at each origin.
  for (std::size_t i = 1; i < first_dynamic.size(); ++i)
    EXPECT_NEAR(first_dynamic[i], first_dynamic[0], 1) << "time origin " << i;
}

TEST(PoseEstimator, NonFiniteInputFallsBackFlagged) {
  const std::vector<PlantSample> run = oracle::run_plant(Rig::servo, feedforward::paper_eq32_path(), kSensorNoise, 3.0);
  const dynamics::Model plant = oracle::plant_model(Rig::servo, oracle::feedforward_model(Rig::servo));
  const EstimatorModel model = oracle::estimator_model(Rig::servo, plant, kSensorNoise);
  EstimatorState state;
  Estimate e;
  for (const PlantSample& s : run) e = update(model, state, s.measurement);
  ASSERT_EQ(e.kind, EstimateKind::dynamic);

  Measurement bad = run.back().measurement;
  bad.t += 0.002;
  bad.force[1] = std::numeric_limits<double>::quiet_NaN();
  e = update(model, state, bad);
  EXPECT_EQ(e.kind, EstimateKind::quasi_static);
  EXPECT_EQ(e.reason, FallbackReason::non_finite_input);
  EXPECT_TRUE(e.r_world.allFinite());
  EXPECT_FALSE(state.started);

  bad.length[0] = std::numeric_limits<double>::infinity();
  e = update(model, state, bad);
  EXPECT_EQ(e.kind, EstimateKind::none);
  EXPECT_EQ(e.reason, FallbackReason::non_finite_input);

  bad = run.back().measurement;
  bad.t = std::numeric_limits<double>::quiet_NaN();
  e = update(model, state, bad);
  EXPECT_EQ(e.reason, FallbackReason::non_finite_input);

  // The next good sample starts the filter again.
  Measurement good = run.back().measurement;
  good.t += 0.004;
  e = update(model, state, good);
  EXPECT_EQ(e.kind, EstimateKind::quasi_static);
  EXPECT_EQ(e.reason, FallbackReason::starting);
  EXPECT_TRUE(state.started);
}

TEST(PoseEstimator, ForcesThatDisagreeWithTheModelAreCaughtByTheInnovationTest) {
  // A spring breaks in the plant, not in the estimator's model: a converged filter whose innovations stop
  // agreeing falls back, flagged diverged.
  const dynamics::Model plant = loaded_servo();
  std::vector<PlantSample> run = at_rest(plant, Vec3(0.0, 0.0, 0.45), kSensorNoise, 1.5);
  const EstimatorModel model = oracle::estimator_model(Rig::servo, plant, kSensorNoise);
  EstimatorState state;
  Estimate e;
  for (const PlantSample& s : run) e = update(model, state, s.measurement);
  ASSERT_EQ(e.kind, EstimateKind::dynamic);
  dynamics::Model broken = plant;
  broken.spring_stiffness_scale[1] = 0.0;
  Vec3 force;
  const dynamics::State rest = dynamics::equilibrium_state(plant, Vec3(0.0, 0.0, 0.45), &force);
  dynamics::State start = rest;
  start.t = run.back().truth.t;
  dynamics::Simulator sim(broken, start,
                          dynamics::CommandSchedule::constant(dynamics::holding_command(plant, rest, force)));
  std::mt19937_64 rng(11);
  bool diverged = false;
  for (int k = 1; k <= 100 && !diverged; ++k) {
    ASSERT_TRUE(sim.advance_to(start.t + k * 0.002).ok());
    e = update(model, state, oracle::sense(Rig::servo, broken, sim.sample(), kSensorNoise, rng));
    diverged = e.reason == FallbackReason::diverged;
  }
  EXPECT_TRUE(diverged);
  EXPECT_EQ(e.kind, EstimateKind::quasi_static);
}

TEST(PoseEstimator, GapRestartsFromTheQuasiStaticEstimate) {
  const dynamics::Model plant = loaded_servo();
  const std::vector<PlantSample> run = at_rest(plant, Vec3(0.0, 0.05, 0.45), kSensorNoise, 1.0);
  const EstimatorModel model = oracle::estimator_model(Rig::servo, plant, kSensorNoise);
  EstimatorState state;
  for (const PlantSample& s : run) (void)update(model, state, s.measurement);
  Measurement late = run.back().measurement;
  late.t += 2.0 * model.filter.gap_max;
  const Estimate e = update(model, state, late);
  EXPECT_EQ(e.kind, EstimateKind::quasi_static);
  EXPECT_EQ(e.reason, FallbackReason::gap);
  Measurement earlier = late;
  earlier.t -= 0.01;
  EXPECT_EQ(update(model, state, earlier).reason, FallbackReason::time_not_increasing);
}

TEST(PoseEstimator, ValidateNamesTheBadField) {
  EstimatorModel m;
  EXPECT_NO_THROW(validate(m));
  m.noise.force = 0.0;
  EXPECT_THROW(validate(m), std::invalid_argument);
  m = EstimatorModel{};
  m.filter.max_step = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validate(m), std::invalid_argument);
  m = EstimatorModel{};
  m.noise.stamp = -1e-3;
  EXPECT_THROW(validate(m), std::invalid_argument);
  m = EstimatorModel{};
  m.payload_mass = -1.0;
  EXPECT_THROW(validate(m), std::invalid_argument);
}

}  // namespace
}  // namespace tt::estimation
