#pragma once
// The constant description of a dynamic twin (PHYSICS.md §5) and the time-varying state it integrates.
// A Model is built once and never changes; a State is a plain value, so a twin can be snapshotted, reset to a
// measured state, or run several times in parallel (shadow mode) by copying it.

#include <string>
#include <vector>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include "tt/core/mechanism.hpp"
#include "tt/core/statics.hpp"

namespace tt::dynamics {

using Quat = Eigen::Quaterniond;

/// Fidelity of the three actuators.
enum class ActuatorModel {
  rigid,      ///< holonomic constraint l_i(t) = l_cmd,i(t); 3 DOF remain
  servo,      ///< linear position servo f_i = k_a (l_cmd,i - l_i) - c_a dl_i/dt
  hydraulic,  ///< double-acting cylinder, servo valve, spool lag, the controller's position loop
};

[[nodiscard]] std::string to_string(ActuatorModel model);
/// Throws std::invalid_argument for a name that is not "rigid", "servo" or "hydraulic".
[[nodiscard]] ActuatorModel actuator_model_from_string(const std::string& name);

struct ServoParams {
  double k_a{1e5};  ///< position stiffness [N/m]
  double c_a{600.0};  ///< damping on the actuator's own length rate [N s/m]
};

/// The rigid model's constraint l - l_cmd = 0 is imposed on the acceleration level with Baumgarte
/// stabilisation  e'' + 2 beta e' + beta^2 e = 0  (critically damped), as the reference data does.
struct RigidParams {
  double baumgarte_beta{20.0};  ///< [1/s]
};

/// One double-acting single-rod cylinder per actuator; the three are alike. Chamber A is the bore side
/// (its pressure extends the actuator = pushes, compression positive), chamber B the rod side.
/// The stroke spans Mechanism::actuator.length_min .. length_max.
struct HydraulicParams {
  double bore_diameter{0.016};         ///< [m]
  double rod_diameter{0.008};          ///< [m]
  double dead_volume{5e-6};            ///< each chamber at its stroke end [m^3]
  double bulk_modulus{1e9};            ///< effective oil bulk modulus beta [Pa]
  double supply_pressure{50e5};        ///< p_S [Pa]
  double tank_pressure{0.0};           ///< p_T [Pa]
  /// No-load extension speed at full valve opening [m/s]; sets the valve flow coefficient K_v
  /// (see valve_coefficient()).
  double no_load_speed{3.0};
  double spool_time_constant{0.005};   ///< first-order lag of the spool [s]
  double position_gain{40.0};          ///< K_p: spool opening (fraction of full) per metre of error [1/m]
  double feedforward_gain{1.0 / 3.0};  ///< K_ff: spool opening per (m/s) of commanded rate [s/m]
  double viscous_friction{20.0};       ///< [N s/m]
  double coulomb_friction{10.0};       ///< [N]
  double coulomb_speed{1e-3};          ///< Coulomb friction is F_c tanh(v / coulomb_speed) [m/s]
  /// Orifice law Q = K_v x sqrt(|dp|) sign(dp) is regularised as K_v x dp / (dp^2 + dp0^2)^(1/4), dp0 this,
  /// so that its derivative stays finite at dp = 0 (the Newton iteration of the BDF needs it) [Pa].
  double pressure_smoothing{1e4};
  double stop_stiffness{1e7};          ///< end stop beyond the stroke range [N/m]
  double stop_damping{1e4};            ///< end stop damping while penetrating [N s/m]

  [[nodiscard]] double area_a() const;  ///< bore area A_A [m^2]
  [[nodiscard]] double area_b() const;  ///< annulus area A_B [m^2]
  /// K_v [m^3 / (s sqrt(Pa))] such that the unloaded cylinder extends at no_load_speed with the valve open.
  [[nodiscard]] double valve_coefficient() const;
};

struct ActuatorParams {
  ActuatorModel model{ActuatorModel::servo};
  RigidParams rigid{};
  ServoParams servo{};
  HydraulicParams hydraulic{};
};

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
  double gravity_acceleration{9.81};       ///< [m/s^2]
  ActuatorParams actuator{};
  std::vector<TimedWrench> pushes{};       ///< external wrenches over time windows
  IntegratorOptions integrator{};

  [[nodiscard]] double total_mass() const { return mechanism.platform.mass + payload_mass; }
};

/// Throws std::invalid_argument naming the first inconsistent field (non-positive mass, bad tolerance, ...).
void validate(const Model& model);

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
