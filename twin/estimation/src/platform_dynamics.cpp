#include "platform_dynamics.hpp"

#include <Eigen/Dense>

namespace tt::estimation::detail {

namespace {

Eigen::Quaterniond quaternion_exp(const Vec3& rotation) {
  const double angle = rotation.norm();
  if (angle < 1e-12) return Eigen::Quaterniond(1.0, 0.5 * rotation.x(), 0.5 * rotation.y(), 0.5 * rotation.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, rotation / angle));
}

// dq/dt = q (x) [0, omega_body] / 2, as [w, x, y, z].
Eigen::Vector4d quaternion_rate(const Eigen::Quaterniond& q, const Vec3& w) {
  const Vec3 qv = q.vec();
  const Vec3 dv = 0.5 * (q.w() * w + qv.cross(w));
  return {-0.5 * qv.dot(w), dv.x(), dv.y(), dv.z()};
}

struct Rate {
  Vec3 r_dot;
  Eigen::Vector4d q_dot;
  Acceleration acc;
};

Rate rate(const Geometry& g, const BodyState& s, const Vec3& force) {
  return {s.v_world, quaternion_rate(s.q_world_platform, s.omega_body), acceleration(g, s, force)};
}

BodyState advanced(const BodyState& s, const Rate& k, double h) {
  BodyState out;
  out.r_world = s.r_world + h * k.r_dot;
  const Eigen::Vector4d q = Eigen::Vector4d(s.q_world_platform.w(), s.q_world_platform.x(), s.q_world_platform.y(),
                                            s.q_world_platform.z()) + h * k.q_dot;
  out.q_world_platform = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  out.v_world = s.v_world + h * k.acc.v_dot_world;
  out.omega_body = s.omega_body + h * k.acc.omega_dot_body;
  return out;
}

}  // namespace

Geometry make_geometry(const EstimatorModel& model) {
  Geometry g;
  const Mechanism& m = model.mechanism;
  for (int i = 0; i < 3; ++i) {
    g.base_node[static_cast<std::size_t>(i)] = m.base_node(i);
    g.node_local[static_cast<std::size_t>(i)] = m.platform_node_local(i);
  }
  g.k = m.k;
  g.spring_damping = m.spring_damping;
  g.mass = model.total_mass();
  g.inertia = m.platform.inertia_body;
  g.inertia_inverse = g.inertia.inverse();
  if (model.gravity) g.gravity_force = Vec3(0.0, 0.0, -g.mass * model.gravity_acceleration);
  return g;
}

Acceleration acceleration(const Geometry& g, const BodyState& s, const Vec3& force) {
  const Mat3 A = s.q_world_platform.toRotationMatrix();
  const Vec3 omega_world = A * s.omega_body;
  std::array<Vec3, 3> rho{};
  std::array<Vec3, 3> node{};
  std::array<Vec3, 3> node_velocity{};
  for (std::size_t i = 0; i < 3; ++i) {
    rho[i] = A * g.node_local[i];
    node[i] = s.r_world + rho[i];
    node_velocity[i] = s.v_world + omega_world.cross(rho[i]);
  }
  Vec3 total_force = g.gravity_force;
  Vec3 moment_world = Vec3::Zero();
  for (std::size_t i = 0; i < 3; ++i) {
    // Spring i: b_i to p_i, tension k l + c dl/dt pulls p_i towards b_i.
    const Vec3 spring = node[i] - g.base_node[i];
    const double spring_length = spring.norm();
    const Vec3 spring_direction = spring / spring_length;
    const double tension = g.k * spring_length + g.spring_damping * spring_direction.dot(node_velocity[i]);
    const Vec3 f_spring = -tension * spring_direction;
    // Actuator i: b_i to p_{i+1}, compression pushes p_{i+1} away from b_i.
    const std::size_t j = (i + 1) % 3;
    const Vec3 f_actuator = force[static_cast<Eigen::Index>(i)] * (node[j] - g.base_node[i]).normalized();
    total_force += f_spring + f_actuator;
    moment_world += rho[i].cross(f_spring) + rho[j].cross(f_actuator);
  }
  const Vec3& w = s.omega_body;
  Acceleration a;
  a.v_dot_world = total_force / g.mass;
  a.omega_dot_body = g.inertia_inverse * (A.transpose() * moment_world - w.cross(g.inertia * w));
  return a;
}

BodyState rk4_step(const Geometry& g, const BodyState& s, const Vec3& force_begin, const Vec3& force_end, double h) {
  const Vec3 force_middle = 0.5 * (force_begin + force_end);
  const Rate k1 = rate(g, s, force_begin);
  const Rate k2 = rate(g, advanced(s, k1, 0.5 * h), force_middle);
  const Rate k3 = rate(g, advanced(s, k2, 0.5 * h), force_middle);
  const Rate k4 = rate(g, advanced(s, k3, h), force_end);
  Rate sum;
  sum.r_dot = (k1.r_dot + 2.0 * k2.r_dot + 2.0 * k3.r_dot + k4.r_dot) / 6.0;
  sum.q_dot = (k1.q_dot + 2.0 * k2.q_dot + 2.0 * k3.q_dot + k4.q_dot) / 6.0;
  sum.acc.v_dot_world =
      (k1.acc.v_dot_world + 2.0 * k2.acc.v_dot_world + 2.0 * k3.acc.v_dot_world + k4.acc.v_dot_world) / 6.0;
  sum.acc.omega_dot_body =
      (k1.acc.omega_dot_body + 2.0 * k2.acc.omega_dot_body + 2.0 * k3.acc.omega_dot_body + k4.acc.omega_dot_body) /
      6.0;
  BodyState out = advanced(s, sum, h);
  out.q_world_platform.normalize();
  return out;
}

Vec6 measured_quantities(const Geometry& g, const BodyState& s) {
  const Mat3 A = s.q_world_platform.toRotationMatrix();
  const Vec3 omega_world = A * s.omega_body;
  Vec6 y;
  for (std::size_t i = 0; i < 3; ++i) {
    const std::size_t j = (i + 1) % 3;
    const Vec3 rho = A * g.node_local[j];
    const Vec3 actuator = s.r_world + rho - g.base_node[i];
    const double length = actuator.norm();
    y[static_cast<Eigen::Index>(i)] = length;
    y[static_cast<Eigen::Index>(i + 3)] = actuator.dot(s.v_world + omega_world.cross(rho)) / length;
  }
  return y;
}

BodyState boxplus(const BodyState& s, const Vec12& delta) {
  BodyState out;
  out.r_world = s.r_world + delta.segment<3>(0);
  out.q_world_platform = (quaternion_exp(delta.segment<3>(3)) * s.q_world_platform).normalized();
  out.v_world = s.v_world + delta.segment<3>(6);
  out.omega_body = s.omega_body + delta.segment<3>(9);
  return out;
}

Eigen::Matrix<double, 6, 3> force_input_matrix(const Geometry& g, const BodyState& s) {
  const Mat3 A = s.q_world_platform.toRotationMatrix();
  Eigen::Matrix<double, 6, 3> B;
  for (std::size_t i = 0; i < 3; ++i) {
    const std::size_t j = (i + 1) % 3;
    const Vec3 rho = A * g.node_local[j];
    const Vec3 direction = (s.r_world + rho - g.base_node[i]).normalized();
    const auto c = static_cast<Eigen::Index>(i);
    B.block<3, 1>(0, c) = direction / g.mass;
    B.block<3, 1>(3, c) = g.inertia_inverse * (A.transpose() * rho.cross(direction));
  }
  return B;
}

}  // namespace tt::estimation::detail
