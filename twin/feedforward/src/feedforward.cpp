#include "tt/feedforward/feedforward.hpp"

#include <algorithm>
#include <array>
#include <utility>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "tt/feedforward/hermite.hpp"

namespace tt::feedforward {
namespace {

/// Below this |det| of the matrix of unit actuator directions the force balance is treated as singular: the
/// three struts are then nearly coplanar and the forces would be huge and meaningless.
constexpr double kDirectionDeterminantMin = 1e-6;
/// Shorter than this an actuator or spring has no direction [m].
constexpr double kLengthMin = 1e-9;

void require(bool condition, const std::string& what) {
  if (!condition) throw std::invalid_argument("FeedForwardModel: " + what);
}

Eigen::Vector4d wxyz(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }

/// The instantaneous rigid-body quantities shared by the force balance and the rates.
struct Kinematics {
  Mat3 A;                          ///< platform -> base
  Vec3 omega_world;                ///< [rad/s]
  std::array<Vec3, 3> u_world;     ///< A U_i, node offset from the centroid [m]
  std::array<Vec3, 3> p_dot;       ///< node velocities [m/s]
};

/// Regularised orifice law sqrt(|dp|) sign(dp), identical to the twin's (HydraulicParams::pressure_smoothing).
double orifice(double dp, double dp0) { return dp / std::sqrt(std::sqrt(dp * dp + dp0 * dp0)); }

/// Chamber volumes at length l, kept positive past the stroke ends as the twin does [m^3].
std::pair<double, double> chamber_volumes(const FeedForwardModel& model, double l) {
  const HydraulicParams& h = model.actuator.hydraulic;
  const ActuatorLimits& lim = model.mechanism.actuator;
  const double stroke = lim.length_max - lim.length_min;
  const double x = std::clamp(l - lim.length_min, -0.5 * h.dead_volume / h.area_a(),
                              stroke + 0.5 * h.dead_volume / h.area_b());
  return {h.dead_volume + h.area_a() * x, h.dead_volume + h.area_b() * (stroke - x)};
}

/// Friction of the cylinder at rate l_dot, and its derivative with respect to l_dot.
std::pair<double, double> friction(const FeedForwardModel& model, double l_dot) {
  const HydraulicParams& h = model.actuator.hydraulic;
  const double speed = std::max(h.coulomb_speed, model.friction_reversal_speed);
  const double th = std::tanh(l_dot / speed);
  return {h.viscous_friction * l_dot + h.coulomb_friction * th,
          h.viscous_friction + h.coulomb_friction / speed * (1.0 - th * th)};
}

}  // namespace

const char* to_string(Status status) {
  switch (status) {
    case Status::ok: return "ok";
    case Status::non_finite: return "non_finite";
    case Status::singular: return "singular";
    case Status::degenerate_length: return "degenerate_length";
    case Status::invalid_time: return "invalid_time";
  }
  return "unknown";
}

FeedForwardModel paper_servo_model() { return FeedForwardModel{}; }

void validate(const FeedForwardModel& model) {
  tt::validate(model.mechanism);
  const auto& platform = model.mechanism.platform;
  require(std::isfinite(platform.mass) && platform.mass > 0.0, "platform mass must be positive");
  require(platform.inertia_body.allFinite(), "platform inertia must be finite");
  require((platform.inertia_body - platform.inertia_body.transpose()).norm() <=
              1e-12 * platform.inertia_body.norm(),
          "platform inertia must be symmetric");
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(platform.inertia_body, Eigen::EigenvaluesOnly);
  require(eig.eigenvalues().minCoeff() > 0.0, "platform inertia must be positive definite");
  require(std::isfinite(model.mechanism.spring_damping) && model.mechanism.spring_damping >= 0.0,
          "spring damping must be >= 0");
  require(std::isfinite(model.gravity_acceleration) && model.gravity_acceleration >= 0.0,
          "gravity acceleration must be >= 0");
  require(std::isfinite(model.payload_mass) && model.payload_mass >= 0.0, "payload mass must be >= 0");
  require(model.external_load.force.allFinite() && model.external_load.moment.allFinite(),
          "external load must be finite");
  tt::validate(model.actuator);
  if (model.actuator.kind == ActuatorKind::hydraulic) {
    const HydraulicParams& h = model.actuator.hydraulic;
    require(h.position_gain > 0.0, "hydraulic position gain must be positive");
    require(h.feedforward_gain > 0.0,
            "hydraulic rate feed-forward gain must be positive (the command offset is integrated through it)");
    require(std::isfinite(model.friction_reversal_speed) && model.friction_reversal_speed >= 0.0,
            "hydraulic friction_reversal_speed must be finite and >= 0");
    require(model.mechanism.actuator.length_max > model.mechanism.actuator.length_min,
            "actuator stroke must be positive for the hydraulic chambers");
  }
}

Wrench static_load(const FeedForwardModel& model) {
  Wrench load = model.external_load;
  if (model.gravity) {
    load.force.z() -= (model.mechanism.platform.mass + model.payload_mass) * model.gravity_acceleration;
  }
  return load;
}

namespace {

/// The position loop solved for the command offset, once the spool command is known.
void finish_hydraulic_command(const FeedForwardModel& model, const OrientationState& state, Evaluation& out) {
  const HydraulicParams& h = model.actuator.hydraulic;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(out.spool_command[i]) > 1.0) out.saturated = true;
    const double e = state.command_offset[i];
    out.command_offset_rate[i] =
        (out.spool_command[i] - h.feedforward_gain * out.length_rate[i] - h.position_gain * e) / h.feedforward_gain;
    out.length_commanded[i] = out.length[i] + e;
    out.length_commanded_rate[i] = out.length_rate[i] + out.command_offset_rate[i];
  }
}

