#pragma once
// A second, independent implementation of the 6-DOF servo platform dynamics, for the tests only: the
// feed-forward must make *this* plant track the path. It deliberately shares no code with the library (not
// even the core's node functions) and uses a different formulation: Euler's equation in the base frame with
// the world inertia A Ib A^T and the quaternion rate 0.5 (0, omega_world) q, where the library works in the
// platform frame. Fixed-step classical RK4.

#include <array>
#include <cmath>
#include <functional>
#include <numbers>

#include <Eigen/Dense>

namespace tt::test {

struct PlantParams {
  double d{0.2}, D{0.5}, k{100.0}, c{0.5};  // geometry [m], spring stiffness [N/m] and damping [N s/m]
  double m{2.0};                            // [kg]
  Eigen::Matrix3d Ib{Eigen::Vector3d(0.2 * 0.2 * 2.0 / 8, 0.2 * 0.2 * 2.0 / 8, 0.2 * 0.2 * 2.0 / 4).asDiagonal()};
  double ka{1e5}, ca{600.0};  // servo [N/m], [N s/m]
  double g{0.0};              // gravity acceleration on the platform, -z [m/s^2]
};

struct PlantState {
  Eigen::Vector3d r{Eigen::Vector3d::Zero()};        // centroid, base frame [m]
  Eigen::Vector3d v{Eigen::Vector3d::Zero()};        // [m/s]
  Eigen::Vector4d q{1.0, 0.0, 0.0, 0.0};             // [w, x, y, z], platform -> base
  Eigen::Vector3d w_world{Eigen::Vector3d::Zero()};  // angular velocity, base frame [rad/s]
};

inline Eigen::Matrix3d plant_rotation(const Eigen::Vector4d& qin) {
  const Eigen::Vector4d q = qin.normalized();
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  Eigen::Matrix3d R;
  R << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),  //
      2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),  //
      2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
  return R;
}

inline Eigen::Vector3d plant_base(const PlantParams& p, int i) {
  const double g = 2.0 * std::numbers::pi * i / 3.0;
  return p.D * Eigen::Vector3d(std::cos(g), std::sin(g), 0.0);
}
inline Eigen::Vector3d plant_local(const PlantParams& p, int i) {
  const double g = 2.0 * std::numbers::pi * (i % 3) / 3.0 + std::numbers::pi / 6.0;
  return p.d * Eigen::Vector3d(std::cos(g), std::sin(g), 0.0);
}

/// Actuator lengths l_i = |p_{i+1} - b_i| of a plant state.
inline Eigen::Vector3d plant_lengths(const PlantParams& p, const PlantState& s) {
  const Eigen::Matrix3d R = plant_rotation(s.q);
  Eigen::Vector3d l;
  for (int i = 0; i < 3; ++i) l[i] = (s.r + R * plant_local(p, i + 1) - plant_base(p, i)).norm();
  return l;
}

struct PlantDerivative {
  Eigen::Vector3d r_dot, v_dot;
  Eigen::Vector4d q_dot;
  Eigen::Vector3d w_dot;
};

