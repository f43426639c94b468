#include "tt/dynamics/dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <Eigen/Dense>
#include "tt/core/kinematics.hpp"

namespace tt::dynamics {

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat36 = Eigen::Matrix<double, 3, 6>;

Mat3 skew(const Vec3& a) {
  Mat3 s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

// Regularised orifice law sqrt(|dp|) sign(dp), see HydraulicParams::pressure_smoothing.
double orifice(double dp, double dp0) { return dp / std::sqrt(std::sqrt(dp * dp + dp0 * dp0)); }

// Stage 1: node positions and velocities, spring and actuator lengths and rates.
void kinematics(const Model& model, const State& state, Evaluation& e) {
  const Mechanism& mech = model.mechanism;
  e.A_world_platform = state.q_world_platform.normalized().toRotationMatrix();
  e.omega_world = e.A_world_platform * state.omega_body;
  std::array<Vec3, 3> rho{};
  for (int i = 0; i < 3; ++i) {
    rho[i] = e.A_world_platform * mech.platform_node_local(i);
    e.node_world[i] = state.r_world + rho[i];
    e.node_velocity_world[i] = state.v_world + e.omega_world.cross(rho[i]);
  }
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const Vec3 b = mech.base_node(i);
    const Vec3 s = e.node_world[i] - b;
    e.spring_length[i] = s.norm();
    e.spring_direction[i] = s / e.spring_length[i];
    e.spring_rate[i] = e.spring_direction[i].dot(e.node_velocity_world[i]);
    const Vec3 a = e.node_world[j] - b;
    e.actuator_length[i] = a.norm();
    e.actuator_direction[i] = a / e.actuator_length[i];
    e.actuator_rate[i] = e.actuator_direction[i].dot(e.node_velocity_world[j]);
  }
}

// Stage 3 for the hydraulic model: chamber pressures give the force; valve, chambers and spool give rates.
void hydraulic_actuators(const Model& model, const State& state, const CommandSample& command, Evaluation& e) {
  const HydraulicParams& h = model.actuator.hydraulic;
  const ActuatorLimits& lim = model.mechanism.actuator;
  const double a_a = h.area_a();
  const double a_b = h.area_b();
  const double k_v = h.valve_coefficient();
  const double stroke = lim.length_max - lim.length_min;
  for (int i = 0; i < 3; ++i) {
    const double l = e.actuator_length[i];
    const double l_dot = e.actuator_rate[i];
    const double p_a = state.pressure_a[i];
    const double p_b = state.pressure_b[i];
    double f = p_a * a_a - p_b * a_b - h.viscous_friction * l_dot -
               h.coulomb_friction * std::tanh(l_dot / h.coulomb_speed);
    if (l < lim.length_min) f += h.stop_stiffness * (lim.length_min - l) - h.stop_damping * l_dot;
    if (l > lim.length_max) f -= h.stop_stiffness * (l - lim.length_max) + h.stop_damping * l_dot;
    e.actuator_force[i] = f;

    // Chamber volumes; kept positive past the stroke ends, where the end stop takes over.
    const double x = std::clamp(l - lim.length_min, -0.5 * h.dead_volume / a_a, stroke + 0.5 * h.dead_volume / a_b);
    const double v_a = h.dead_volume + a_a * x;
    const double v_b = h.dead_volume + a_b * (stroke - x);
    // Critically lapped four-land valve: x > 0 connects A to supply and B to tank, x < 0 the reverse.
    // Only the two lands of the open side pass oil (the closed ones' terms are exactly zero and are skipped:
    // the orifice law is most of the right-hand side's cost).
    const double xv = state.spool[i];
    const double dp0 = h.pressure_smoothing;
    if (xv > 0.0) {
      e.flow_a[i] = k_v * (xv * orifice(h.supply_pressure - p_a, dp0));
      e.flow_b[i] = k_v * (xv * orifice(p_b - h.tank_pressure, dp0));
    } else if (xv < 0.0) {  // xv o = -(|xv| o) exactly: the rounding of the unsplit law's -open_n o
      e.flow_a[i] = k_v * (xv * orifice(p_a - h.tank_pressure, dp0));
      e.flow_b[i] = k_v * (xv * orifice(h.supply_pressure - p_b, dp0));
    } else {
      e.flow_a[i] = 0.0;
      e.flow_b[i] = 0.0;
    }
    e.pressure_a_rate[i] = h.bulk_modulus / v_a * (e.flow_a[i] - a_a * l_dot);
    e.pressure_b_rate[i] = h.bulk_modulus / v_b * (a_b * l_dot - e.flow_b[i]);
    if (model.leakage_coefficient[i] != 0.0) {  // (skipped when sound: a sound cylinder's figures stay bit for bit)
      const double leak = model.leakage_coefficient[i] * (p_a - p_b);
      e.pressure_a_rate[i] -= h.bulk_modulus / v_a * leak;
      e.pressure_b_rate[i] += h.bulk_modulus / v_b * leak;
    }
    // The servo controller's position loop with rate feed-forward, saturated at full opening.
    const double spool_command =
        std::clamp(h.position_gain * (command.length[i] - l) + h.feedforward_gain * command.rate[i], -1.0, 1.0);
    e.spool_rate[i] = (spool_command - xv) / h.spool_time_constant;
  }
}

}  // namespace

