// tt::calibration on data from the twin rig itself (tt::twin_rig in sim time: the same lockstep, sensors and
// noise as tt-twin), on a rig whose true parameters are off the nominal ones. The oracle is the true model; the
// identifier sees only the measurements and the commands.
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>

#include "tt/calibration/calibration.hpp"
#include "tt/dynamics/simulator.hpp"
#include "tt/twin_rig/twin_rig.hpp"

namespace {

using namespace tt;
using calibration::Parameter;

constexpr double kNoiseLength = 1e-5;  // the estimator tests' sensor noise (tt-twin --sensor-noise-length)
constexpr double kNoiseForce = 0.5;

dynamics::Model nominal_model() {
  dynamics::Model m{};
  m.actuator.kind = ActuatorKind::servo;
  return m;
}

// The test rig: one spring 8 % stiffer, the platform 15 % heavier, spring damping x1.5, servo k_a -20 %,
// c_a +10 %, inertia +10 % about x.
dynamics::Model true_model() {
  dynamics::Model m = nominal_model();
  m.spring_stiffness_scale = Vec3(1.08, 1.0, 0.97);
  m.mechanism.platform.mass = 2.3;
  m.mechanism.spring_damping = 0.75;
  m.mechanism.platform.inertia_body(0, 0) = 0.011;  // a thin plate: I_zz = I_xx + I_yy
  m.mechanism.platform.inertia_body(2, 2) = 0.021;
  m.actuator.servo.k_a = 0.8e5;
  m.actuator.servo.c_a = 660.0;
  return m;
}

// Drives a twin rig of `truth` along `path` with the nominal quasi-static servo commands at 1 kHz, as tt-ik in
// quasi-static mode would, and records what a recorder of tt/rig/state and tt/ik/command would hold.
calibration::Recording record(const dynamics::Model& truth, const std::function<CentroidSample(double)>& path,
                              double duration, std::uint64_t seed, double noise_length = kNoiseLength,
                              double noise_force = kNoiseForce) {
  const dynamics::Model nominal = nominal_model();
  const dynamics::CommandSchedule commands = dynamics::ik_command_schedule(
      nominal.mechanism, path, 1.0 + nominal.mechanism.k / nominal.actuator.servo.k_a);
  twin_rig::Config config;
  config.model = truth;
  config.start = path(0.0).position;
  config.time_base = twin_rig::TimeBase::sim;
  config.noise_length = noise_length;
  config.noise_force = noise_force;
  config.seed = seed;
  config.enabled = true;
  twin_rig::TwinRig rig(config, 0);
  (void)rig.start();
  calibration::Recording rec;
  const int n = static_cast<int>(std::lround(duration * 1000.0));
  for (int k = 1; k <= n; ++k) {
    const double t = k * 1e-3;
    const dynamics::CommandSample c = commands.at(t);
    const twin_rig::Outcome o = rig.on_command(
        {.seq = static_cast<std::uint64_t>(k), .stamp_ns = k * 1'000'000LL, .length = c.length, .rate = c.rate}, 0,
        0);
    if (o.fault) ADD_FAILURE() << "the test rig faulted at t = " << t << ": " << *o.fault;
    rec.commands.push_back({.t = t, .length = c.length, .rate = c.rate});
    const twin_rig::Report r = rig.measure();
    calibration::Measurement m;
    m.t = r.t;
    m.length = r.measured.length;
    m.length_rate = r.measured.length_rate;
    m.force = r.measured.force;
    m.pose_valid = r.estimate.kind != estimation::EstimateKind::none;
    m.r_world = r.estimate.r_world;
    m.q_world_platform = r.estimate.q_world_platform;
    m.v_world = r.estimate.v_world;
    m.omega_body = r.estimate.omega_body;
    rec.measurements.push_back(m);
  }
  return rec;
}

// The tolerances (issue 14, targets): stiffness 0.5 %, mass 1 %, damping 10 %, gains 5 %.
double tolerance_of(Parameter p) {
  switch (p) {
    case Parameter::spring_stiffness_0:
    case Parameter::spring_stiffness_1:
    case Parameter::spring_stiffness_2: return 0.005;
    case Parameter::mass: return 0.01;
    case Parameter::spring_damping: return 0.10;
    case Parameter::servo_stiffness:
    case Parameter::servo_damping: return 0.05;
    default: return 0.10;  // inertia: no target in the issue; 10 % is what "identified" must at least mean
  }
}

TEST(Calibration, RecoversAnOffNominalServoRigFromTheExcitationGoal) {
  const dynamics::Model truth = true_model();
  calibration::Excitation x{};
  x.duration = 8.0;  // shorter than the goal's default, to keep the test quick; still 3-9 periods of each sine
  const calibration::Recording rec =
      record(truth, [&](double t) { return calibration::excitation_path(x, t); }, x.duration, 11);
  calibration::Options options;
  options.on_iteration = [](int i, double cost, double sl, double sf) {
    std::printf("iteration %d: cost %.6g, noise %.3g m, %.3g N\n", i, cost, sl, sf);
  };
  const calibration::Result res = calibration::identify(nominal_model(), rec, options);
  std::printf("status %s: %s\n", calibration::to_string(res.status).c_str(), res.message.c_str());
  std::printf("residual rms: length %.3g m, force %.3g N, actuator %.3g N; %zu samples, %zu residual instants, %d "
              "iterations\n",
              res.residual_rms_length, res.residual_rms_force, res.residual_rms_actuator, res.samples_used,
              res.residual_samples, res.iterations);
  ASSERT_EQ(res.parameters.size(), static_cast<std::size_t>(calibration::kParameterCount));
  for (const auto& e : res.parameters) {
    const double t = calibration::value_in(truth, e.parameter);
    std::printf("%-20s nominal %-10.6g true %-10.6g estimate %-10.6g std %-10.3g error %+.3f %% (%.1f std)\n",
                calibration::to_string(e.parameter).c_str(), e.nominal, t, e.estimate, e.std,
                100.0 * (e.estimate - t) / t, std::abs(e.estimate - t) / e.std);
  }
  EXPECT_EQ(res.status, calibration::Status::ok) << res.message;
  EXPECT_LT(res.condition_number_platform, 1e4);
  for (const auto& e : res.parameters) {
    const double t = calibration::value_in(truth, e.parameter);
    const std::string name = calibration::to_string(e.parameter);
    EXPECT_NEAR(e.estimate, t, tolerance_of(e.parameter) * t) << name;
    // The std must say how far off the estimate may be: within 4 std of the truth (or, where the std is far
    // below the tolerance, within a tenth of the tolerance: model error the noise statistics do not cover)...
    EXPECT_LT(std::abs(e.estimate - t), std::max(4.0 * e.std, 0.1 * tolerance_of(e.parameter) * t)) << name;
    // ...and not be uselessly pessimistic either.
    EXPECT_LT(e.std, tolerance_of(e.parameter) * t) << name;
    EXPECT_TRUE(e.identified) << name;
  }
  // The calibrated model predicts a run it was not fitted on (eq. 31 at 1 Hz, other noise) far better than the
  // nominal one.
  const calibration::Recording other = record(truth, [](double t) { return paper_eq31(t, 1.0); }, 3.0, 23, 0.0, 0.0);
  const auto init = calibration::initial_state(nominal_model(), other);
  ASSERT_TRUE(init.has_value());
  auto error_of = [&](const dynamics::Model& m) {
    const calibration::Prediction p = calibration::predict(m, other, *init);
    EXPECT_TRUE(p.ok) << p.message;
    double e2 = 0;
    for (std::size_t j = 0; j < p.force.size(); ++j) e2 += (p.force[j] - other.measurements[j].force).squaredNorm();
    return std::sqrt(e2 / static_cast<double>(3 * p.force.size()));
  };
  const double nominal_error = error_of(nominal_model());
  const double calibrated_error = error_of(res.model);
  std::printf("eq. 31 force prediction rms: nominal %.4g N, calibrated %.4g N (ratio %.1f)\n", nominal_error,
              calibrated_error, nominal_error / calibrated_error);
  EXPECT_LT(calibrated_error * 10.0, nominal_error);
}

// At rest nothing but the stiffness is excited: the identifier must say so, not answer.
// (The springs and the servo stay nominal here: then the nominal holding command holds the rig where it starts,
// and nothing moves at all; off-nominal ones would make the first command a step, whose transient excites.)
TEST(Calibration, ARecordingAtRestIsReportedIllConditioned) {
  dynamics::Model truth = true_model();
  truth.spring_stiffness_scale = Vec3::Ones();
  truth.actuator.servo = nominal_model().actuator.servo;
  const calibration::Recording rec =
      record(truth, [](double) { return CentroidSample{.position = Vec3(0.0, 0.0, 0.5)}; }, 2.0, 5);
  const calibration::Result res = calibration::identify(nominal_model(), rec);
  std::printf("status %s: %s\n", calibration::to_string(res.status).c_str(), res.message.c_str());
  EXPECT_EQ(res.status, calibration::Status::ill_conditioned);
  EXPECT_GT(std::max(res.condition_number_platform, res.condition_number_actuator), 1e4);
  bool some_not_identified = false;
  for (const auto& e : res.parameters) some_not_identified = some_not_identified || !e.identified;
  EXPECT_TRUE(some_not_identified);
}

TEST(Calibration, AnEmptyRecordingIsNoData) {
  const calibration::Result res = calibration::identify(nominal_model(), calibration::Recording{});
  EXPECT_EQ(res.status, calibration::Status::no_data);
  EXPECT_FALSE(res.message.empty());
}

// The hydraulic model's parameters are not identified: said, not answered with the servo's.
TEST(Calibration, AHydraulicRigIsUnsupported) {
  dynamics::Model hydraulic = nominal_model();
  hydraulic.actuator.kind = ActuatorKind::hydraulic;
  calibration::Recording rec;
  rec.commands.push_back({.t = 0.0, .length = Vec3::Constant(0.8), .rate = Vec3::Zero()});
  const calibration::Result res = calibration::identify(hydraulic, rec);
  EXPECT_EQ(res.status, calibration::Status::unsupported);
  EXPECT_NE(res.message.find("hydraulic"), std::string::npos) << res.message;
}

TEST(Calibration, ExcitationPathStartsAndEndsAtRest) {
  const calibration::Excitation x{};
  for (const double t : {0.0, x.duration}) {
    const CentroidSample s = calibration::excitation_path(x, t);
    EXPECT_NEAR((s.position - x.center).norm(), 0.0, 1e-12);
    EXPECT_NEAR(s.velocity.norm(), 0.0, 1e-12);
    EXPECT_NEAR(s.acceleration.norm(), 0.0, 1e-9);
  }
  // Its derivatives are those of its position (central differences).
  for (double t = 0.3; t < x.duration; t += 0.7) {
    const double h = 1e-5;
    const CentroidSample a = calibration::excitation_path(x, t - h), b = calibration::excitation_path(x, t + h),
                         s = calibration::excitation_path(x, t);
    EXPECT_NEAR(((b.position - a.position) / (2 * h) - s.velocity).norm(), 0.0, 1e-6) << t;
    EXPECT_NEAR(((b.velocity - a.velocity) / (2 * h) - s.acceleration).norm(), 0.0, 1e-5) << t;
  }
}

}  // namespace