/// Hydraulic inversion, per axis: the pressure force must be f plus friction; its rate fixes the spool
/// opening (the valve law is linear in the opening on either side of null, so this is explicit); the
/// openings give the chamber-pressure rates (integrated as state); the position loop
/// x_cmd = K_p (l_cmd - l) + K_ff dl_cmd/dt is then solved for the command offset e = l_cmd - l, whose rate
/// de/dt = (x_cmd - K_ff dl/dt - K_p e) / K_ff is integrated as state too.
void hydraulic_command(const FeedForwardModel& model, const OrientationState& state, const Vec3& length_accel,
                       Evaluation& out) {
  const HydraulicParams& h = model.actuator.hydraulic;
  const double a_a = h.area_a();
  const double a_b = h.area_b();
  const double k_v = h.valve_coefficient();
  const double beta = h.bulk_modulus;
  const double dp0 = h.pressure_smoothing;
  for (int i = 0; i < 3; ++i) {
    const double l_dot = out.length_rate[i];
    const auto [fr, fr_slope] = friction(model, l_dot);
    // The bore side carries whatever the force needs on top of the rod side: p_A A_A - p_B A_B = f + friction
    // holds by construction, so integration error (e.g. across the sharp Coulomb friction reversal) never
    // turns into a force error; only the common pressure level is integrated.
    const double p_b = state.pressure_b[i];
    const double force_needed = out.force[i] + fr;
    const double p_a = (force_needed + p_b * a_b) / a_a;
    out.pressure_a[i] = p_a;
    out.pressure_b[i] = p_b;
    const double force_rate_needed = out.force_rate[i] + fr_slope * length_accel[i];
    const auto [v_a, v_b] = chamber_volumes(model, out.length[i]);
    // A_A dp_A/dt - A_B dp_B/dt = force_rate_needed, with the flows K_v x g(.) on the open lands.
    const double rhs = force_rate_needed + beta * l_dot * (a_a * a_a / v_a + a_b * a_b / v_b);
    const double gain_open_p = k_v * (a_a * beta / v_a * orifice(h.supply_pressure - p_a, dp0) +
                                      a_b * beta / v_b * orifice(p_b - h.tank_pressure, dp0));
    const double gain_open_n = k_v * (a_a * beta / v_a * orifice(p_a - h.tank_pressure, dp0) +
                                      a_b * beta / v_b * orifice(h.supply_pressure - p_b, dp0));
    const double gain = rhs >= 0.0 ? gain_open_p : gain_open_n;
    double x = 0.0;
    if (gain > 0.0) {
      x = rhs / gain;
    } else {
      out.saturated = true;  // a chamber pressure has left tank..supply: the valve cannot push that way
    }
    if (std::abs(x) > 1.0) {
      out.saturated = true;
      x = std::clamp(x, -1.0, 1.0);
    }
    out.spool[i] = x;
    const double open_p = std::max(x, 0.0);
    const double open_n = std::max(-x, 0.0);
    const double q_a = k_v * (open_p * orifice(h.supply_pressure - p_a, dp0) - open_n * orifice(p_a - h.tank_pressure, dp0));
    const double q_b = k_v * (open_p * orifice(p_b - h.tank_pressure, dp0) - open_n * orifice(h.supply_pressure - p_b, dp0));
    out.pressure_a_rate[i] = beta / v_a * (q_a - a_a * l_dot);
    out.pressure_b_rate[i] = beta / v_b * (a_b * l_dot - q_b);
  }
  out.spool_command = out.spool;  // evaluate() adds the spool-lag term tau dx/dt
  finish_hydraulic_command(model, state, out);
}

