#pragma once
// Dynamic feed-forward along a prescribed centroid path (PHYSICS.md §5, "Feed-forward that tracks them").
//
// The centroid path r(t) is imposed; the orientation is not free to choose: it obeys its own Newton-Euler
// equation (spring forces and spring dampers, gyroscopic term), while the translational force balance at each
// instant fixes the three actuator forces (a 3x3 solve given the pose). The actuator lengths follow from the
// pose, their rates from the velocities, and the command compensates the actuator model:
//   rigid: l_cmd = l,    servo: l_cmd = l + (f + c_a dl/dt) / k_a.
//
// Layout as in the core: a constant FeedForwardModel, a state value (orientation, body angular velocity,
// time), and free functions. After validate(), the per-setpoint functions (evaluate, advance, step) never
// throw: what they cannot serve comes back as a Status.

#include <functional>

#include <Eigen/Geometry>

#include "tt/core/actuator.hpp"
#include "tt/core/kinematics.hpp"
#include "tt/core/statics.hpp"
#include "tt/core/trajectory.hpp"

namespace tt::feedforward {

/// Constant description of what the feed-forward compensates. Build it once, validate() it, share it.
struct FeedForwardModel {
  Mechanism mechanism{paper_mechanism()};  ///< geometry, spring stiffness and damping, platform mass and Ib
  bool gravity{false};                     ///< weight of platform and payload, -z of the base frame
  double gravity_acceleration{9.81};       ///< [m/s^2]
  double payload_mass{0.0};                ///< point mass rigidly fixed at the centroid [kg] (adds no inertia about r)
  Wrench external_load{};                  ///< constant external force at r and moment about r, base frame [N, N m]
  /// How the rig turns a commanded length into a force, inverted: rigid l_cmd = l; servo (k_a, c_a); hydraulic
  /// (the cylinder, valve and position loop; stroke from mechanism.actuator).
  ActuatorParams actuator{};
  /// Hydraulic only: the feed-forward compensates the Coulomb friction as
  /// F_c tanh(v / max(coulomb_speed, this)) [m/s]; 0 = exactly as the plant (only for commands evaluated
  /// continuously). The plant's reversal (1 mm/s) passes in ~0.1 ms at the accelerations of eq. 31, far inside
  /// one 2 ms setpoint and one integration substep: inverted exactly, that spike of force rate is aliased into
  /// a command step of ~1 mm, which rings the oil column until a cable goes slack. Spread over 20 mm/s the
  /// reversal takes ~1-2 ms; the loop absorbs the residual 20 N step.
  double friction_reversal_speed{0.02};
};

/// The paper's rig with the reference servo actuators (k_a = 1e5 N/m, c_a = 600 N s/m), no gravity.
[[nodiscard]] FeedForwardModel paper_servo_model();

/// Throws std::invalid_argument naming the first missing, non-finite or inconsistent field (also validates the
/// mechanism; the platform inertia must be symmetric positive definite).
void validate(const FeedForwardModel& model);

/// Total constant load on the platform besides springs and actuators: gravity on platform and payload plus
/// the external load, base frame.
[[nodiscard]] Wrench static_load(const FeedForwardModel& model);

/// The time-varying part: the orientation and its rate. The centroid is not state, it is prescribed.
struct OrientationState {
  double time{0.0};                                                   ///< [s]
  Eigen::Quaterniond q_world_platform{Eigen::Quaterniond::Identity()};  ///< unit, maps platform -> base frame
  Vec3 omega_platform{Vec3::Zero()};                                  ///< angular velocity, platform frame [rad/s]
  // Hydraulic only, set by consistent_hydraulics(). The bore-side pressure is not state: it follows from
  // the force the actuator must deliver (Evaluation::pressure_a). The rod-side pressure is, because one
  // spool sets both chamber flows and leaves the common pressure level to its own dynamics.
  Vec3 pressure_b{Vec3::Zero()};      ///< rod-side chamber pressures [Pa]
  Vec3 command_offset{Vec3::Zero()};  ///< l_cmd - l [m]
};

/// A point of the prescribed centroid path, base frame.
struct PathPoint {
  double time{0.0};         ///< [s]
  CentroidSample centroid;  ///< position [m], velocity [m/s], acceleration [m/s^2]
  /// d(acceleration)/dt [m/s^3]. Only length_commanded_rate depends on it; the rest of the evaluation and the
  /// orientation dynamics do not.
  Vec3 jerk{Vec3::Zero()};
  /// d(jerk)/dt [m/s^4]. Only the hydraulic command uses it (the spool lag is inverted through dx_v/dt).
  Vec3 snap{Vec3::Zero()};
};

/// A centroid path given as a function of time (e.g. the paper's trajectories, or a Hermite segment).
using CentroidPath = std::function<PathPoint(double time)>;

enum class Status {
  ok,
  non_finite,         ///< an input or a result was NaN or infinite
  singular,           ///< the actuator directions are (nearly) coplanar: no force balance
  degenerate_length,  ///< an actuator or spring of zero length
  invalid_time,       ///< time not finite, or not increasing (advance), or the state is not at `from`
};

[[nodiscard]] const char* to_string(Status status);

/// Everything the feed-forward says about one instant.
struct Evaluation {
  Status status{Status::ok};
  Vec3 force{Vec3::Zero()};                  ///< actuator forces, compression + [N]
  Vec3 length{Vec3::Zero()};                 ///< actuator lengths l_i = |p_{i+1} - b_i| [m]
  Vec3 length_rate{Vec3::Zero()};            ///< dl_i/dt [m/s]
  Vec3 length_commanded{Vec3::Zero()};       ///< l_cmd for the configured actuator model [m]
  Vec3 length_commanded_rate{Vec3::Zero()};  ///< d(l_cmd)/dt, uses PathPoint::jerk (hydraulic: and snap) [m/s]
  /// d2l_i/dt2 [m/s^2] (quasi_static(): with the orientation's own rate neglected, exact when unloaded)
  Vec3 length_acceleration{Vec3::Zero()};
  Vec3 force_rate{Vec3::Zero()};             ///< df_i/dt, uses PathPoint::jerk [N/s]
  Vec3 spring_length{Vec3::Zero()};          ///< l_s,i = |p_i - b_i| [m]
  Vec3 euler_zyx{Vec3::Zero()};              ///< [psi, theta, phi] of A [rad]
  double tilt{0.0};                          ///< rotation angle of A (axis-angle magnitude) [rad]
  Vec3 omega_dot_platform{Vec3::Zero()};     ///< d(omega_platform)/dt [rad/s^2]
  Eigen::Vector4d q_dot_wxyz{Eigen::Vector4d::Zero()};  ///< dq/dt, components [w, x, y, z] [1/s]
  // Hydraulic only.
  Vec3 spool{Vec3::Zero()};                ///< spool opening the valve needs, fraction of full [-1, 1]
  Vec3 spool_command{Vec3::Zero()};        ///< what the position loop must ask for (spool lag inverted)
  Vec3 pressure_a{Vec3::Zero()};           ///< bore-side pressure that delivers force + friction [Pa]
  Vec3 pressure_b{Vec3::Zero()};           ///< rod-side pressure (the state's) [Pa]
  Vec3 pressure_a_rate{Vec3::Zero()};      ///< [Pa/s]
  Vec3 pressure_b_rate{Vec3::Zero()};      ///< [Pa/s]
  Vec3 command_offset_rate{Vec3::Zero()};  ///< d(l_cmd - l)/dt [m/s]
  bool saturated{false};  ///< the valve cannot deliver (opening beyond full, or pressures outside tank..supply)
};

/// The feed-forward at one instant: forces, lengths and commands for the state and centroid sample, and the
/// orientation derivative. Never throws; a pose without a force balance is answered by `status`.
[[nodiscard]] Evaluation evaluate(const FeedForwardModel& model, const OrientationState& state,
                                  const PathPoint& point);

/// The state at which the platform rests in static equilibrium with its centroid at `point`: A = I when
/// unloaded, the loaded inverse-statics orientation otherwise (gravity, payload, external load); omega = 0.
/// Throws std::runtime_error if inverse statics does not converge there.
[[nodiscard]] OrientationState equilibrium_state(const FeedForwardModel& model, const PathPoint& point);

/// Hydraulic only: the rod-side pressures and command offset that make the state consistent with `point`
/// (p_B at the mean of supply and tank as tt::dynamics' set_pressures_for_force does at rest, so that p_A
/// from the force balance matches the twin's too; the offset that yields the needed spool opening with
/// no transient). Other models: the state unchanged. equilibrium_state() calls it.
[[nodiscard]] OrientationState consistent_hydraulics(const FeedForwardModel& model, OrientationState state,
                                                     const PathPoint& point);

/// Integrate the orientation dynamics along `path` from state.time to `time_end` with fixed-step RK4 of at
/// most `max_step` seconds (equal steps that land exactly on time_end). time_end < state.time, or a
/// max_step that is not positive, leaves the state unchanged with Status::invalid_time. If an evaluation
/// fails the integration stops there (the returned state's time says where) and the status says why.
[[nodiscard]] OrientationState advance_along(const FeedForwardModel& model, const OrientationState& state,
                                             const CentroidPath& path, double time_end, double max_step = 5e-4,
                                             Status* status_out = nullptr);

/// Integrate the orientation dynamics from one setpoint to the next (state.time must equal from.time):
/// the centroid between them is the quintic Hermite interpolant of (r, v, a) at both ends.
[[nodiscard]] OrientationState advance(const FeedForwardModel& model, const OrientationState& state,
                                       const PathPoint& from, const PathPoint& to, double max_step = 5e-4,
                                       Status* status_out = nullptr);

/// What the IK service does per setpoint: advance from `from` to `to` and evaluate at `to`, with the jerk at
/// `to` taken from the quintic Hermite segment (to.jerk and to.snap are ignored; setpoints carry r, v, a only). Callers
/// that know the exact jerk use advance() and evaluate() instead.
struct StepResult {
  OrientationState state;  ///< at to.time
  Evaluation evaluation;   ///< at to.time, for `state`
};
[[nodiscard]] StepResult step(const FeedForwardModel& model, const OrientationState& state, const PathPoint& from,
                              const PathPoint& to, double max_step = 5e-4);

/// Quasi-static feed-forward for comparison: the platform is treated as if in static equilibrium at each
/// centroid (no inertia). Unloaded: closed-form IK (eq. 30), A = I, f = k l, and for the servo
/// l_cmd = l (1 + k / k_a). Loaded: inverse statics under static_load(model), l_cmd = l + f / k_a.
/// Rates: dl/dt = J v at the static pose (the orientation's own rate neglected), l_cmd rate likewise.
[[nodiscard]] Evaluation quasi_static(const FeedForwardModel& model, const PathPoint& point);

/// The paper's trajectories as CentroidPaths (with jerk).
[[nodiscard]] CentroidPath paper_eq31_path(double period = 1.0);
[[nodiscard]] CentroidPath paper_eq32_path(double period = 1.0);

}  // namespace tt::feedforward
