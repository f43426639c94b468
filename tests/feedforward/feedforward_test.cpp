// Each evaluated instant of the feed-forward against oracles that share no code with it: the balance of
// linear and angular momentum about the base origin (angular momentum differenced numerically along the
// integrated motion), the closed forms of PHYSICS.md §2, finite differences of the reported rates.

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "servo_plant.hpp"
#include "tt/feedforward/feedforward.hpp"
#include "tt/feedforward/hermite.hpp"

namespace tt::feedforward {
namespace {

Mat3 skew(const Vec3& w) {
  Mat3 m;
  m << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return m;
}

/// Everything on the plate at one instant, computed by the test from its own geometry (servo_plant.hpp).
struct Wrenches {
  Vec3 force_total{Vec3::Zero()};      ///< sum of all forces on the plate [N]
  Vec3 moment_origin{Vec3::Zero()};    ///< their moment about the base origin [N m]
};

Wrenches applied(const FeedForwardModel& model, const OrientationState& s, const PathPoint& p,
                 const Vec3& force_actuator) {
  tt::test::PlantParams g;  // geometry of the paper rig, independent node functions
  const Mat3 A = s.q_world_platform.normalized().toRotationMatrix();
  const Vec3 w_world = A * s.omega_platform;
  const Vec3& r = p.centroid.position;
  const Vec3& v = p.centroid.velocity;
  Wrenches out;
  const auto add = [&](const Vec3& point, const Vec3& f) {
    out.force_total += f;
    out.moment_origin += point.cross(f);
  };
  for (int i = 0; i < 3; ++i) {
    const Vec3 ps = r + A * tt::test::plant_local(g, i);
    const Vec3 ds = ps - tt::test::plant_base(g, i);
    const Vec3 vs = v + w_world.cross(ps - r);
    add(ps, -model.mechanism.k * ds - model.mechanism.spring_damping * ds.dot(vs) / ds.squaredNorm() * ds);
    const Vec3 pa = r + A * tt::test::plant_local(g, i + 1);
    const Vec3 da = pa - tt::test::plant_base(g, i);
    add(pa, force_actuator[i] * da.normalized());
  }
  const double mass = model.mechanism.platform.mass + model.payload_mass;
  Vec3 load = model.external_load.force;
  if (model.gravity) load.z() -= mass * model.gravity_acceleration;
  add(r, load);
  out.moment_origin += model.external_load.moment;
  return out;
}

/// Angular momentum about the base origin: payload (at r) and plate translation plus the plate's spin.
Vec3 angular_momentum_origin(const FeedForwardModel& model, const OrientationState& s, const PathPoint& p) {
  const double mass = model.mechanism.platform.mass + model.payload_mass;
  const Mat3 A = s.q_world_platform.normalized().toRotationMatrix();
  return p.centroid.position.cross(mass * p.centroid.velocity) +
         A * model.mechanism.platform.inertia_body * s.omega_platform;
}

FeedForwardModel loaded_model() {
  FeedForwardModel model = paper_servo_model();
  model.gravity = true;
  model.payload_mass = 0.7;
  model.external_load.force = {3.0, -2.0, 1.0};
  model.external_load.moment = {0.2, -0.1, 0.3};
  return model;
}

void expect_momentum_balance(const FeedForwardModel& model, const CentroidPath& path, double t0) {
  // Get a non-trivial state by integrating from rest, then difference the angular momentum around t0.
  constexpr double h = 1e-5;
  OrientationState s = advance_along(model, equilibrium_state(model, path(0.0)), path, t0 - h, 1e-4);
  const OrientationState s_minus = s;
  const OrientationState s_mid = advance_along(model, s_minus, path, t0, 1e-5);
  const OrientationState s_plus = advance_along(model, s_mid, path, t0 + h, 1e-5);
  const PathPoint p = path(t0);
  const Evaluation e = evaluate(model, s_mid, p);
  ASSERT_EQ(e.status, Status::ok);
  ASSERT_GT(s_mid.omega_platform.norm(), 1e-2) << "the check needs a rotating plate";

  const Wrenches w = applied(model, s_mid, p, e.force);
  const double mass = model.mechanism.platform.mass + model.payload_mass;
  EXPECT_LT((mass * p.centroid.acceleration - w.force_total).norm(), 1e-9) << "t = " << t0;
  const Vec3 dH = (angular_momentum_origin(model, s_plus, path(t0 + h)) -
                   angular_momentum_origin(model, s_minus, path(t0 - h))) /
                  (2.0 * h);
  EXPECT_LT((dH - w.moment_origin).norm(), 1e-5) << "t = " << t0 << " |M_O| = " << w.moment_origin.norm();
}

TEST(NewtonEuler, MomentumBalanceAboutBaseOriginHoldsAlongEq31) {
  for (const double t : {0.13, 0.37, 0.61, 0.89}) expect_momentum_balance(paper_servo_model(), paper_eq31_path(), t);
}

TEST(NewtonEuler, MomentumBalanceHoldsWithGravityPayloadAndExternalLoad) {
  for (const double t : {0.21, 0.55}) expect_momentum_balance(loaded_model(), paper_eq32_path(), t);
  for (const double t : {0.3, 0.8}) expect_momentum_balance(loaded_model(), paper_eq31_path(), t);
}

// The orientation derivative must be the one of the body-frame angular velocity: A^T dA/dt = [omega]x.
TEST(NewtonEuler, QuaternionRateIsBodyFrameAngularVelocity) {
  const FeedForwardModel model = paper_servo_model();
  const CentroidPath path = paper_eq31_path();
  const OrientationState s = advance_along(model, OrientationState{}, path, 0.4);
  const Evaluation e = evaluate(model, s, path(s.time));
  const Eigen::Quaterniond q_dot(e.q_dot_wxyz[0], e.q_dot_wxyz[1], e.q_dot_wxyz[2], e.q_dot_wxyz[3]);
  constexpr double h = 1e-6;
  Eigen::Quaterniond q_p = s.q_world_platform, q_m = s.q_world_platform;
  q_p.coeffs() += h * q_dot.coeffs();
  q_m.coeffs() -= h * q_dot.coeffs();
  const Mat3 A_dot = (q_p.normalized().toRotationMatrix() - q_m.normalized().toRotationMatrix()) / (2.0 * h);
  const Mat3 A = s.q_world_platform.toRotationMatrix();
  EXPECT_LT((A.transpose() * A_dot - skew(s.omega_platform)).norm(), 1e-8);
}

// PHYSICS.md §2: with zero acceleration and no damping every pure translation is an equilibrium: A = I,
// f = k l (eq. 24, 30). The servo command is then l (1 + k / k_a) plus the servo's own damping term
// c_a dl/dt / k_a, which vanishes at rest, where the quasi-static command is the same.
TEST(ClosedForm, ZeroAccelerationWithoutDampingReducesToEq30) {
  FeedForwardModel model = paper_servo_model();
  model.mechanism.spring_damping = 0.0;
  const double ka = model.actuator.servo.k_a;
  const double ca = model.actuator.servo.c_a;
  const tt::test::PlantParams g;
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> xy(-0.15, 0.15), z(0.3, 0.8), vel(-1.0, 1.0);
  for (int n = 0; n < 50; ++n) {
    PathPoint p;
    p.centroid.position = {xy(rng), xy(rng), z(rng)};
    p.centroid.velocity = {vel(rng), vel(rng), vel(rng)};  // velocity alone exerts nothing without damping
    const Evaluation e = evaluate(model, OrientationState{}, p);
    ASSERT_EQ(e.status, Status::ok);
    const Vec3 l = tt::test::plant_eq30(g, p.centroid.position);
    constexpr double eps = 1e-6;
    const Vec3 l_dot = (tt::test::plant_eq30(g, p.centroid.position + eps * p.centroid.velocity) -
                        tt::test::plant_eq30(g, p.centroid.position - eps * p.centroid.velocity)) /
                       (2.0 * eps);
    EXPECT_LT((e.length - l).norm(), 1e-12);
    EXPECT_LT((e.length_rate - l_dot).norm(), 1e-8);
    EXPECT_LT((e.force - model.mechanism.k * l).norm(), 1e-9);
    EXPECT_LT(e.omega_dot_platform.norm(), 1e-9);
    EXPECT_LT((e.length_commanded - (l * (1.0 + model.mechanism.k / ka) + ca * l_dot / ka)).norm(), 1e-11);

    PathPoint rest = p;
    rest.centroid.velocity.setZero();
    const Evaluation e_rest = evaluate(model, OrientationState{}, rest);
    EXPECT_LT((e_rest.length_commanded - l * (1.0 + model.mechanism.k / ka)).norm(), 1e-12);
    EXPECT_LT((quasi_static(model, rest).length_commanded - e_rest.length_commanded).norm(), 1e-12);
  }
}

// ... and integrating along a constant-velocity line then keeps A = I for good.
TEST(ClosedForm, ConstantVelocityLineWithoutDampingStaysUnrotated) {
  FeedForwardModel model = paper_servo_model();
  model.mechanism.spring_damping = 0.0;
  const CentroidPath line = [](double t) {
    PathPoint p;
    p.time = t;
    p.centroid.position = Vec3(-0.1, 0.05, 0.45) + t * Vec3(0.1, -0.05, 0.1);
    p.centroid.velocity = {0.1, -0.05, 0.1};
    return p;
  };
  const OrientationState end = advance_along(model, OrientationState{}, line, 2.0);
  EXPECT_LT(Eigen::AngleAxisd(end.q_world_platform).angle(), 1e-12);
  EXPECT_LT(end.omega_platform.norm(), 1e-12);
}

// With spring damping on, the same line is no longer force-free: the dampers act on the moving plate.
TEST(ClosedForm, SpringDampingTiltsThePlateOnAConstantVelocityLine) {
  const FeedForwardModel model = paper_servo_model();
  PathPoint p;
  p.centroid.position = {0.1, 0.0, 0.5};
  p.centroid.velocity = {0.5, 0.3, 0.0};
  const Evaluation e = evaluate(model, OrientationState{}, p);
  EXPECT_GT(e.omega_dot_platform.norm(), 1e-3);
}

// Gravity start: the loaded static orientation at rest with zero acceleration is an equilibrium.
TEST(Equilibrium, LoadedStartIsAtRest) {
  const FeedForwardModel model = loaded_model();
  PathPoint p;
  p.centroid.position = {0.1, 0.1, 0.4};
  const OrientationState s = equilibrium_state(model, p);
  EXPECT_GT(Eigen::AngleAxisd(s.q_world_platform).angle(), 0.01);
  const Evaluation e = evaluate(model, s, p);
  ASSERT_EQ(e.status, Status::ok);
  EXPECT_LT(e.omega_dot_platform.norm(), 1e-7);
  const Evaluation qs = quasi_static(model, p);
  EXPECT_LT((qs.force - e.force).norm(), 1e-6);
  EXPECT_LT((qs.length_commanded - e.length_commanded).norm(), 1e-10);
}

// The reported rates are the time derivatives of the reported values along the integrated motion
// (fourth-order central differences: the 8 Hz orientation oscillation makes second order too coarse).
TEST(Rates, LengthForceAndCommandRatesMatchFiniteDifferences) {
  for (const FeedForwardModel& model : {paper_servo_model(), loaded_model()}) {
    const CentroidPath path = paper_eq31_path();
    constexpr double h = 1e-4;
    constexpr double t_mid = 0.7;
    std::array<Evaluation, 5> e;
    OrientationState s = advance_along(model, equilibrium_state(model, path(0.0)), path, t_mid - 2 * h, 1e-4);
    for (int i = 0; i < 5; ++i) {
      if (i > 0) s = advance_along(model, s, path, t_mid + (i - 2) * h, 1e-5);
      e[i] = evaluate(model, s, path(s.time));
    }
    const auto derivative = [&](auto member) {
      return Vec3((-(e[4].*member) + 8.0 * (e[3].*member) - 8.0 * (e[1].*member) + (e[0].*member)) / (12.0 * h));
    };
    const Evaluation& c = e[2];
    EXPECT_LT((c.length_rate - derivative(&Evaluation::length)).norm(), 1e-9);
    EXPECT_LT((c.force_rate - derivative(&Evaluation::force)).norm(), 1e-6 * (1.0 + c.force_rate.norm()));
    EXPECT_LT((c.length_commanded_rate - derivative(&Evaluation::length_commanded)).norm(), 1e-9);
    // The servo terms make the command rate differ from the length rate by far more than the check resolves.
    EXPECT_GT((c.length_commanded_rate - c.length_rate).norm(), 1e-3);
  }
}

TEST(Rates, RigidActuatorsAreCommandedTheirLengths) {
  FeedForwardModel model = paper_servo_model();
  model.actuator.kind = ActuatorKind::rigid;
  const CentroidPath path = paper_eq32_path();
  const OrientationState s = advance_along(model, OrientationState{}, path, 0.3);
  const Evaluation e = evaluate(model, s, path(s.time));
  EXPECT_EQ(e.length_commanded, e.length);
  EXPECT_EQ(e.length_commanded_rate, e.length_rate);
}

// The reference valve of PHYSICS.md §5 (1.5 m/s no-load speed, K_ff its inverse), which these checks use.
FeedForwardModel hydraulic_model() {
  FeedForwardModel model = paper_servo_model();
  model.actuator.kind = ActuatorKind::hydraulic;
  model.actuator.hydraulic.no_load_speed = 1.5;
  model.actuator.hydraulic.feedforward_gain = 1.0 / 1.5;
  return model;
}

// The chamber pressures along the integrated motion obey the chamber equations with the valve flows of the
// needed spool opening (written out here: critically lapped lands, regularised orifice, chamber volumes),
// dp/dt differenced along the motion; and they stay between tank and supply pressure.
TEST(HydraulicFeedForward, ChamberPressuresObeyTheValveAndChamberEquations) {
  const FeedForwardModel model = hydraulic_model();
  const HydraulicParams& h = model.actuator.hydraulic;
  const ActuatorLimits& lim = model.mechanism.actuator;
  const double a_a = std::numbers::pi / 4.0 * h.bore_diameter * h.bore_diameter;
  const double a_b = a_a - std::numbers::pi / 4.0 * h.rod_diameter * h.rod_diameter;
  const double k_v = h.no_load_speed * std::sqrt((a_a * a_a + a_b * a_b * a_b / a_a) /
                                                 (h.supply_pressure - h.tank_pressure));
  const auto g = [&](double dp) { return dp / std::pow(dp * dp + h.pressure_smoothing * h.pressure_smoothing, 0.25); };
  const CentroidPath path = paper_eq32_path();
  constexpr double dt = 1e-4;
  OrientationState s = consistent_hydraulics(model, OrientationState{}, path(0.0));
  int checked = 0;
  for (const double t : {0.13, 0.29, 0.41, 0.66, 0.87}) {
    s = advance_along(model, s, path, t - dt, 1e-4);
    const OrientationState s1 = advance_along(model, s, path, t, 1e-5);
    const OrientationState s2 = advance_along(model, s1, path, t + dt, 1e-5);
    const Evaluation e0 = evaluate(model, s, path(s.time));
    const Evaluation e1 = evaluate(model, s1, path(s1.time));
    const Evaluation e2 = evaluate(model, s2, path(s2.time));
    ASSERT_EQ(e1.status, Status::ok);
    ASSERT_FALSE(e1.saturated);
    for (int j = 0; j < 3; ++j) {
      const double x = e1.spool[j];
      const double p_a = e1.pressure_a[j];
      const double p_b = e1.pressure_b[j];
      const double q_a = k_v * (x > 0 ? x * g(h.supply_pressure - p_a) : x * g(p_a - h.tank_pressure));
      const double q_b = k_v * (x > 0 ? x * g(p_b - h.tank_pressure) : x * g(h.supply_pressure - p_b));
      const double stroke_pos = e1.length[j] - lim.length_min;
      const double v_a = h.dead_volume + a_a * stroke_pos;
      const double v_b = h.dead_volume + a_b * (lim.length_max - lim.length_min - stroke_pos);
      const double dpa = h.bulk_modulus / v_a * (q_a - a_a * e1.length_rate[j]);
      const double dpb = h.bulk_modulus / v_b * (a_b * e1.length_rate[j] - q_b);
      const double dpa_fd = (e2.pressure_a[j] - e0.pressure_a[j]) / (2.0 * dt);
      const double dpb_fd = (e2.pressure_b[j] - e0.pressure_b[j]) / (2.0 * dt);
      EXPECT_NEAR(dpa_fd, dpa, 1e-4 * (std::abs(dpa) + 1e5)) << "t " << t << " axis " << j;
      EXPECT_NEAR(dpb_fd, dpb, 1e-4 * (std::abs(dpb) + 1e5)) << "t " << t << " axis " << j;
      EXPECT_GT(std::min(p_a, p_b), h.tank_pressure);
      EXPECT_LT(std::max(p_a, p_b), h.supply_pressure);
      // p_A carries the force: p_A A_A - p_B A_B = f + friction.
      const double friction = h.viscous_friction * e1.length_rate[j] +
                              h.coulomb_friction * std::tanh(e1.length_rate[j] /
                                                             std::max(h.coulomb_speed, model.friction_reversal_speed));
      EXPECT_NEAR(p_a * a_a - p_b * a_b - friction, e1.force[j], 1e-9 * p_a * a_a);
      ++checked;
    }
    s = s2;
  }
  EXPECT_EQ(checked, 15);
}

// The spool lags its command by the time constant: spool_command = spool + tau d(spool)/dt, with the rate
// differenced along the integrated motion; and the position loop then asks for exactly that command.
TEST(HydraulicFeedForward, SpoolCommandLeadsTheSpoolByItsTimeConstant) {
  const FeedForwardModel model = hydraulic_model();
  const HydraulicParams& h = model.actuator.hydraulic;
  const CentroidPath path = paper_eq32_path();
  constexpr double dt = 1e-4;
  const OrientationState s0 = advance_along(model, consistent_hydraulics(model, OrientationState{}, path(0.0)),
                                            path, 0.3 - dt, 1e-4);
  const OrientationState s1 = advance_along(model, s0, path, 0.3, 1e-5);
  const OrientationState s2 = advance_along(model, s1, path, 0.3 + dt, 1e-5);
  const Evaluation e0 = evaluate(model, s0, path(s0.time));
  const Evaluation e1 = evaluate(model, s1, path(s1.time));
  const Evaluation e2 = evaluate(model, s2, path(s2.time));
  const Vec3 spool_rate = (e2.spool - e0.spool) / (2.0 * dt);
  ASSERT_GT(spool_rate.norm(), 0.1);
  EXPECT_LT((e1.spool_command - (e1.spool + h.spool_time_constant * spool_rate)).norm(), 1e-6);
  const Vec3 loop = h.position_gain * (e1.length_commanded - e1.length) + h.feedforward_gain * e1.length_commanded_rate;
  EXPECT_LT((loop - e1.spool_command).norm(), 1e-12);
  EXPECT_LT((e1.length_commanded_rate - (e2.length_commanded - e0.length_commanded) / (2.0 * dt)).norm(), 1e-6);
}

TEST(HydraulicFeedForward, AtRestTheSpoolIsAtNullAndTheCommandIsTheLength) {
  const FeedForwardModel model = hydraulic_model();
  PathPoint p;
  p.centroid.position = {0.05, -0.05, 0.6};
  const OrientationState s = equilibrium_state(model, p);
  const Evaluation e = evaluate(model, s, p);
  ASSERT_EQ(e.status, Status::ok);
  EXPECT_LT(e.spool.norm(), 1e-12);
  EXPECT_LT((e.length_commanded - e.length).norm(), 1e-15);
  EXPECT_LT(e.command_offset_rate.norm(), 1e-12);
  EXPECT_LT(e.pressure_a_rate.norm() + e.pressure_b_rate.norm(), 1e-3);
}

// Eq. 31 at 1 Hz asks the actuators for more than the reference valve's 1.5 m/s no-load speed; eq. 32 does not.
TEST(HydraulicFeedForward, Eq31AtOneHertzSaturatesTheReferenceValveAndEq32DoesNot) {
  const FeedForwardModel model = hydraulic_model();
  for (const bool circle : {true, false}) {
    const CentroidPath path = circle ? paper_eq31_path() : paper_eq32_path();
    OrientationState s = consistent_hydraulics(model, OrientationState{}, path(0.0));
    bool saturated = false;
    double speed_max = 0.0;
    for (int i = 1; i <= 1000; ++i) {
      s = advance_along(model, s, path, 1e-3 * i);
      const Evaluation e = evaluate(model, s, path(s.time));
      saturated = saturated || e.saturated;
      speed_max = std::max(speed_max, e.length_rate.cwiseAbs().maxCoeff());
    }
    EXPECT_EQ(saturated, circle) << "max actuator speed " << speed_max << " m/s";
  }
}

TEST(Hermite, MatchesEndConditionsAndReproducesQuintics) {
  // A quintic per axis is reproduced exactly from its (r, v, a) at both ends.
  const auto quintic = [](double t) {
    PathPoint p;
    p.time = t;
    for (int i = 0; i < 3; ++i) {
      const double c = 1.0 + i;
      p.centroid.position[i] = c * (0.1 + 0.2 * t - 0.3 * t * t + 0.4 * std::pow(t, 3) - 0.5 * std::pow(t, 4) + 0.6 * std::pow(t, 5));
      p.centroid.velocity[i] = c * (0.2 - 0.6 * t + 1.2 * t * t - 2.0 * std::pow(t, 3) + 3.0 * std::pow(t, 4));
      p.centroid.acceleration[i] = c * (-0.6 + 2.4 * t - 6.0 * t * t + 12.0 * std::pow(t, 3));
      p.jerk[i] = c * (2.4 - 12.0 * t + 36.0 * t * t);
      p.snap[i] = c * (-12.0 + 72.0 * t);
    }
    return p;
  };
  const QuinticHermite segment(quintic(0.3), quintic(1.1));
  for (const double t : {0.3, 0.5, 0.77, 1.1}) {
    const PathPoint a = segment(t);
    const PathPoint b = quintic(t);
    EXPECT_LT((a.centroid.position - b.centroid.position).norm(), 1e-12);
    EXPECT_LT((a.centroid.velocity - b.centroid.velocity).norm(), 1e-11);
    EXPECT_LT((a.centroid.acceleration - b.centroid.acceleration).norm(), 1e-10);
    EXPECT_LT((a.jerk - b.jerk).norm(), 1e-9);
    EXPECT_LT((a.snap - b.snap).norm(), 1e-8);
  }
  EXPECT_THROW(QuinticHermite(quintic(1.0), quintic(1.0)), std::invalid_argument);
}

TEST(BadInput, NonFiniteSetpointIsAStatusNotACrash) {
  const FeedForwardModel model = paper_servo_model();
  PathPoint p = paper_eq31_path()(0.0);
  p.centroid.position.x() = std::nan("");
  EXPECT_EQ(evaluate(model, OrientationState{}, p).status, Status::non_finite);
  EXPECT_EQ(quasi_static(model, p).status, Status::non_finite);
  const PathPoint good = paper_eq31_path()(0.0);
  PathPoint next = paper_eq31_path()(0.002);
  next.centroid.acceleration.y() = std::numeric_limits<double>::infinity();
  Status status = Status::ok;
  const OrientationState s = advance(model, OrientationState{}, good, next, 5e-4, &status);
  EXPECT_EQ(status, Status::non_finite);
  EXPECT_EQ(s.time, 0.0);
  EXPECT_EQ(step(model, OrientationState{}, good, next).evaluation.status, Status::non_finite);
}

TEST(BadInput, TimeGoingBackwardsIsRefused) {
  const FeedForwardModel model = paper_servo_model();
  const PathPoint a = paper_eq31_path()(0.0);
  const PathPoint b = paper_eq31_path()(0.002);
  Status status = Status::ok;
  (void)advance(model, OrientationState{}, b, a, 5e-4, &status);
  EXPECT_EQ(status, Status::invalid_time);
  OrientationState late;
  late.time = 1.0;
  (void)advance(model, late, a, b, 5e-4, &status);  // state is not at `from`
  EXPECT_EQ(status, Status::invalid_time);
  (void)advance_along(model, late, paper_eq31_path(), 0.5, 5e-4, &status);
  EXPECT_EQ(status, Status::invalid_time);
}

TEST(BadInput, ActuatorsInTheBasePlaneAreSingular) {
  PathPoint p;
  p.centroid.position = {0.05, 0.02, 0.0};  // every actuator direction lies in z = 0
  EXPECT_EQ(evaluate(paper_servo_model(), OrientationState{}, p).status, Status::singular);
}

TEST(Validate, RejectsModelsThatCannotBeRun) {
  EXPECT_NO_THROW(validate(paper_servo_model()));
  FeedForwardModel no_inertia = paper_servo_model();
  no_inertia.mechanism.platform.inertia_body = Mat3::Zero();
  EXPECT_THROW(validate(no_inertia), std::invalid_argument);
  FeedForwardModel soft = paper_servo_model();
  soft.actuator.servo.k_a = 0.0;
  EXPECT_THROW(validate(soft), std::invalid_argument);
  FeedForwardModel rigid = soft;
  rigid.actuator.kind = ActuatorKind::rigid;  // k_a is not used by rigid actuators
  EXPECT_NO_THROW(validate(rigid));
  FeedForwardModel heavy = paper_servo_model();
  heavy.payload_mass = -1.0;
  EXPECT_THROW(validate(heavy), std::invalid_argument);
  FeedForwardModel leaky = paper_servo_model();
  leaky.actuator.kind = ActuatorKind::hydraulic;
  leaky.actuator.hydraulic.rod_diameter = leaky.actuator.hydraulic.bore_diameter;
  EXPECT_THROW(validate(leaky), std::invalid_argument);
  FeedForwardModel no_supply = paper_servo_model();
  no_supply.actuator.kind = ActuatorKind::hydraulic;
  no_supply.actuator.hydraulic.supply_pressure = no_supply.actuator.hydraulic.tank_pressure;
  EXPECT_THROW(validate(no_supply), std::invalid_argument);
  FeedForwardModel bad_reversal = paper_servo_model();
  bad_reversal.actuator.kind = ActuatorKind::hydraulic;
  bad_reversal.friction_reversal_speed = -0.01;
  EXPECT_THROW(validate(bad_reversal), std::invalid_argument);
  FeedForwardModel nan_load = paper_servo_model();
  nan_load.external_load.moment.z() = std::nan("");
  EXPECT_THROW(validate(nan_load), std::invalid_argument);
}

}  // namespace
}  // namespace tt::feedforward