Evaluation evaluate_instant(const FeedForwardModel& model, const OrientationState& state, const PathPoint& point) {
  Evaluation out;
  const CentroidSample& c = point.centroid;
  if (!c.position.allFinite() || !c.velocity.allFinite() || !c.acceleration.allFinite() ||
      !point.jerk.allFinite() || !state.q_world_platform.coeffs().allFinite() ||
      !state.omega_platform.allFinite()) {
    out.status = Status::non_finite;
    return out;
  }
  const Mechanism& mech = model.mechanism;
  const double mass = mech.platform.mass + model.payload_mass;
  const Mat3& inertia = mech.platform.inertia_body;
  const double k = mech.k;
  const double c_s = mech.spring_damping;
  const Wrench load = static_load(model);

  // 1. Kinematics of the plate.
  const Eigen::Quaterniond q = state.q_world_platform.normalized();
  Kinematics kin;
  kin.A = q.toRotationMatrix();
  kin.omega_world = kin.A * state.omega_platform;
  for (int i = 0; i < 3; ++i) {
    kin.u_world[i] = kin.A * mech.platform_node_local(i);
    kin.p_dot[i] = c.velocity + kin.omega_world.cross(kin.u_world[i]);
  }

  // 2. Springs: F_i = -(k l_s + c dl_s/dt) e_i on the plate at p_i.
  std::array<Vec3, 3> d_spring;  // p_i - b_i
  std::array<Vec3, 3> e_spring;
  std::array<Vec3, 3> force_spring;
  Vec3 spring_rate;
  Vec3 spring_force_sum = Vec3::Zero();
  for (int i = 0; i < 3; ++i) {
    d_spring[i] = c.position + kin.u_world[i] - mech.base_node(i);
    const double ls = d_spring[i].norm();
    if (ls < kLengthMin) {
      out.status = Status::degenerate_length;
      return out;
    }
    e_spring[i] = d_spring[i] / ls;
    out.spring_length[i] = ls;
    spring_rate[i] = e_spring[i].dot(kin.p_dot[i]);
    force_spring[i] = -k * d_spring[i] - c_s * spring_rate[i] * e_spring[i];
    spring_force_sum += force_spring[i];
  }

  // 3. Actuators: unit directions s_i from b_i to p_{i+1}, lengths and rates.
  Mat3 S;
  std::array<Vec3, 3> a_act;  // p_{i+1} - b_i
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    a_act[i] = c.position + kin.u_world[j] - mech.base_node(i);
    const double l = a_act[i].norm();
    if (l < kLengthMin) {
      out.status = Status::degenerate_length;
      return out;
    }
    out.length[i] = l;
    S.col(i) = a_act[i] / l;
    out.length_rate[i] = S.col(i).dot(kin.p_dot[j]);
  }

  // 4. Translational balance m a = S f + sum F_spring + F_load gives the forces.
  const double det = S.determinant();
  if (!(std::abs(det) > kDirectionDeterminantMin)) {
    out.status = Status::singular;
    return out;
  }
  const Mat3 S_inv = S.inverse();
  const Vec3 g = mass * c.acceleration - spring_force_sum - load.force;
  out.force = S_inv * g;

  // 5. Rotational balance about the centroid (body frame), then the orientation derivative.
  Vec3 torque_world = load.moment;
  for (int i = 0; i < 3; ++i) {
    torque_world += kin.u_world[(i + 1) % 3].cross(out.force[i] * S.col(i));
    torque_world += kin.u_world[i].cross(force_spring[i]);
  }
  const Vec3& w = state.omega_platform;
  out.omega_dot_platform = inertia.ldlt().solve(kin.A.transpose() * torque_world - w.cross(inertia * w));
  const Eigen::Quaterniond q_raw = state.q_world_platform;
  out.q_dot_wxyz = 0.5 * wxyz(q_raw * Eigen::Quaterniond(0.0, w.x(), w.y(), w.z()));

  // 6. Time derivatives of forces and lengths (for the command rate): differentiate steps 2-4 once more.
  const Vec3 alpha_world = kin.A * out.omega_dot_platform;
  std::array<Vec3, 3> p_ddot;
  for (int i = 0; i < 3; ++i) {
    p_ddot[i] = c.acceleration + alpha_world.cross(kin.u_world[i]) +
                kin.omega_world.cross(kin.omega_world.cross(kin.u_world[i]));
  }
  Vec3 spring_force_rate_sum = Vec3::Zero();
  for (int i = 0; i < 3; ++i) {
    const double ls = out.spring_length[i];
    const Vec3& dd = kin.p_dot[i];
    const double ls_ddot = (dd.squaredNorm() - spring_rate[i] * spring_rate[i]) / ls + e_spring[i].dot(p_ddot[i]);
    const Vec3 e_dot = (dd - e_spring[i] * spring_rate[i]) / ls;
    spring_force_rate_sum += -k * dd - c_s * (ls_ddot * e_spring[i] + spring_rate[i] * e_dot);
  }
  Vec3 length_accel;
  Vec3 S_dot_f = Vec3::Zero();
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const double l = out.length[i];
    const Vec3& ad = kin.p_dot[j];
    length_accel[i] = (ad.squaredNorm() - out.length_rate[i] * out.length_rate[i]) / l + S.col(i).dot(p_ddot[j]);
    S_dot_f += out.force[i] * (ad - S.col(i) * out.length_rate[i]) / l;
  }
  out.force_rate = S_inv * (mass * point.jerk - spring_force_rate_sum - S_dot_f);
  out.length_acceleration = length_accel;

  // 7. The command for the actuator model.
  switch (model.actuator.kind) {
    case ActuatorKind::rigid:
      out.length_commanded = out.length;
      out.length_commanded_rate = out.length_rate;
      break;
    case ActuatorKind::servo: {
      const double ka = model.actuator.servo.k_a;
      const double ca = model.actuator.servo.c_a;
      out.length_commanded = out.length + (out.force + ca * out.length_rate) / ka;
      out.length_commanded_rate = out.length_rate + (out.force_rate + ca * length_accel) / ka;
      break;
    }
    case ActuatorKind::hydraulic:
      hydraulic_command(model, state, length_accel, out);
      break;
  }

  out.euler_zyx = euler_zyx(kin.A);
  out.tilt = Eigen::AngleAxisd(q).angle();
  if (!out.force.allFinite() || !out.length_commanded.allFinite() || !out.omega_dot_platform.allFinite() ||
      !out.length_commanded_rate.allFinite()) {
    out.status = Status::non_finite;
  }
  return out;
}

