#pragma once
// The constant description of a dynamic twin (PHYSICS.md §5) and the time-varying state it integrates.
// A Model is built once and never changes; a State is a plain value, so a twin can be snapshotted, reset to a
// measured state, or run several times in parallel (shadow mode) by copying it.

#include <string>
#include <vector>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include "tt/core/actuator.hpp"
#include "tt/core/mechanism.hpp"
#include "tt/core/mechanism_file.hpp"
#include "tt/core/statics.hpp"

namespace tt::dynamics {

using Quat = Eigen::Quaterniond;

/// An external wrench (base frame) applied to the platform while window_start <= t < window_end.
struct TimedWrench {
  Wrench wrench{};
  double window_start{0.0};  ///< [s]
  double window_end{0.0};    ///< [s]
};

/// CVODE settings. Tolerances are per state group; the relative tolerance applies to all of them.
/// The defaults keep the centroid within 2e-7 m of a 1e-11 reference over 10 s of eq. 31 (servo, rigid and
/// hydraulic) while running well faster than real time (bench/dynamics); the refdata tests tighten them.
struct IntegratorOptions {
  double relative_tolerance{1e-7};
  double absolute_tolerance_position{1e-10};  ///< r [m], quaternion [-]
  double absolute_tolerance_velocity{1e-8};   ///< v [m/s], omega [rad/s]
  double absolute_tolerance_pressure{1.0};    ///< [Pa]
  double absolute_tolerance_spool{1e-9};      ///< [-]
  double max_step{0.0};                       ///< 0 = no limit [s]
  long max_steps_per_advance{500000};
  bool detect_slack{true};                    ///< root finding on the cable tensions (slack events)
};

/// Everything constant about one twin.
struct Model {
  Mechanism mechanism{paper_mechanism()};  ///< geometry, stiffness, spring damping, limits, platform inertia
  double payload_mass{0.0};                ///< point mass rigidly fixed at the centroid [kg]
  bool gravity{false};                     ///< gravity along -z of the base frame
  /// Per spring i, multiplies mechanism.k: 1 intact, 0 broken (fault injection in tt-rig-emulator).
  Vec3 spring_stiffness_scale{Vec3::Ones()};
  /// Hydraulic, per cylinder i: internal leakage across the piston, Q = c (p_A - p_B) from A to B; 0 for a
  /// sound cylinder (fault injection in tt-rig-emulator) [m^3 / (s Pa)].
  Vec3 leakage_coefficient{Vec3::Zero()};
  double gravity_acceleration{9.81};       ///< [m/s^2]
  ActuatorParams actuator{};               ///< which actuator model and its parameters (tt/core/actuator.hpp)
  std::vector<TimedWrench> pushes{};       ///< external wrenches over time windows
  IntegratorOptions integrator{};

  [[nodiscard]] double total_mass() const { return mechanism.platform.mass + payload_mass; }
};

/// Throws std::invalid_argument naming the first inconsistent field (non-positive mass, bad tolerance, ...):
/// the mechanism's and the actuators' own checks, and a spool time constant > 0 (the spool is integrated).
void validate(const Model& model);

/// A rig file onto a model: the mechanism, and what its "model" section says (per-spring stiffness, payload,
/// the actuator model and its parameters when the file has them; the model's own otherwise). The one place a
/// process turns a rig file into the twin's constants; its command-line options apply on top.
void apply(const RigFile& rig, Model& model);

/// The rig file that describes `model` (for tt-calibrate's output): the inverse of apply().
[[nodiscard]] RigFile rig_file_of(const Model& model);

/// The integrated state. Hydraulic fields are ignored by the other models.
struct State {
  double t{0.0};                       ///< time [s]
  Vec3 r_world{0.0, 0.0, 0.4};         ///< platform centroid, base frame [m]
  Quat q_world_platform{Quat::Identity()};  ///< unit quaternion, platform -> base (A = R(q))
  Vec3 v_world{Vec3::Zero()};          ///< dr/dt, base frame [m/s]
  Vec3 omega_body{Vec3::Zero()};       ///< angular velocity in the platform frame [rad/s]
  Vec3 pressure_a{Vec3::Zero()};       ///< hydraulic: bore-side chamber pressures [Pa]
  Vec3 pressure_b{Vec3::Zero()};       ///< hydraulic: rod-side chamber pressures [Pa]
  Vec3 spool{Vec3::Zero()};            ///< hydraulic: spool positions, fraction of full opening [-1, 1]
};

/// The actuator command at one instant: lengths and their first two time derivatives.
struct CommandSample {
  Vec3 length{Vec3::Zero()};        ///< l_cmd [m]
  Vec3 rate{Vec3::Zero()};          ///< dl_cmd/dt [m/s] (rigid, hydraulic feed-forward)
  Vec3 acceleration{Vec3::Zero()};  ///< d2l_cmd/dt2 [m/s^2] (rigid)
};

}  // namespace tt::dynamics
