#pragma once
// Identification of the rig's parameters from a recorded run (twin/calibration/README.md is the contract).
// Pure core: no DDS, no MCAP. The input is what the rig's own sensors reported (RigState) and the commands it
// was given (ActuatorCommand); the twin's truth is never an input.
//
// Two least-squares problems, in this order:
//  1. the servo actuators, linear in (k_a, c_a): f_i = k_a (l_cmd,i - l_i) - c_a dl_i/dt, every measured sample
//     and actuator one row (PHYSICS.md §5);
//  2. the platform and springs (k_0, k_1, k_2, c, m, I_xx, I_yy), by output error: the recorded commands
//     drive tt::dynamics' Simulator exactly as the lockstep twin applies them (first-order hold from each
//     command's stamp) and Gauss-Newton (Levenberg-Marquardt) fits the predicted lengths and forces to the
//     measured ones, with the servo parameters of step 1. The dynamics are not linear in these parameters once
//     the orientation is not measured (three lengths do not give the six pose coordinates, and the twist is
//     what the inertia and the springs decide), so this step is nonlinear; the initial orientation and angular
//     velocity are fitted with them as nuisance parameters, because the lightly damped 4-8 Hz twist modes keep
//     any error in the initial state for seconds.
// Each parameter comes with its standard deviation (the Gauss-Newton covariance, residuals weighted by their
// fitted noise), and each problem with the condition number of its column-scaled Jacobian: a recording that
// does not excite a parameter shows as a large condition number and Status::ill_conditioned, never as a
// silent answer.

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tt/core/limits.hpp"
#include "tt/core/trajectory.hpp"
#include "tt/dynamics/model.hpp"