/// The state and path a time `dt` away, to first order (state) and third order (path), for the central
/// difference of the spool opening. Symmetric first-order steps keep the difference second-order accurate.
std::pair<OrientationState, PathPoint> nearby(const OrientationState& s, const PathPoint& p, const Evaluation& e,
                                              double dt) {
  OrientationState o = s;
  o.time += dt;
  o.q_world_platform.coeffs() += dt * Eigen::Vector4d(e.q_dot_wxyz[1], e.q_dot_wxyz[2], e.q_dot_wxyz[3], e.q_dot_wxyz[0]);
  o.omega_platform += dt * e.omega_dot_platform;
  o.pressure_b += dt * e.pressure_b_rate;
  o.command_offset += dt * e.command_offset_rate;
  PathPoint q = p;
  q.time += dt;
  const CentroidSample& c = p.centroid;
  q.centroid.position = c.position + dt * (c.velocity + dt / 2.0 * (c.acceleration + dt / 3.0 * p.jerk));
  q.centroid.velocity = c.velocity + dt * (c.acceleration + dt / 2.0 * p.jerk);
  q.centroid.acceleration = c.acceleration + dt * (p.jerk + dt / 2.0 * p.snap);
  q.jerk = p.jerk + dt * p.snap;
  return {o, q};
}

}  // namespace