Eigen::Vector4d quaternion_rate(const Quat& q, const Vec3& w) {
  // q (x) [0, w] / 2 with q = [qw, qv]: [-qv.w, qw w + qv x w] / 2.
  const Vec3 qv = q.vec();
  const Vec3 dv = 0.5 * (q.w() * w + qv.cross(w));
  return {-0.5 * qv.dot(w), dv.x(), dv.y(), dv.z()};
}

Wrench external_wrench(const Model& model, double t) {
  Wrench w{};
  for (const auto& push : model.pushes) {
    if (t >= push.window_start && t < push.window_end) {
      w.force += push.wrench.force;
      w.moment += push.wrench.moment;
    }
  }
  return w;
}

Evaluation evaluate(const Model& model, const State& state, const CommandSample& command) {
  Evaluation e{};
  const Mechanism& mech = model.mechanism;
  const double mass = model.total_mass();
  const Mat3& inertia = mech.platform.inertia_body;

  // Stage 1: kinematics.
  kinematics(model, state, e);
  std::array<Vec3, 3> rho{};
  for (int i = 0; i < 3; ++i) rho[i] = e.node_world[i] - state.r_world;

  // Stage 2: springs (zero free length, axial damper) and the external load.
  e.load = external_wrench(model, state.t);
  if (model.gravity) e.load.force.z() -= mass * model.gravity_acceleration;
  Vec3 force_world = e.load.force;
  Vec3 moment_world = e.load.moment;
  for (int i = 0; i < 3; ++i) {
    e.spring_force[i] =
        mech.k * model.spring_stiffness_scale[i] * e.spring_length[i] + mech.spring_damping * e.spring_rate[i];
    const Vec3 f = -e.spring_force[i] * e.spring_direction[i];
    force_world += f;
    moment_world += rho[i].cross(f);
  }

  // Stage 3: actuator forces (servo, hydraulic); the rigid model's follow from the constraint in stage 4.
  const ActuatorKind kind = model.actuator.kind;
  if (kind == ActuatorKind::servo) {
    const ServoParams& s = model.actuator.servo;
    for (int i = 0; i < 3; ++i)
      e.actuator_force[i] = s.k_a * (command.length[i] - e.actuator_length[i]) - s.c_a * e.actuator_rate[i];
  } else if (kind == ActuatorKind::hydraulic) {
    hydraulic_actuators(model, state, command, e);
  }
  if (kind != ActuatorKind::rigid) {
    for (int i = 0; i < 3; ++i) {
      const Vec3 f = e.actuator_force[i] * e.actuator_direction[i];
      force_world += f;
      moment_world += rho[(i + 1) % 3].cross(f);
    }
  }

  // Stage 4: Newton-Euler about the centroid, omega in the platform frame.
  const Mat3& A = e.A_world_platform;
  const Vec3& w = state.omega_body;
  const Vec3 torque_body = A.transpose() * moment_world - w.cross(inertia * w);
  if (kind != ActuatorKind::rigid) {
    e.v_dot_world = force_world / mass;
    e.omega_dot_body = inertia.inverse() * torque_body;  // 3x3: closed-form inverse, cheaper than a factorisation
    return e;
  }

  // Rigid: the constraint forces lambda_i along the actuators make l'' = l_cmd'' - 2 beta e' - beta^2 e,
  // e = l - l_cmd (Baumgarte on the acceleration level). l'' = J [v'; omega'] + kappa with
  // J_i = [s_i^T, (rho_{i+1} x s_i)^T A] and kappa the velocity-product terms.
  const double beta = model.actuator.rigid.baumgarte_beta;
  Mat36 J;
  Vec3 kappa;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const Vec3& s = e.actuator_direction[i];
    J.block<1, 3>(i, 0) = s.transpose();
    J.block<1, 3>(i, 3) = (rho[j].cross(s)).transpose() * A;
    const Vec3& a_dot = e.node_velocity_world[j];
    const double l_dot = e.actuator_rate[i];
    kappa[i] = s.dot(e.omega_world.cross(e.omega_world.cross(rho[j]))) +
               (a_dot.squaredNorm() - l_dot * l_dot) / e.actuator_length[i];
  }
  Vec6 generalized_force;
  generalized_force << force_world, torque_body;
  Eigen::Matrix<double, 6, 6> mass_inverse = Eigen::Matrix<double, 6, 6>::Zero();
  mass_inverse.topLeftCorner<3, 3>() = Mat3::Identity() / mass;
  mass_inverse.bottomRightCorner<3, 3>() = inertia.inverse();
  const Vec3 error = e.actuator_length - command.length;
  const Vec3 error_rate = e.actuator_rate - command.rate;
  const Vec3 l_ddot_wanted = command.acceleration - 2.0 * beta * error_rate - beta * beta * error;
  const Mat3 delassus = J * mass_inverse * J.transpose();
  const Vec3 lambda = delassus.partialPivLu().solve(l_ddot_wanted - kappa - J * mass_inverse * generalized_force);
  const Vec6 acceleration = mass_inverse * (generalized_force + J.transpose() * lambda);
  e.actuator_force = lambda;
  e.v_dot_world = acceleration.head<3>();
  e.omega_dot_body = acceleration.tail<3>();
  return e;
}

