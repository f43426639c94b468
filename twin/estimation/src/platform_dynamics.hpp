#pragma once
// The estimator's process model (PHYSICS.md §5): the platform as a rigid body, Newton-Euler about the
// centroid with omega in the platform frame, loaded by the three springs (zero free length, axial damping),
// the three actuator forces given as inputs (the measured, platform-side forces), gravity on platform and
// payload. Everything per sample is precomputed once in Geometry; the functions are cheap and never throw.

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "tt/estimation/model.hpp"

namespace tt::estimation::detail {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Vec12 = Eigen::Matrix<double, 12, 1>;

/// The model's constants in the form the right-hand side uses.
struct Geometry {
  std::array<Vec3, 3> base_node{};    ///< b_i, base frame
  std::array<Vec3, 3> node_local{};   ///< U_i, platform frame
  double k{0.0};
  double spring_damping{0.0};
  double mass{0.0};                   ///< platform + payload
  Mat3 inertia{Mat3::Identity()};     ///< about the centroid, platform frame
  Mat3 inertia_inverse{Mat3::Identity()};
  Vec3 gravity_force{Vec3::Zero()};   ///< weight, base frame [N]
};

[[nodiscard]] Geometry make_geometry(const EstimatorModel& model);

struct BodyState {
  Vec3 r_world{Vec3::Zero()};
  Eigen::Quaterniond q_world_platform{Eigen::Quaterniond::Identity()};
  Vec3 v_world{Vec3::Zero()};
  Vec3 omega_body{Vec3::Zero()};
};

/// d(v)/dt [m/s^2] and d(omega_body)/dt [rad/s^2] at a state, actuator forces `force` (+ = compression).
struct Acceleration {
  Vec3 v_dot_world{Vec3::Zero()};
  Vec3 omega_dot_body{Vec3::Zero()};
};
[[nodiscard]] Acceleration acceleration(const Geometry& g, const BodyState& s, const Vec3& force);

/// One RK4 step of length h, the force linear from force_begin to force_end over the step; the quaternion is
/// normalised afterwards.
[[nodiscard]] BodyState rk4_step(const Geometry& g, const BodyState& s, const Vec3& force_begin,
                                 const Vec3& force_end, double h);

/// What the sensors would report at a state: [actuator lengths (3) [m]; their rates (3) [m/s]].
[[nodiscard]] Vec6 measured_quantities(const Geometry& g, const BodyState& s);

/// Error-state arithmetic: delta = [dr, dtheta (spatial), dv, domega_body]; s (+) delta applies
/// A <- exp([dtheta]x) A.
[[nodiscard]] BodyState boxplus(const BodyState& s, const Vec12& delta);

/// d(v_dot, omega_dot)/d(force) (6 x 3) at a state: how a force error accelerates the platform.
[[nodiscard]] Eigen::Matrix<double, 6, 3> force_input_matrix(const Geometry& g, const BodyState& s);

}  // namespace tt::estimation::detail