Evaluation evaluate(const FeedForwardModel& model, const OrientationState& state, const PathPoint& point) {
  Evaluation out = evaluate_instant(model, state, point);
  const double tau = model.actuator.hydraulic.spool_time_constant;
  if (model.actuator.kind != ActuatorKind::hydraulic || out.status != Status::ok || tau == 0.0) return out;
  // The spool lags its command: x_cmd = x + tau dx/dt, with dx/dt by a central difference along the motion.
  constexpr double dt = 1e-5;  // [s]
  const auto [s_p, p_p] = nearby(state, point, out, dt);
  const auto [s_m, p_m] = nearby(state, point, out, -dt);
  const Evaluation e_p = evaluate_instant(model, s_p, p_p);
  const Evaluation e_m = evaluate_instant(model, s_m, p_m);
  if (e_p.status != Status::ok || e_m.status != Status::ok) return out;
  out.spool_command = out.spool + tau * (e_p.spool - e_m.spool) / (2.0 * dt);
  finish_hydraulic_command(model, state, out);
  return out;
}

OrientationState consistent_hydraulics(const FeedForwardModel& model, OrientationState state,
                                      const PathPoint& point) {
  if (model.actuator.kind != ActuatorKind::hydraulic) return state;
  const HydraulicParams& h = model.actuator.hydraulic;
  state.pressure_b.setConstant(0.5 * (h.supply_pressure + h.tank_pressure));
  // With these pressures, the offset that makes the loop ask for the needed opening with de/dt = 0.
  state.command_offset.setZero();
  const Evaluation e2 = evaluate(model, state, point);
  if (e2.status != Status::ok) return state;
  state.command_offset =
      (e2.spool_command - h.feedforward_gain * e2.length_rate) / h.position_gain;
  return state;
}

OrientationState equilibrium_state(const FeedForwardModel& model, const PathPoint& point) {
  OrientationState state;
  state.time = point.time;
  const Wrench load = static_load(model);
  if (!(load.force.isZero(0.0) && load.moment.isZero(0.0))) {
    const StaticsResult statics = inverse_statics(model.mechanism, point.centroid.position, load);
    if (!statics.converged || !statics.exists) {
      throw std::runtime_error("feed-forward start: no static equilibrium under the configured load at the "
                               "first setpoint (inverse statics did not converge)");
    }
    state.q_world_platform = Eigen::Quaterniond(statics.pose.A_world_platform).normalized();
  }
  // The platform is at rest there, whatever the setpoint says about its motion.
  PathPoint rest = point;
  rest.centroid.velocity.setZero();
  rest.centroid.acceleration.setZero();
  rest.jerk.setZero();
  return consistent_hydraulics(model, state, rest);
}

