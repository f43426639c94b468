#pragma once
// The constant description of the rig (PHYSICS.md §1). Everything in SI units.
// A Mechanism is built once (from a file or in a test) and never changes; every algorithm of the core is a
// free function taking it by const reference.

#include <array>
#include <Eigen/Core>

namespace tt {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// Limits of one actuator (all three are alike).
struct ActuatorLimits {
  double length_min{0.50};       ///< shortest stroke position [m]
  double length_max{1.20};       ///< longest stroke position [m]
  double force_min{1.0};         ///< least compressive force allowed [N]; > 0 means "must push"
  double force_max{2000.0};      ///< largest compressive force [N]
  double speed_max{2.0};         ///< |dl/dt| limit [m/s]
  double acceleration_max{30.0}; ///< |d2l/dt2| limit [m/s^2]
};

/// The platform as a rigid body.
struct PlatformInertia {
  double mass{2.0};  ///< [kg]
  /// About the centroid, platform frame [kg m^2]; default: the 2 kg uniform equilateral plate of radius 0.2 m,
  /// diag(m d^2/8, m d^2/8, m d^2/4), so that a default Mechanism{} is the paper's rig and validates.
  Mat3 inertia_body{Eigen::Vector3d(0.01, 0.01, 0.02).asDiagonal()};
};

struct Mechanism {
  double d{0.2};               ///< platform node radius [m]
  double D{0.5};               ///< base node radius [m]
  double k{100.0};             ///< lateral spring stiffness, zero free length [N/m]
  double spring_damping{0.5};  ///< axial damping of each spring [N s/m]
  double cable_tension_min{0.0};     ///< least tension a top cable may carry [N]
  double condition_number_max{1e3};  ///< actuator-Jacobian condition number beyond which a pose is "near a singularity"
  ActuatorLimits actuator{};
  PlatformInertia platform{};

  /// Base node i, base frame: b_i = D [cos g_i, sin g_i, 0], g_i = 2 pi i / 3.
  [[nodiscard]] Vec3 base_node(int i) const;
  /// Platform node i in the platform frame: U_i = d [cos(g_i + pi/6), sin(g_i + pi/6), 0].
  [[nodiscard]] Vec3 platform_node_local(int i) const;
};

/// The paper's rig (d = 0.2, D = 0.5, k = 100) with a 2 kg uniform equilateral plate,
/// Ib = diag(m d^2/8, m d^2/8, m d^2/4).
[[nodiscard]] Mechanism paper_mechanism();

/// Throws std::invalid_argument naming the first missing, non-finite or inconsistent field.
void validate(const Mechanism& mechanism);

}  // namespace tt