Vec3 cable_tensions(const Model& model, const State& state, const Evaluation& e) {
  const Mat3& inertia = model.mechanism.platform.inertia_body;
  const Vec3& w = state.omega_body;
  // The load each node shares: external and gravity, plus the d'Alembert inertial wrench.
  const Vec3 force = e.load.force - model.total_mass() * e.v_dot_world;
  const Vec3 moment = e.load.moment - e.A_world_platform * (inertia * e.omega_dot_body + w.cross(inertia * w));
  // Least-norm node forces h_i with sum h_i = 0 and sum rho_i x h_i = M: since sum rho_i = 0 the normal
  // equations decouple, h_i = [rho_i]x^T S^-1 M with S = sum [rho_i]x [rho_i]x^T.
  std::array<Mat3, 3> rho_x{};
  Mat3 S = Mat3::Zero();
  for (int i = 0; i < 3; ++i) {
    rho_x[i] = skew(e.node_world[i] - state.r_world);
    S += rho_x[i] * rho_x[i].transpose();
  }
  const Vec3 moment_dual = S.inverse() * moment;

  // Node i: spring i, actuator i-1 (which ends at p_i), cable i (+T_i u_i), cable i-1 (-T_{i-1} u_{i-1}).
  // Least squares over the 9 balances through the 3x3 normal equations.
  std::array<Vec3, 3> u{};
  for (int i = 0; i < 3; ++i) u[i] = (e.node_world[(i + 1) % 3] - e.node_world[i]).normalized();
  Mat3 CtC = Mat3::Zero();
  Vec3 Ctb = Vec3::Zero();
  for (int i = 0; i < 3; ++i) {
    const int prev = (i + 2) % 3;
    const Vec3 node_force = -e.spring_force[i] * e.spring_direction[i] +
                            e.actuator_force[prev] * e.actuator_direction[prev] + force / 3.0 +
                            rho_x[i].transpose() * moment_dual;
    // Rows of node i: +u_i in column i, -u_prev in column prev; right-hand side -node_force.
    CtC(i, i) += 1.0;
    CtC(prev, prev) += 1.0;
    CtC(i, prev) -= u[i].dot(u[prev]);
    CtC(prev, i) -= u[i].dot(u[prev]);
    Ctb[i] -= u[i].dot(node_force);
    Ctb[prev] += u[prev].dot(node_force);
  }
  return CtC.inverse() * Ctb;
}