OrientationState advance_along(const FeedForwardModel& model, const OrientationState& state,
                               const CentroidPath& path, double time_end, double max_step, Status* status_out) {
  const auto report = [&](Status s) {
    if (status_out != nullptr) *status_out = s;
  };
  report(Status::ok);
  if (!std::isfinite(time_end) || !std::isfinite(state.time) || time_end < state.time || !(max_step > 0.0)) {
    report(Status::invalid_time);
    return state;
  }
  const double span = time_end - state.time;
  if (span == 0.0) return state;
  const auto steps = static_cast<long>(std::ceil(span / max_step - 1e-9));
  const long n = steps < 1 ? 1 : steps;
  const double h = span / static_cast<double>(n);

  // State vector [q_w, q_x, q_y, q_z, omega (3), p_B (3), l_cmd - l (3)]; the hydraulic part stays constant
  // for the other actuator models (its rates are zero).
  using Vec13 = Eigen::Matrix<double, 13, 1>;
  const auto pack = [](const OrientationState& s) {
    Vec13 x;
    x << s.q_world_platform.w(), s.q_world_platform.x(), s.q_world_platform.y(), s.q_world_platform.z(),
        s.omega_platform, s.pressure_b, s.command_offset;
    return x;
  };
  const auto unpack = [](const Vec13& x, double t) {
    OrientationState s;
    s.time = t;
    s.q_world_platform = Eigen::Quaterniond(x[0], x[1], x[2], x[3]);
    s.omega_platform = x.segment<3>(4);
    s.pressure_b = x.segment<3>(7);
    s.command_offset = x.segment<3>(10);
    return s;
  };
  bool failed = false;
  const auto rhs = [&](const Vec13& x, const PathPoint& point) {
    const Evaluation e = evaluate(model, unpack(x, point.time), point);
    if (e.status != Status::ok) {
      failed = true;
      report(e.status);
    }
    Vec13 dx;
    dx << e.q_dot_wxyz, e.omega_dot_platform, e.pressure_b_rate, e.command_offset_rate;
    return dx;
  };

  Vec13 x = pack(state);
  double t = state.time;
  PathPoint p0 = path(t);
  for (long step = 0; step < n; ++step) {
    const double t_next = (step + 1 == n) ? time_end : state.time + static_cast<double>(step + 1) * h;
    const double hs = t_next - t;
    const PathPoint pm = path(t + 0.5 * hs);
    const PathPoint p1 = path(t_next);
    const Vec13 k1 = rhs(x, p0);
    const Vec13 k2 = rhs(x + 0.5 * hs * k1, pm);
    const Vec13 k3 = rhs(x + 0.5 * hs * k2, pm);
    const Vec13 k4 = rhs(x + hs * k3, p1);
    if (failed) return unpack(x, t);
    x += hs / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    x.head<4>().normalize();  // RK4 does not preserve |q| = 1
    t = t_next;
    p0 = p1;
  }
  return unpack(x, time_end);
}

OrientationState advance(const FeedForwardModel& model, const OrientationState& state, const PathPoint& from,
                         const PathPoint& to, double max_step, Status* status_out) {
  const bool ok_times = std::isfinite(from.time) && std::isfinite(to.time) && to.time > from.time &&
                        std::abs(state.time - from.time) <= 1e-9 * (1.0 + std::abs(from.time));
  const bool ok_values = from.centroid.position.allFinite() && from.centroid.velocity.allFinite() &&
                         from.centroid.acceleration.allFinite() && to.centroid.position.allFinite() &&
                         to.centroid.velocity.allFinite() && to.centroid.acceleration.allFinite();
  if (!ok_times || !ok_values) {
    if (status_out != nullptr) *status_out = ok_times ? Status::non_finite : Status::invalid_time;
    return state;
  }
  const QuinticHermite segment(from, to);
  OrientationState start = state;
  start.time = from.time;
  return advance_along(model, start, [&segment](double t) { return segment(t); }, to.time, max_step, status_out);
}

StepResult step(const FeedForwardModel& model, const OrientationState& state, const PathPoint& from,
                const PathPoint& to, double max_step) {
  StepResult out;
  Status status = Status::ok;
  out.state = advance(model, state, from, to, max_step, &status);
  if (status != Status::ok) {
    out.evaluation.status = status;
    return out;
  }
  const QuinticHermite segment(from, to);
  PathPoint end = to;
  const PathPoint end_of_segment = segment(to.time);
  end.jerk = end_of_segment.jerk;
  end.snap = end_of_segment.snap;
  out.evaluation = evaluate(model, out.state, end);
  return out;
}

