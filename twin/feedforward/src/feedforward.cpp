#include "tt/feedforward/feedforward.hpp"

#include <array>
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
  if (model.actuator == ActuatorKind::servo) {
    require(std::isfinite(model.actuator_stiffness) && model.actuator_stiffness > 0.0,
            "servo actuator stiffness k_a must be positive");
    require(std::isfinite(model.actuator_damping) && model.actuator_damping >= 0.0,
            "servo actuator damping c_a must be >= 0");
  }
}

Wrench static_load(const FeedForwardModel& model) {
  Wrench load = model.external_load;
  if (model.gravity) {
    load.force.z() -= (model.mechanism.platform.mass + model.payload_mass) * model.gravity_acceleration;
  }
  return load;
}

Evaluation evaluate(const FeedForwardModel& model, const OrientationState& state, const PathPoint& point) {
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

  // 7. The command for the actuator model.
  switch (model.actuator) {
    case ActuatorKind::rigid:
      out.length_commanded = out.length;
      out.length_commanded_rate = out.length_rate;
      break;
    case ActuatorKind::servo: {
      const double ka = model.actuator_stiffness;
      const double ca = model.actuator_damping;
      out.length_commanded = out.length + (out.force + ca * out.length_rate) / ka;
      out.length_commanded_rate = out.length_rate + (out.force_rate + ca * length_accel) / ka;
      break;
    }
  }

  out.euler_zyx = euler_zyx(kin.A);
  out.tilt = Eigen::AngleAxisd(q).angle();
  if (!out.force.allFinite() || !out.length_commanded.allFinite() || !out.omega_dot_platform.allFinite() ||
      !out.length_commanded_rate.allFinite()) {
    out.status = Status::non_finite;
  }
  return out;
}

OrientationState equilibrium_state(const FeedForwardModel& model, const PathPoint& point) {
  OrientationState state;
  state.time = point.time;
  const Wrench load = static_load(model);
  if (load.force.isZero(0.0) && load.moment.isZero(0.0)) return state;  // unloaded: A = I exactly
  const StaticsResult statics = inverse_statics(model.mechanism, point.centroid.position, load);
  if (!statics.converged || !statics.exists) {
    throw std::runtime_error("feed-forward start: no static equilibrium under the configured load at the first "
                             "setpoint (inverse statics did not converge)");
  }
  state.q_world_platform = Eigen::Quaterniond(statics.pose.A_world_platform).normalized();
  return state;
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

  // State vector [q_w, q_x, q_y, q_z, omega_x, omega_y, omega_z].
  using Vec7 = Eigen::Matrix<double, 7, 1>;
  const auto pack = [](const OrientationState& s) {
    Vec7 x;
    x << s.q_world_platform.w(), s.q_world_platform.x(), s.q_world_platform.y(), s.q_world_platform.z(),
        s.omega_platform;
    return x;
  };
  const auto unpack = [](const Vec7& x, double t) {
    OrientationState s;
    s.time = t;
    s.q_world_platform = Eigen::Quaterniond(x[0], x[1], x[2], x[3]);
    s.omega_platform = x.tail<3>();
    return s;
  };
  bool failed = false;
  const auto rhs = [&](const Vec7& x, const PathPoint& point) {
    const Evaluation e = evaluate(model, unpack(x, point.time), point);
    if (e.status != Status::ok) {
      failed = true;
      report(e.status);
    }
    Vec7 dx;
    dx << e.q_dot_wxyz, e.omega_dot_platform;
    return dx;
  };

  Vec7 x = pack(state);
  double t = state.time;
  PathPoint p0 = path(t);
  for (long step = 0; step < n; ++step) {
    const double t_next = (step + 1 == n) ? time_end : state.time + static_cast<double>(step + 1) * h;
    const double hs = t_next - t;
    const PathPoint pm = path(t + 0.5 * hs);
    const PathPoint p1 = path(t_next);
    const Vec7 k1 = rhs(x, p0);
    const Vec7 k2 = rhs(x + 0.5 * hs * k1, pm);
    const Vec7 k3 = rhs(x + 0.5 * hs * k2, pm);
    const Vec7 k4 = rhs(x + hs * k3, p1);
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
  end.jerk = segment(to.time).jerk;
  out.evaluation = evaluate(model, out.state, end);
  return out;
}

Evaluation quasi_static(const FeedForwardModel& model, const PathPoint& point) {
  Evaluation out;
  const CentroidSample& c = point.centroid;
  if (!c.position.allFinite() || !c.velocity.allFinite()) {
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
  switch (model.actuator) {
    case ActuatorKind::rigid:
      out.length_commanded = out.length;
      out.length_commanded_rate = out.length_rate;
      break;
    case ActuatorKind::servo:
      out.length_commanded = out.length + out.force / model.actuator_stiffness;
      out.length_commanded_rate = out.length_rate + out.force_rate / model.actuator_stiffness;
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
    return p;
  };
}

}  // namespace tt::feedforward
