#pragma once
// The constant description of the three actuators (PHYSICS.md §5), beside the Mechanism that gives their
// stroke and limits: how a commanded length becomes a force. One description for every component: the twin
// integrates it (tt::dynamics), the feed-forward inverts it (tt::feedforward), the rig describes itself with
// it (RigDescription, services/convert), the bridge reads forces through its cylinder areas.

#include <string>

#include "tt/core/mechanism.hpp"

namespace tt {

/// Fidelity of the three actuators.
enum class ActuatorKind {
  rigid,      ///< holonomic constraint l_i(t) = l_cmd,i(t); 3 DOF remain
  servo,      ///< linear position servo f_i = k_a (l_cmd,i - l_i) - c_a dl_i/dt, compression +
  hydraulic,  ///< double-acting cylinder, critically lapped servo valve, spool lag, the controller's position loop
};

[[nodiscard]] std::string to_string(ActuatorKind kind);
/// Throws std::invalid_argument for a name that is not "rigid", "servo" or "hydraulic".
[[nodiscard]] ActuatorKind actuator_kind_from_string(const std::string& name);

/// The rigid model's constraint l - l_cmd = 0 is imposed on the acceleration level with Baumgarte
/// stabilisation  e'' + 2 beta e' + beta^2 e = 0  (critically damped), as the reference data does.
struct RigidParams {
  double baumgarte_beta{20.0};  ///< [1/s]
};

struct ServoParams {
  double k_a{1e5};    ///< position stiffness [N/m]
  double c_a{600.0};  ///< damping on the actuator's own length rate [N s/m]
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
  /// (see valve_coefficient()). Sized above the 1.56 m/s of actuator rate that eq. 31 at 1 Hz needs with its
  /// dynamic tilt, and above the planner's speed_max of 2 m/s.
  double no_load_speed{3.0};
  double spool_time_constant{0.005};   ///< first-order lag of the spool [s]
  double position_gain{40.0};          ///< K_p: spool opening (fraction of full) per metre of error [1/m]
  /// K_ff: spool opening per (m/s) of commanded rate [s/m]; 1 / no_load_speed opens the valve as far as the
  /// commanded rate needs when unloaded.
  double feedforward_gain{1.0 / 3.0};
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

/// The actuators: which model, and the parameters of each (only those of `kind` are used).
struct ActuatorParams {
  ActuatorKind kind{ActuatorKind::servo};
  RigidParams rigid{};
  ServoParams servo{};
  HydraulicParams hydraulic{};
};

/// Throws std::invalid_argument naming the first non-finite or inconsistent field of the model in use
/// ("actuator.<field> ..."). The spool time constant may be 0 here (an ideal valve); a component that
/// integrates the spool or inverts the position loop adds its own stricter conditions.
void validate(const ActuatorParams& actuator);

}  // namespace tt