/// Right-hand side with commanded lengths l_cmd.
inline PlantDerivative plant_rhs(const PlantParams& p, const PlantState& s, const Eigen::Vector3d& l_cmd) {
  const Eigen::Matrix3d R = plant_rotation(s.q);
  Eigen::Vector3d force = Eigen::Vector3d(0.0, 0.0, -p.m * p.g);
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  // about r, base frame
  for (int i = 0; i < 3; ++i) {
    // Spring i: b_i -> p_i.
    const Eigen::Vector3d arm_s = R * plant_local(p, i);
    const Eigen::Vector3d ds = s.r + arm_s - plant_base(p, i);
    const Eigen::Vector3d vs = s.v + s.w_world.cross(arm_s);
    const double ls = ds.norm();
    const Eigen::Vector3d fs = -(p.k * ls + p.c * ds.dot(vs) / ls) * ds / ls;
    force += fs;
    torque += arm_s.cross(fs);
    // Actuator i: b_i -> p_{i+1}, servo force along it, compression +.
    const Eigen::Vector3d arm_a = R * plant_local(p, i + 1);
    const Eigen::Vector3d da = s.r + arm_a - plant_base(p, i);
    const Eigen::Vector3d va = s.v + s.w_world.cross(arm_a);
    const double la = da.norm();
    const Eigen::Vector3d ua = da / la;
    const double fa = p.ka * (l_cmd[i] - la) - p.ca * ua.dot(va);
    force += fa * ua;
    torque += arm_a.cross(fa * ua);
  }
  const Eigen::Matrix3d Iw = R * p.Ib * R.transpose();
  PlantDerivative out;
  out.r_dot = s.v;
  out.v_dot = force / p.m;
  out.w_dot = Iw.ldlt().solve(torque - s.w_world.cross(Iw * s.w_world));
  const Eigen::Vector4d& q = s.q;
  const Eigen::Vector3d& w = s.w_world;
  // 0.5 * (0, w) (x) q
  out.q_dot = 0.5 * Eigen::Vector4d(-w.dot(q.tail<3>()), q[0] * w.x() + (w.y() * q[3] - w.z() * q[2]),
                                    q[0] * w.y() + (w.z() * q[1] - w.x() * q[3]),
                                    q[0] * w.z() + (w.x() * q[2] - w.y() * q[1]));
  return out;
}

inline PlantState plant_add(const PlantState& s, const PlantDerivative& d, double h) {
  PlantState o;
  o.r = s.r + h * d.r_dot;
  o.v = s.v + h * d.v_dot;
  o.q = s.q + h * d.q_dot;
  o.w_world = s.w_world + h * d.w_dot;
  return o;
}

/// One RK4 step of length h; l_cmd0, l_cmd_mid, l_cmd1 are the commands at t, t + h/2, t + h.
inline PlantState plant_step(const PlantParams& p, const PlantState& s, double h, const Eigen::Vector3d& l_cmd0,
                             const Eigen::Vector3d& l_cmd_mid, const Eigen::Vector3d& l_cmd1) {
  const PlantDerivative k1 = plant_rhs(p, s, l_cmd0);
  const PlantDerivative k2 = plant_rhs(p, plant_add(s, k1, 0.5 * h), l_cmd_mid);
  const PlantDerivative k3 = plant_rhs(p, plant_add(s, k2, 0.5 * h), l_cmd_mid);
  const PlantDerivative k4 = plant_rhs(p, plant_add(s, k3, h), l_cmd1);
  PlantState o;
  o.r = s.r + h / 6.0 * (k1.r_dot + 2.0 * k2.r_dot + 2.0 * k3.r_dot + k4.r_dot);
  o.v = s.v + h / 6.0 * (k1.v_dot + 2.0 * k2.v_dot + 2.0 * k3.v_dot + k4.v_dot);
  o.q = (s.q + h / 6.0 * (k1.q_dot + 2.0 * k2.q_dot + 2.0 * k3.q_dot + k4.q_dot)).normalized();
  o.w_world = s.w_world + h / 6.0 * (k1.w_dot + 2.0 * k2.w_dot + 2.0 * k3.w_dot + k4.w_dot);
  return o;
}

/// Eq. 30 written out as in PHYSICS.md §2 (a closed form independent of the library's kinematics).
inline Eigen::Vector3d plant_eq30(const PlantParams& p, const Eigen::Vector3d& r) {
  Eigen::Vector3d l;
  for (int i = 0; i < 3; ++i) {
    const double gi = 2.0 * std::numbers::pi * i / 3.0;
    const double gj = 2.0 * std::numbers::pi * ((i + 1) % 3) / 3.0 + std::numbers::pi / 6.0;
    const double l2 = r.squaredNorm() + p.d * p.d + p.D * p.D + std::sqrt(3.0) * p.d * p.D +
                      2.0 * p.d * (r.x() * std::cos(gj) + r.y() * std::sin(gj)) -
                      2.0 * p.D * (r.x() * std::cos(gi) + r.y() * std::sin(gi));
    l[i] = std::sqrt(l2);
  }
  return l;
}

}  // namespace tt::test
