#pragma once
// The constant description the pose estimator works with (twin/estimation/README.md): the mechanism and its
// load, what the force sensors measure, how noisy the sensors are, and the filter's settings. Built once,
// validated, shared; the estimator's state and the measurements are separate values.
//
// Depends on tt::core only: the estimator runs inside tt-bridge and tt-twin alike and links neither SUNDIALS
// nor DDS.

#include "tt/core/mechanism.hpp"

namespace tt::estimation {

/// What the measured actuator force is. A servo's force sensor reports the force on the platform; a
/// hydraulic cylinder's force from its chamber pressures, p_A A_A - p_B A_B, also carries the cylinder's
/// friction, which the platform does not feel: it is taken off at the measured length rate as
/// viscous_friction v + coulomb_friction tanh(v / coulomb_speed) (the rig model's friction law).
struct ForceSensing {
  bool includes_cylinder_friction{false};
  double viscous_friction{0.0};  ///< [N s/m]
  double coulomb_friction{0.0};  ///< [N]
  double coulomb_speed{1e-3};    ///< [m/s]
};

/// Standard deviations of the sensors (white, per sample) and of the process model's own error.
struct SensorNoise {
  double length{1e-5};       ///< measured actuator length [m]
  double length_rate{1e-4};  ///< measured length rate [m/s]
  double force{0.5};         ///< measured actuator force [N]; enters as process noise (the force is an input)
  /// Uncertainty of a sample's instant: a controller that reports its last cycle's state, read later by the
  /// host, is stamped up to a cycle late. It widens the length and rate noise by rate x this and
  /// acceleration x this [s].
  double stamp{0.0};
  /// Unmodelled accelerations (white noise densities): keep the filter from becoming certain of the twist it
  /// cannot see in the lengths, so that it keeps listening to the forces. [m/s^2/sqrt(Hz)], [rad/s^2/sqrt(Hz)]
  double acceleration_density{2e-3};
  double angular_acceleration_density{5e-2};
};

/// Settings of the filter and of its fallback to the quasi-static estimate.
struct FilterOptions {
  double max_step{1e-3};  ///< longest RK4 step of the prediction [s]; a sample interval is split into equal steps
  /// A sample further than this after the previous one restarts the filter from the quasi-static estimate [s].
  double gap_max{0.1};
  /// Innovation test: a sample whose normalised innovation squared (6 degrees of freedom) exceeds this is not
  /// used; innovation_rejections_max of them in a row mean the filter has diverged: it restarts.
  double innovation_gate{200.0};
  int innovation_rejections_max{5};
  /// The estimate is reported as DYNAMIC once the position standard deviation the filter claims (root of the
  /// trace of its position covariance) is below this; before, the quasi-static estimate is reported [m].
  double converged_position_std{1e-3};
  /// ... and once the innovations agree with what the filter claims: their normalised squares (6 expected),
  /// averaged over converged_nis_time, below converged_nis_average. A filter pulling in a start far from the
  /// truth claims a small covariance before its innovations settle.
  double converged_nis_average{12.0};
  double converged_nis_time{0.1};  ///< [s]
  /// Both conditions must hold this long without a break [s].
  double converged_hold_time{0.3};
  // Initial standard deviations around the quasi-static estimate at a (re)start.
  double initial_position_std{2e-2};          ///< [m]
  double initial_rotation_std{0.1};          ///< [rad]
  double initial_velocity_std{5e-2};           ///< [m/s]
  double initial_angular_velocity_std{0.5};    ///< [rad/s]
};

struct EstimatorModel {
  Mechanism mechanism{paper_mechanism()};  ///< geometry, springs (zero free length, axial damping), inertia
  double payload_mass{0.0};                ///< point mass fixed at the centroid [kg] (no inertia about r)
  bool gravity{false};                     ///< weight of platform and payload along -z of the base frame
  double gravity_acceleration{9.81};       ///< [m/s^2]
  ForceSensing force_sensing{};
  SensorNoise noise{};
  FilterOptions filter{};

  [[nodiscard]] double total_mass() const { return mechanism.platform.mass + payload_mass; }
};

/// Throws std::invalid_argument naming the first missing, non-finite or inconsistent field.
void validate(const EstimatorModel& model);

}  // namespace tt::estimation