double mechanical_energy(const Model& model, const State& state, const CommandSample& command) {
  const Evaluation e = evaluate(model, state, command);
  const Mat3& inertia = model.mechanism.platform.inertia_body;
  const double mass = model.total_mass();
  double energy = 0.5 * mass * state.v_world.squaredNorm() + 0.5 * state.omega_body.dot(inertia * state.omega_body);
  energy += 0.5 * model.mechanism.k * model.spring_stiffness_scale.dot(e.spring_length.cwiseAbs2());
  if (model.gravity) energy += mass * model.gravity_acceleration * state.r_world.z();
  if (model.actuator.kind == ActuatorKind::servo)
    energy += 0.5 * model.actuator.servo.k_a * (command.length - e.actuator_length).squaredNorm();
  return energy;
}

void set_pressures_for_force(const Model& model, State& state, const Vec3& force) {
  const HydraulicParams& h = model.actuator.hydraulic;
  const double p_b = 0.5 * (h.supply_pressure + h.tank_pressure);
  state.pressure_b = Vec3::Constant(p_b);
  state.pressure_a = (force.array() + p_b * h.area_b()) / h.area_a();
  state.spool = Vec3::Zero();
}

State equilibrium_state(const Model& model, const Vec3& r_world, Vec3* force) {
  if (!r_world.allFinite()) throw std::invalid_argument("equilibrium_at: centroid must be finite");
  State state{};
  state.r_world = r_world;
  Wrench load = external_wrench(model, 0.0);
  if (model.gravity) load.force.z() -= model.total_mass() * model.gravity_acceleration;
  Vec3 f = Vec3::Zero();
  if (load.force.isZero(0.0) && load.moment.isZero(0.0)) {
    const Loading loading = inverse_kinematics(model.mechanism, r_world);
    f = loading.force;
  } else {
    const StaticsResult statics = inverse_statics(model.mechanism, r_world, load);
    if (!statics.exists || !statics.converged)
      throw std::invalid_argument("equilibrium_at: no static equilibrium with the centroid at the given point");
    Quat q(statics.pose.A_world_platform);
    q.normalize();
    if (q.w() < 0.0) q.coeffs() = -q.coeffs();
    state.q_world_platform = q;
    f = statics.loading.force;
  }
  if (model.actuator.kind == ActuatorKind::hydraulic) set_pressures_for_force(model, state, f);
  if (force != nullptr) *force = f;
  return state;
}

Vec3 holding_command(const Model& model, const State& state, const Vec3& force) {
  const Pose pose{state.r_world, state.q_world_platform.normalized().toRotationMatrix()};
  const Vec3 l = actuator_lengths(model.mechanism, pose);
  if (model.actuator.kind == ActuatorKind::servo) return l + force / model.actuator.servo.k_a;
  return l;
}

State project_velocity(const Model& model, const State& state, const Vec3& rate) {
  if (model.actuator.kind != ActuatorKind::rigid) return state;
  const Evaluation e = evaluate(model, state, CommandSample{});
  const Mat3& A = e.A_world_platform;
  Mat36 J;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const Vec3& s = e.actuator_direction[i];
    J.block<1, 3>(i, 0) = s.transpose();
    J.block<1, 3>(i, 3) = ((e.node_world[j] - state.r_world).cross(s)).transpose() * A;
  }
  Eigen::Matrix<double, 6, 6> mass_inverse = Eigen::Matrix<double, 6, 6>::Zero();
  mass_inverse.topLeftCorner<3, 3>() = Mat3::Identity() / model.total_mass();
  mass_inverse.bottomRightCorner<3, 3>() = model.mechanism.platform.inertia_body.inverse();
  Vec6 velocity;
  velocity << state.v_world, state.omega_body;
  const Mat3 delassus = J * mass_inverse * J.transpose();
  velocity += mass_inverse * J.transpose() * delassus.partialPivLu().solve(rate - J * velocity);
  State projected = state;
  projected.v_world = velocity.head<3>();
  projected.omega_body = velocity.tail<3>();
  return projected;
}

}  // namespace tt::dynamics
