#pragma once
// The right-hand side of the twin (PHYSICS.md §5) as free functions of a constant Model and a State value.
// evaluate() reads as its stages: kinematics, spring forces, actuator forces, rigid-body acceleration
// (Newton-Euler about the centroid, omega in the platform frame), hydraulic chamber and spool rates.

#include <array>
#include "tt/dynamics/model.hpp"

namespace tt::dynamics {

/// Everything the right-hand side computes at one instant. Index i follows PHYSICS.md §1:
/// spring i joins b_i to p_i, actuator i joins b_i to p_{i+1}.
struct Evaluation {
  // kinematics
  Mat3 A_world_platform{Mat3::Identity()};     ///< R(q / |q|)
  Vec3 omega_world{Vec3::Zero()};              ///< A omega_body [rad/s]
  std::array<Vec3, 3> node_world{};            ///< p_i [m]
  std::array<Vec3, 3> node_velocity_world{};   ///< dp_i/dt [m/s]
  Vec3 spring_length{Vec3::Zero()};            ///< l_s,i [m]
  Vec3 spring_rate{Vec3::Zero()};              ///< dl_s,i/dt [m/s]
  std::array<Vec3, 3> spring_direction{};      ///< unit (p_i - b_i)
  Vec3 actuator_length{Vec3::Zero()};          ///< l_i [m]
  Vec3 actuator_rate{Vec3::Zero()};            ///< dl_i/dt [m/s]
  std::array<Vec3, 3> actuator_direction{};    ///< unit (p_{i+1} - b_i)
  // forces
  Vec3 spring_force{Vec3::Zero()};             ///< k l_s + c dl_s/dt, + = tension [N]
  Vec3 actuator_force{Vec3::Zero()};           ///< + = compression [N]; for rigid: the constraint force
  Wrench load{};                               ///< external + gravity, at r / about r, base frame
  // rigid-body acceleration
  Vec3 v_dot_world{Vec3::Zero()};              ///< [m/s^2]
  Vec3 omega_dot_body{Vec3::Zero()};           ///< [rad/s^2]
  // hydraulic
  Vec3 flow_a{Vec3::Zero()};                   ///< valve flow into chamber A [m^3/s]
  Vec3 flow_b{Vec3::Zero()};                   ///< valve flow out of chamber B [m^3/s]
  Vec3 pressure_a_rate{Vec3::Zero()};          ///< [Pa/s]
  Vec3 pressure_b_rate{Vec3::Zero()};          ///< [Pa/s]
  Vec3 spool_rate{Vec3::Zero()};               ///< [1/s]
};

/// The right-hand side at (state, command). Never throws; non-finite input gives non-finite output.
[[nodiscard]] Evaluation evaluate(const Model& model, const State& state, const CommandSample& command);

/// Time derivative of the quaternion, dq/dt = q (x) [0, omega_body] / 2, as [w, x, y, z].
[[nodiscard]] Eigen::Vector4d quaternion_rate(const Quat& q_world_platform, const Vec3& omega_body);

/// The external wrench acting at time t (sum of the pushes whose window contains t), without gravity.
[[nodiscard]] Wrench external_wrench(const Model& model, double t);

/// Top-cable tensions with the plate replaced by its three cables (PHYSICS.md §4), in motion: each node
/// carries its spring and actuator forces and a share of the platform's load including the d'Alembert
/// inertial wrench (-m a, -(Ib omega' + omega x Ib omega)); the force is split F/3 per node and the moment by
/// the least-norm node forces that produce it. The in-plane node balances determine the tensions exactly;
/// the out-of-plane components (carried by the plate's bending) are left to the least-squares residual.
/// At rest in equilibrium this is the statics answer (k D on an unloaded translation).
[[nodiscard]] Vec3 cable_tensions(const Model& model, const State& state, const Evaluation& evaluation);

/// Mechanical energy [J]: kinetic (translation of platform + payload, rotation), spring potential,
/// gravity potential (m g z) and, for the servo, the servo's spring potential k_a/2 (l_cmd - l)^2.
/// Conserved for a held command with all damping off (rigid and servo).
[[nodiscard]] double mechanical_energy(const Model& model, const State& state, const CommandSample& command);

/// Chamber pressures that make the hydraulic actuators deliver `force` at rest: p_B at the mean of supply
/// and tank pressure, p_A from the force balance p_A A_A - p_B A_B = f.
void set_pressures_for_force(const Model& model, State& state, const Vec3& force);

/// An equilibrium at rest with its centroid at r_world under the model's load at t = 0 (gravity, payload, a
/// push active at t = 0): the unloaded closed form A = I when there is no load, the core's inverse statics
/// otherwise. Hydraulic pressures carry the forces, spools at null. Throws std::invalid_argument when the
/// statics has no equilibrium there. `force` (optional) receives the actuator forces.
[[nodiscard]] State equilibrium_state(const Model& model, const Vec3& r_world, Vec3* force = nullptr);

/// The command that holds `state` at rest when the actuators carry `force`: rigid and hydraulic l,
/// servo l + f / k_a.
[[nodiscard]] Vec3 holding_command(const Model& model, const State& state, const Vec3& force);

/// Rigid model only: the velocities projected (in the kinetic-energy metric) so that dl/dt = rate, as an
/// impulsive constraint force would do when the commanded rate jumps. Other models: state unchanged.
[[nodiscard]] State project_velocity(const Model& model, const State& state, const Vec3& rate);

}  // namespace tt::dynamics