namespace tt::calibration {

/// What the rig's sensors reported at one instant (tt/rig/state), in the run's clock.
struct Measurement {
  double t{0.0};                   ///< stamp [s]
  Vec3 length{Vec3::Zero()};       ///< measured actuator lengths [m]
  Vec3 length_rate{Vec3::Zero()};  ///< measured length rates [m/s]
  Vec3 force{Vec3::Zero()};        ///< measured actuator forces, + = compression [N]
  bool pose_valid{false};          ///< the rig's pose estimate below is there (only the first one used is read)
  Vec3 r_world{Vec3::Zero()};      ///< centroid estimate, base frame [m]
  dynamics::Quat q_world_platform{dynamics::Quat::Identity()};  ///< orientation estimate, platform -> base
  Vec3 v_world{Vec3::Zero()};      ///< centroid velocity estimate, base frame [m/s]
  Vec3 omega_body{Vec3::Zero()};   ///< angular velocity estimate, platform frame [rad/s]
};

/// One actuator command (tt/ik/command) as the rig applies it: from `t` on, l_cmd(t') = length + rate (t' - t),
/// until the next command.
struct Command {
  double t{0.0};              ///< stamp [s]
  Vec3 length{Vec3::Zero()};  ///< [m]
  Vec3 rate{Vec3::Zero()};    ///< [m/s]
};

/// A recorded run: both sequences in increasing time. Measurements before the first command are not used.
struct Recording {
  std::vector<Command> commands;
  std::vector<Measurement> measurements;
};

/// The parameters identified, in this order in Result::parameters.
enum class Parameter {
  spring_stiffness_0,  ///< k of spring 0 = mechanism.k * spring_stiffness_scale[0] [N/m]
  spring_stiffness_1,
  spring_stiffness_2,
  spring_damping,      ///< c, all three springs [N s/m]
  mass,                ///< platform plus anything fixed at its centroid (a payload cannot be told apart) [kg]
  /// Platform frame, about the centroid [kg m^2]. I_zz is not a separate unknown: it moves with I_xx + I_yy
  /// (I_zz - I_xx - I_yy stays the nominal's; 0 for a thin plate, the perpendicular-axis theorem), because a
  /// thin plate sits exactly on the triangle-inequality bound I_zz <= I_xx + I_yy, which a free I_zz would
  /// cross with the first step of the fit.
  inertia_xx,
  inertia_yy,
  servo_stiffness,     ///< k_a [N/m]
  servo_damping,       ///< c_a [N s/m]
};
inline constexpr int kParameterCount = 9;
inline constexpr int kPlatformParameterCount = 7;  ///< the first seven: output-error problem

/// "spring_stiffness_0", ... (the report's names).
[[nodiscard]] std::string to_string(Parameter parameter);
/// "N/m", "N s/m", "kg", "kg m^2".
[[nodiscard]] std::string unit_of(Parameter parameter);
/// The parameter's value in a model.
[[nodiscard]] double value_in(const dynamics::Model& model, Parameter parameter);
/// The model with the parameter set (mass: platform mass, payload set to 0; stiffness: through the scale;
/// inertia: I_zz moves with it, see Parameter).
void set_in(dynamics::Model& model, Parameter parameter, double value);

struct Options {
  /// Column-scaled condition number above which a problem is reported ill-conditioned [-].
  double condition_max{1e4};
  /// A parameter whose standard deviation exceeds this fraction of its estimate is reported not identified.
  double relative_std_max{0.05};
  int max_iterations{15};
  /// Finite-difference step of the output-error Jacobian, relative to each parameter's scale.
  double relative_step{1e-5};
  /// Output-error residuals are taken at most at this many instants (evenly spread); the simulation still
  /// applies every command.
  std::size_t max_residual_samples{3000};
  /// Measurements with a command older than this are skipped (the rig held, or the recorder lost commands) [s].
  double max_command_age{0.05};
  /// Called after each Levenberg-Marquardt iteration of the output-error fit (for a progress log): the
  /// iteration (from 1), the weighted cost (sum of squared residuals over their fitted noise), the fitted noise
  /// of the lengths [m] and of the forces [N].
  std::function<void(int iteration, double cost, double sigma_length, double sigma_force)> on_iteration{};
};

struct ParameterEstimate {
  Parameter parameter{};
  double nominal{0.0};
  double estimate{0.0};
  double std{0.0};          ///< one standard deviation [unit of the parameter]
  bool identified{false};   ///< std <= relative_std_max |estimate| and the problem is well conditioned
};

enum class Status {
  ok,                ///< every parameter identified
  ill_conditioned,   ///< the recording does not excite every parameter: see condition numbers and stds
  no_data,           ///< too few usable measurements or commands
  unsupported,       ///< an actuator model this identifier does not handle (rigid, hydraulic)
  failed,            ///< the simulation failed for the parameters tried
};
[[nodiscard]] std::string to_string(Status status);

struct Result {
  Status status{Status::no_data};
  std::string message;                       ///< for people: what was found, what is wrong
  std::vector<ParameterEstimate> parameters; ///< kParameterCount entries, in Parameter order (when estimated)
  double condition_number_actuator{0.0};     ///< of the servo regression [-]
  double condition_number_platform{0.0};     ///< of the output-error problem, nuisance projected out [-]
  double residual_rms_length{0.0};           ///< output error, final fit [m]
  double residual_rms_force{0.0};            ///< output error, final fit [N]
  double residual_rms_actuator{0.0};         ///< servo regression [N]
  std::size_t samples_used{0};               ///< measurements in the servo regression
  std::size_t residual_samples{0};           ///< instants in the output-error fit
  int iterations{0};
  dynamics::Model model;                     ///< the nominal model with every estimate applied
};

/// Identifies the parameters above from `recording`, starting from `nominal` (its actuator model must be
/// servo; gravity, geometry and limits are taken as known). Never throws for data: a recording it cannot use
/// gives Status::no_data with a message. Throws std::invalid_argument for an invalid nominal model.
[[nodiscard]] Result identify(const dynamics::Model& nominal, const Recording& recording, const Options& options = {});

/// The lengths and forces the model predicts at each measurement time of `recording`, the commands applied as
/// the lockstep twin applies them, from `initial` (at the first measurement after the first command).
struct Prediction {
  std::vector<double> t;
  std::vector<Vec3> length;
  std::vector<Vec3> force;
  bool ok{true};
  std::string message;
};
[[nodiscard]] Prediction predict(const dynamics::Model& model, const Recording& recording,
                                 const dynamics::State& initial);

/// The initial state identify() starts from: the first usable measurement's pose estimate (or the forward
/// kinematics of its lengths at rest when it has none). std::nullopt without a usable measurement.
[[nodiscard]] std::optional<dynamics::State> initial_state(const dynamics::Model& model, const Recording& recording);

/// The excitation goal: a centroid path that moves every parameter (three incommensurate sines in x, y, z,
/// faded in and out with a quintic so that it starts and ends at rest with zero acceleration). Translation in
/// z with x and y excites the mass and the three springs apart; the rates excite the dampings; the platform's
/// dynamic twist along it excites the inertia. The defaults stay inside the paper rig's stroke (0.5-1.2 m)
/// and well under its speed limit (2 m/s): peak actuator rate about 0.8 m/s.
struct Excitation {
  Vec3 center{0.0, 0.0, 0.5};        ///< [m]
  Vec3 amplitude{0.10, 0.10, 0.06};  ///< [m]
  Vec3 frequency{0.55, 0.85, 1.25};  ///< [Hz]
  Vec3 phase{0.0, 1.0, 2.0};         ///< [rad]
  double duration{12.0};             ///< [s]
  double fade{1.5};                  ///< fade-in and fade-out time [s]
};
[[nodiscard]] CentroidSample excitation_path(const Excitation& excitation, double t);

/// What an excitation would give before it is run: the rig's limits along it, and the identification of the
/// nominal rig's own simulated run of it (what identify() would report on a rig that is the nominal one).
struct ExcitationDesign {
  /// Limits broken along the path (the unloaded workspace every 10 ms, the IK lengths' rates and
  /// accelerations every 1 ms), the first of each name; empty: the path is inside the limits.
  LimitViolations violations;
  Vec3 length_min{Vec3::Zero()};     ///< per actuator over the path [m]
  Vec3 length_max{Vec3::Zero()};     ///< [m]
  double rate_max{0.0};              ///< largest |dl/dt| [m/s]
  double acceleration_max{0.0};      ///< largest |d2l/dt2| [m/s^2]
  /// identify() on the nominal rig driven along the path at 1 kHz by its quasi-static servo commands, as the
  /// lockstep twin applies them, with Gaussian sensor noise of the given standard deviations (fixed seed):
  /// its condition numbers and standard deviations are what a run of the goal can expect. Not run (status
  /// no_data) when the path breaks a limit.
  Result identification;
};
[[nodiscard]] ExcitationDesign design_excitation(const dynamics::Model& nominal, const Excitation& excitation,
                                                 double noise_length, double noise_force,
                                                 const Options& options = {});

}  // namespace tt::calibration