Evaluation quasi_static(const FeedForwardModel& model, const PathPoint& point) {
  Evaluation out;
  const CentroidSample& c = point.centroid;
  if (!c.position.allFinite() || !c.velocity.allFinite() || !c.acceleration.allFinite()) {
    out.status = Status::non_finite;
    return out;
  }
  const Mechanism& mech = model.mechanism;
  const Wrench load = static_load(model);
  const bool unloaded = load.force.isZero(0.0) && load.moment.isZero(0.0);

  const auto static_pose = [&](const Vec3& r, Pose& pose, Vec3& force, bool& ok) {
    if (unloaded) {
      const Loading loading = inverse_kinematics(mech, r);
      pose.r_world = r;
      pose.A_world_platform = Mat3::Identity();
      force = loading.force;
      ok = true;
    } else {
      const StaticsResult s = inverse_statics(mech, r, load);
      pose = s.pose;
      force = s.loading.force;
      ok = s.converged && s.exists;
    }
  };

  Pose pose;
  bool ok = false;
  static_pose(c.position, pose, out.force, ok);
  if (!ok) {
    out.status = Status::singular;
    return out;
  }
  out.length = actuator_lengths(mech, pose);
  for (int i = 0; i < 3; ++i) {
    out.spring_length[i] = (platform_node(mech, pose, i) - mech.base_node(i)).norm();
  }
  if (unloaded) {
    // A = I is constant, so the node velocities are the centroid velocity; f = k l gives df/dt = k dl/dt.
    for (int i = 0; i < 3; ++i) {
      const Vec3 a = platform_node(mech, pose, (i + 1) % 3) - mech.base_node(i);
      out.length_rate[i] = a.dot(c.velocity) / out.length[i];
    }
    out.force_rate = mech.k * out.length_rate;
  } else {
    // The static orientation changes along the path: central difference of the static solution along v.
    constexpr double dt = 1e-6;
    Pose pose_p, pose_m;
    Vec3 f_p, f_m;
    bool ok_p = false, ok_m = false;
    static_pose(c.position + dt * c.velocity, pose_p, f_p, ok_p);
    static_pose(c.position - dt * c.velocity, pose_m, f_m, ok_m);
    if (!ok_p || !ok_m) {
      out.status = Status::singular;
      return out;
    }
    out.length_rate = (actuator_lengths(mech, pose_p) - actuator_lengths(mech, pose_m)) / (2.0 * dt);
    out.force_rate = (f_p - f_m) / (2.0 * dt);
  }
  // d2l/dt2 with A held (the static orientation's own rate neglected): (|v|^2 - (dl/dt)^2) / l + s . a.
  for (int i = 0; i < 3; ++i) {
    out.length_acceleration[i] =
        (c.velocity.squaredNorm() - out.length_rate[i] * out.length_rate[i]) / out.length[i] +
        (platform_node(mech, pose, (i + 1) % 3) - mech.base_node(i)).dot(c.acceleration) / out.length[i];
  }
  switch (model.actuator.kind) {
    case ActuatorKind::rigid:
    case ActuatorKind::hydraulic:  // at rest the position loop holds l with the spool at null
      out.length_commanded = out.length;
      out.length_commanded_rate = out.length_rate;
      break;
    case ActuatorKind::servo:
      out.length_commanded = out.length + out.force / model.actuator.servo.k_a;
      out.length_commanded_rate = out.length_rate + out.force_rate / model.actuator.servo.k_a;
      break;
  }
  out.euler_zyx = euler_zyx(pose.A_world_platform);
  out.tilt = Eigen::AngleAxisd(pose.A_world_platform).angle();
  if (!out.force.allFinite() || !out.length_commanded.allFinite()) out.status = Status::non_finite;
  return out;
}

CentroidPath paper_eq31_path(double period) {
  return [period](double t) {
    PathPoint p;
    p.time = t;
    p.centroid = paper_eq31(t, period);
    const double w = 2.0 * std::numbers::pi / period;
    p.jerk = -w * w * p.centroid.velocity;  // harmonic in x and y, constant z
    p.snap = -w * w * p.centroid.acceleration;
    return p;
  };
}

CentroidPath paper_eq32_path(double period) {
  return [period](double t) {
    PathPoint p;
    p.time = t;
    p.centroid = paper_eq32(t, period);
    const double w = 2.0 * std::numbers::pi / period;
    p.jerk = -w * w * p.centroid.velocity;
    p.snap = -w * w * p.centroid.acceleration;
    return p;
  };
}

}  // namespace tt::feedforward
