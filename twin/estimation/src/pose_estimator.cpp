#include "tt/estimation/pose_estimator.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "platform_dynamics.hpp"

namespace tt::estimation {

using detail::BodyState;
using detail::Geometry;
using detail::Vec12;
using detail::Vec6;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat6x12 = Eigen::Matrix<double, 6, 12>;
using Mat12x6 = Eigen::Matrix<double, 12, 6>;

const char* to_string(EstimateKind kind) {
  switch (kind) {
    case EstimateKind::none: return "none";
    case EstimateKind::quasi_static: return "quasi-static";
    case EstimateKind::dynamic: return "dynamic";
  }
  return "unknown";
}

const char* to_string(FallbackReason reason) {
  switch (reason) {
    case FallbackReason::none: return "none";
    case FallbackReason::starting: return "starting";
    case FallbackReason::non_finite_input: return "non-finite input";
    case FallbackReason::time_not_increasing: return "time not increasing";
    case FallbackReason::gap: return "gap between samples";
    case FallbackReason::diverged: return "diverged";
    case FallbackReason::no_solution: return "no forward-statics solution";
  }
  return "unknown";
}

Vec3 platform_force(const EstimatorModel& model, const Vec3& force_measured, const Vec3& length_rate) {
  const ForceSensing& f = model.force_sensing;
  if (!f.includes_cylinder_friction) return force_measured;
  Vec3 out;
  for (int i = 0; i < 3; ++i)
    out[i] = force_measured[i] - f.viscous_friction * length_rate[i] -
             f.coulomb_friction * std::tanh(length_rate[i] / f.coulomb_speed);
  return out;
}

void reset(EstimatorState& state) { state = EstimatorState{}; }

namespace {

BodyState body(const EstimatorState& s) { return {s.r_world, s.q_world_platform, s.v_world, s.omega_body}; }

void store(EstimatorState& s, const BodyState& b) {
  s.r_world = b.r_world;
  s.q_world_platform = b.q_world_platform;
  s.v_world = b.v_world;
  s.omega_body = b.omega_body;
}

bool finite(const EstimatorState& s) {
  return s.r_world.allFinite() && s.q_world_platform.coeffs().allFinite() && s.v_world.allFinite() &&
         s.omega_body.allFinite() && s.covariance.allFinite();
}

double position_std(const EstimatorState& s) { return std::sqrt(s.covariance.topLeftCorner<3, 3>().trace()); }

Estimate fallback(const EstimatorModel& model, const Vec3& length, FallbackReason reason) {
  Estimate e = quasi_static_estimate(model, length);
  if (e.kind != EstimateKind::none) e.reason = reason;
  return e;
}

Estimate filter_estimate(const EstimatorState& s, double nis) {
  Estimate e;
  e.kind = EstimateKind::dynamic;
  e.reason = FallbackReason::none;
  e.r_world = s.r_world;
  e.q_world_platform = s.q_world_platform;
  e.v_world = s.v_world;
  e.omega_body = s.omega_body;
  e.position_std = position_std(s);
  e.innovation_nis = nis;
  return e;
}

// The error-state Jacobian of the continuous dynamics at a state: the kinematic rows in closed form
// (d dr/dt = dv, d dtheta/dt = A domega_body for spatial rotation errors), the acceleration rows by forward
// differences of the right-hand side.
Mat12 dynamics_jacobian(const Geometry& g, const BodyState& s, const Vec3& force) {
  Mat12 F = Mat12::Zero();
  F.block<3, 3>(0, 6) = Mat3::Identity();
  F.block<3, 3>(3, 9) = s.q_world_platform.toRotationMatrix();
  const detail::Acceleration a0 = detail::acceleration(g, s, force);
  constexpr double kStep = 1e-7;
  for (int j = 0; j < 12; ++j) {
    Vec12 delta = Vec12::Zero();
    delta[j] = kStep;
    const detail::Acceleration a = detail::acceleration(g, detail::boxplus(s, delta), force);
    F.block<3, 1>(6, j) = (a.v_dot_world - a0.v_dot_world) / kStep;
    F.block<3, 1>(9, j) = (a.omega_dot_body - a0.omega_dot_body) / kStep;
  }
  return F;
}

Mat6x12 measurement_jacobian(const Geometry& g, const BodyState& s, const Vec6& y0) {
  Mat6x12 H;
  constexpr double kStep = 1e-7;
  for (int j = 0; j < 12; ++j) {
    Vec12 delta = Vec12::Zero();
    delta[j] = kStep;
    H.col(j) = (detail::measured_quantities(g, detail::boxplus(s, delta)) - y0) / kStep;
  }
  return H;
}

// (Re)start at the quasi-static pose, at rest, with the configured uncertainty.
bool start(const EstimatorModel& model, EstimatorState& s, const Measurement& m, const Vec3& force) {
  const Estimate q = quasi_static_estimate(model, m.length);
  reset(s);
  if (q.kind == EstimateKind::none) return false;
  const FilterOptions& o = model.filter;
  s.started = true;
  s.t = m.t;
  s.r_world = q.r_world;
  s.q_world_platform = q.q_world_platform;
  s.covariance.setZero();
  s.covariance.diagonal() << Vec3::Constant(o.initial_position_std * o.initial_position_std),
      Vec3::Constant(o.initial_rotation_std * o.initial_rotation_std),
      Vec3::Constant(o.initial_velocity_std * o.initial_velocity_std),
      Vec3::Constant(o.initial_angular_velocity_std * o.initial_angular_velocity_std);
  s.platform_force = force;
  s.length_rate = m.length_rate;
  // The velocity the measured rates imply with the least kinetic energy: the rates are exact in the range of
  // the length Jacobian, the twist rate is left to the filter.
  const Geometry g = detail::make_geometry(model);
  const BodyState b = body(s);
  const Vec6 y0 = detail::measured_quantities(g, b);
  const Mat6x12 H = measurement_jacobian(g, b, y0);
  const Eigen::Matrix<double, 3, 6> J = H.block<3, 6>(3, 6);
  Mat6 mass_inverse = Mat6::Zero();
  mass_inverse.topLeftCorner<3, 3>() = Mat3::Identity() / g.mass;
  mass_inverse.bottomRightCorner<3, 3>() = g.inertia_inverse;
  const Eigen::Matrix<double, 6, 3> MJt = mass_inverse * J.transpose();
  const Vec6 velocity = MJt * (J * MJt).partialPivLu().solve(m.length_rate);
  if (velocity.allFinite()) {
    s.v_world = velocity.head<3>();
    s.omega_body = velocity.tail<3>();
  }
  return true;
}

// Prediction over dt > 0: the state by RK4 in equal steps of at most max_step with the force linear in time,
// the covariance through the transition matrix of the linearised dynamics (third-order series per step) and
// the process noise: the force sensors' noise through the force input matrix, plus the unmodelled
// accelerations as white noise.
void predict(const EstimatorModel& model, const Geometry& g, EstimatorState& s, double dt, const Vec3& force_end,
             const Vec3& length_rate) {
  const int steps = std::max(1, static_cast<int>(std::ceil(dt / model.filter.max_step - 1e-9)));
  const double h = dt / steps;
  const Vec3 force_begin = s.platform_force;
  const BodyState begin = body(s);
  BodyState b = begin;
  for (int k = 0; k < steps; ++k) {
    const Vec3 f0 = force_begin + (force_end - force_begin) * (static_cast<double>(k) / steps);
    const Vec3 f1 = force_begin + (force_end - force_begin) * (static_cast<double>(k + 1) / steps);
    b = detail::rk4_step(g, b, f0, f1, h);
  }

  const Mat12 Fh = dynamics_jacobian(g, begin, 0.5 * (force_begin + force_end)) * h;
  const Mat12 Fh2 = Fh * Fh;
  const Mat12 step_transition = Mat12::Identity() + Fh + 0.5 * Fh2 + Fh2 * Fh / 6.0;
  Mat12 transition = step_transition;
  for (int k = 1; k < steps; ++k) transition = step_transition * transition;

  const Eigen::Matrix<double, 6, 3> B = detail::force_input_matrix(g, begin);
  const Mat3 A = begin.q_world_platform.toRotationMatrix();
  Eigen::Matrix<double, 12, 3> G;
  G.block<3, 3>(0, 0) = B.topRows<3>() * (0.5 * dt * dt);
  G.block<3, 3>(3, 0) = A * B.bottomRows<3>() * (0.5 * dt * dt);
  G.block<3, 3>(6, 0) = B.topRows<3>() * dt;
  G.block<3, 3>(9, 0) = B.bottomRows<3>() * dt;
  // A cylinder whose rod reverses between two samples steps its Coulomb friction by 2 F_c somewhere in the
  // interval: the linear hold of the platform-side force cannot know where, so that axis's force is that
  // uncertain over the interval. (The forces' uncertainty reaches only the motion the lengths see.)
  Vec3 force_variance = Vec3::Constant(model.noise.force * model.noise.force);
  const ForceSensing& fs = model.force_sensing;
  if (fs.includes_cylinder_friction) {
    for (int i = 0; i < 3; ++i) {
      const bool reversing = s.length_rate[i] * length_rate[i] <= 0.0 ||
                             std::min(std::abs(s.length_rate[i]), std::abs(length_rate[i])) < 3.0 * fs.coulomb_speed;
      if (reversing) force_variance[i] += 4.0 * fs.coulomb_friction * fs.coulomb_friction;
    }
  }
  Mat12 Q = G * force_variance.asDiagonal() * G.transpose();
  const double qa = model.noise.acceleration_density * model.noise.acceleration_density;
  const double qw = model.noise.angular_acceleration_density * model.noise.angular_acceleration_density;
  for (int axis = 0; axis < 3; ++axis) {
    const double dt2 = dt * dt;
    Q(axis, axis) += qa * dt2 * dt / 3.0;
    Q(axis, 6 + axis) += qa * dt2 / 2.0;
    Q(6 + axis, axis) += qa * dt2 / 2.0;
    Q(6 + axis, 6 + axis) += qa * dt;
    Q(3 + axis, 3 + axis) += qw * dt2 * dt / 3.0;
    Q(3 + axis, 9 + axis) += qw * dt2 / 2.0;
    Q(9 + axis, 3 + axis) += qw * dt2 / 2.0;
    Q(9 + axis, 9 + axis) += qw * dt;
  }
  s.covariance = transition * s.covariance * transition.transpose() + Q;
  s.covariance = 0.5 * (s.covariance + s.covariance.transpose());
  store(s, b);
  s.t += dt;
  s.platform_force = force_end;
  s.length_rate = length_rate;
}

enum class Correction { applied, rejected };

// Correction with the lengths and rates (Joseph form). Returns the normalised innovation squared in `nis`.
Correction correct(const EstimatorModel& model, const Geometry& g, EstimatorState& s, const Measurement& m,
                   const Vec3& length_acceleration, double& nis) {
  const BodyState b = body(s);
  const Vec6 y0 = detail::measured_quantities(g, b);
  Vec6 y;
  y << m.length, m.length_rate;
  const Vec6 innovation = y - y0;
  const Mat6x12 H = measurement_jacobian(g, b, y0);
  const double ts = model.noise.stamp;
  Vec6 r;
  r << (Vec3::Constant(model.noise.length * model.noise.length).array() + (ts * m.length_rate.array()).square()),
      (Vec3::Constant(model.noise.length_rate * model.noise.length_rate).array() +
       (ts * length_acceleration.array()).square());
  const Mat6 S = H * s.covariance * H.transpose() + Mat6(r.asDiagonal());
  const Eigen::LLT<Mat6> llt(S);
  if (llt.info() != Eigen::Success) {
    nis = std::numeric_limits<double>::infinity();
    return Correction::rejected;
  }
  nis = innovation.dot(llt.solve(innovation));
  // Until it has converged the filter is still pulling in its start; the test guards a converged filter.
  if (s.converged && !(nis <= model.filter.innovation_gate)) return Correction::rejected;
  const Mat12x6 K = llt.solve(H * s.covariance).transpose();
  store(s, detail::boxplus(b, K * innovation));
  const Mat12 I_KH = Mat12::Identity() - K * H;
  s.covariance = I_KH * s.covariance * I_KH.transpose() + K * r.asDiagonal() * K.transpose();
  s.covariance = 0.5 * (s.covariance + s.covariance.transpose());
  return Correction::applied;
}

}  // namespace

Estimate update(const EstimatorModel& model, EstimatorState& state, const Measurement& m) {
  if (!std::isfinite(m.t) || !m.length.allFinite() || !m.length_rate.allFinite() || !m.force.allFinite()) {
    reset(state);
    return fallback(model, m.length, FallbackReason::non_finite_input);
  }
  const Geometry g = detail::make_geometry(model);
  const Vec3 force = platform_force(model, m.force, m.length_rate);

  const double t_before = state.t;
  FallbackReason restart_reason = FallbackReason::none;
  if (!state.started) {
    restart_reason = FallbackReason::starting;
  } else if (m.t < state.t) {
    restart_reason = FallbackReason::time_not_increasing;
  } else if (m.t - state.t > model.filter.gap_max) {
    restart_reason = FallbackReason::gap;
  } else if (m.t == state.t) {
    // A repeat of the instant already estimated (a controller that has not yet produced a new sample).
    return state.converged ? filter_estimate(state, 0.0) : fallback(model, m.length, FallbackReason::starting);
  }
  Vec3 length_acceleration = Vec3::Zero();
  if (restart_reason != FallbackReason::none) {
    if (!start(model, state, m, force)) return fallback(model, m.length, FallbackReason::no_solution);
  } else {
    length_acceleration = (m.length_rate - state.length_rate) / (m.t - state.t);
    predict(model, g, state, m.t - state.t, force, m.length_rate);
  }

  double nis = 0.0;
  if (correct(model, g, state, m, length_acceleration, nis) == Correction::rejected) {
    if (++state.rejections_in_a_row > model.filter.innovation_rejections_max) {
      reset(state);
      return fallback(model, m.length, FallbackReason::diverged);
    }
  } else {
    state.rejections_in_a_row = 0;
  }
  if (!finite(state)) {
    reset(state);
    return fallback(model, m.length, FallbackReason::diverged);
  }
  if (!state.converged) {
    // Each sample's share is capped: one jolt the first-order hold of the force cannot follow (a command step
    // whose servo force spikes between two samples) must not hold the average up for long.
    const double weight = restart_reason != FallbackReason::none
                              ? 1.0
                              : std::min(1.0, (m.t - t_before) / model.filter.converged_nis_time);
    const double nis_capped = std::min(nis, 10.0 * model.filter.converged_nis_average);
    state.nis_average += weight * (nis_capped - state.nis_average);
    const bool settled = position_std(state) < model.filter.converged_position_std &&
                         state.nis_average < model.filter.converged_nis_average;
    if (!settled) state.settled_since.reset();
    else if (!state.settled_since) state.settled_since = m.t;
    if (settled && m.t - *state.settled_since >= model.filter.converged_hold_time) state.converged = true;
  }
  if (!state.converged)
    return fallback(model, m.length,
                    restart_reason == FallbackReason::none ? FallbackReason::starting : restart_reason);
  Estimate e = filter_estimate(state, nis);
  return e;
}

}  // namespace tt::estimation
