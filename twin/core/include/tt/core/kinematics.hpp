#pragma once
// Unloaded closed forms (PHYSICS.md §2): no gravity, no external load. The equilibrium orientation is A = I.

#include <optional>
#include "tt/core/mechanism.hpp"

namespace tt {

/// The pose of the platform: centroid r (base frame) and orientation A (platform -> base).
struct Pose {
  Vec3 r_world{Vec3::Zero()};       ///< centroid [m]
  Mat3 A_world_platform{Mat3::Identity()};  ///< rotation platform frame -> base frame
};

/// What the rig carries at a pose: the three actuator lengths and forces, the three top-cable tensions.
struct Loading {
  Vec3 length{Vec3::Zero()};   ///< actuator lengths l_i = |p_{i+1} - b_i| [m]
  Vec3 force{Vec3::Zero()};    ///< actuator forces, + = compression [N]
  Vec3 tension{Vec3::Zero()};  ///< top-cable tensions, + = tension, cable i joins p_i to p_{i+1} [N]
};

/// Nodes of the platform at a pose, base frame: p_i = r + A U_i.
[[nodiscard]] Vec3 platform_node(const Mechanism& mechanism, const Pose& pose, int i);

/// Actuator lengths at any pose (loaded or not): l_i = |p_{i+1} - b_i|.
[[nodiscard]] Vec3 actuator_lengths(const Mechanism& mechanism, const Pose& pose);

/// Closed-form inverse kinematics (paper eq. 30): A = I, f_i = k l_i, T_i = k D.
/// Always computes (a centroid outside the stroke is still answered; the workspace check flags it).
[[nodiscard]] Loading inverse_kinematics(const Mechanism& mechanism, const Vec3& r_world);

/// Closed-form forward kinematics by trilateration, upper solution (z > 0), A = I.
/// std::nullopt when the lengths have no real solution (no equilibrium).
[[nodiscard]] std::optional<Vec3> forward_kinematics(const Mechanism& mechanism, const Vec3& length);

/// ZYX Euler angles [psi, theta, phi] of A = Rz(psi) Ry(theta) Rx(phi) and back.
[[nodiscard]] Vec3 euler_zyx(const Mat3& A_world_platform);
[[nodiscard]] Mat3 rotation_from_euler_zyx(const Vec3& psi_theta_phi);

}  // namespace tt