namespace {

// The excitation goal designed before it is run: inside the rig's limits, and on the nominal rig's own run every
// parameter identified with a condition number far below the limit.
TEST(Calibration, TheExcitationGoalIsInsideTheLimitsAndIdentifiesEveryParameter) {
  calibration::Excitation x{};
  x.duration = 8.0;
  const calibration::ExcitationDesign d = calibration::design_excitation(nominal_model(), x, kNoiseLength, kNoiseForce);
  std::printf("lengths %.3f-%.3f m, rate max %.3f m/s, acceleration max %.2f m/s^2; %s: %s\n",
              d.length_min.minCoeff(), d.length_max.maxCoeff(), d.rate_max, d.acceleration_max,
              calibration::to_string(d.identification.status).c_str(), d.identification.message.c_str());
  EXPECT_TRUE(d.violations.empty()) << names(d.violations);
  EXPECT_EQ(d.identification.status, calibration::Status::ok) << d.identification.message;
  EXPECT_LT(d.identification.condition_number_platform, 1e3);
  for (const auto& e : d.identification.parameters)
    EXPECT_LT(e.std, 0.5 * tolerance_of(e.parameter) * e.nominal) << calibration::to_string(e.parameter);
}

TEST(Calibration, AnExcitationOutsideTheStrokeIsRefusedBeforeItIsRun) {
  calibration::Excitation x{};
  x.amplitude = Vec3(0.5, 0.1, 0.06);  // x swings 0.5 m off the axis: beyond the 1.2 m stroke
  const calibration::ExcitationDesign d = calibration::design_excitation(nominal_model(), x, kNoiseLength, kNoiseForce);
  EXPECT_FALSE(d.violations.empty());
  EXPECT_EQ(d.identification.status, calibration::Status::no_data);
  EXPECT_NE(d.identification.message.find("limits"), std::string::npos) << d.identification.message;
}

}  // namespace
