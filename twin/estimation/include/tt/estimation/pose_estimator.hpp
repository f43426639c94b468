#pragma once
// The platform's pose and velocity from the measured actuator lengths, length rates and forces, sample by
// sample: an extended Kalman filter whose process model is the platform's rigid-body dynamics (PHYSICS.md §5)
// driven by the measured forces, and whose measurements are the lengths and their rates. Why this design and
// what it achieves: twin/estimation/README.md.
//
// Layout as in the core: a constant EstimatorModel, a mutable EstimatorState (a plain value: copy it to
// snapshot), and free functions. update() never throws; what it cannot serve comes back in Estimate.

#include <cstdint>
#include <limits>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "tt/core/kinematics.hpp"
#include "tt/estimation/model.hpp"

namespace tt::estimation {

using Mat12 = Eigen::Matrix<double, 12, 12>;

/// One sample of the rig's sensors.
struct Measurement {
  double t{0.0};                    ///< instant of the measurement [s], any origin, increasing
  Vec3 length{Vec3::Zero()};        ///< actuator lengths [m]
  Vec3 length_rate{Vec3::Zero()};   ///< [m/s]
  Vec3 force{Vec3::Zero()};         ///< actuator forces as the sensors report them, + = compression [N]
};

/// Which estimate an Estimate carries.
enum class EstimateKind : std::uint8_t {
  none,          ///< no pose at all (the lengths have no forward-statics solution, or are not finite)
  quasi_static,  ///< the fallback: forward statics of the measured lengths as if at rest (velocity 0)
  dynamic,       ///< the filter's estimate (pose and velocity)
};

/// Why the estimate is not the filter's, or dynamic with none.
enum class FallbackReason : std::uint8_t {
  none,
  starting,            ///< first sample, or the filter has not yet converged after a (re)start
  non_finite_input,    ///< a length, rate, force or the time is NaN or infinite
  time_not_increasing, ///< the sample is not later than the previous one (it was not used)
  gap,                 ///< longer than FilterOptions::gap_max since the previous sample: restarted
  diverged,            ///< innovation test failed innovation_rejections_max times in a row, or the state became non-finite
  no_solution,         ///< the lengths have no forward-statics solution
};

[[nodiscard]] const char* to_string(EstimateKind kind);
[[nodiscard]] const char* to_string(FallbackReason reason);

struct Estimate {
  EstimateKind kind{EstimateKind::none};
  FallbackReason reason{FallbackReason::none};
  Vec3 r_world{Vec3::Constant(std::numeric_limits<double>::quiet_NaN())};  ///< centroid, base frame [m]
  Eigen::Quaterniond q_world_platform{Eigen::Quaterniond::Identity()};     ///< platform -> base
  Vec3 v_world{Vec3::Zero()};       ///< dr/dt, base frame [m/s] (0 for quasi_static)
  Vec3 omega_body{Vec3::Zero()};    ///< angular velocity, platform frame [rad/s] (0 for quasi_static)
  double position_std{0.0};         ///< what the filter claims: root of the trace of its position covariance [m]
  double innovation_nis{0.0};       ///< normalised innovation squared of this sample (6 dof)
};

/// The filter's memory between samples. Default-constructed: not started (the next sample starts it).
struct EstimatorState {
  bool started{false};
  double t{0.0};                     ///< [s]
  Vec3 r_world{Vec3::Zero()};
  Eigen::Quaterniond q_world_platform{Eigen::Quaterniond::Identity()};
  Vec3 v_world{Vec3::Zero()};
  Vec3 omega_body{Vec3::Zero()};
  /// Covariance of the error state [dr (3), dtheta (3, spatial: A <- exp([dtheta]x) A), dv (3), domega_body (3)].
  Mat12 covariance{Mat12::Identity()};
  Vec3 platform_force{Vec3::Zero()};  ///< the previous sample's platform-side force [N]
  Vec3 length_rate{Vec3::Zero()};     ///< the previous sample's measured length rates [m/s]
  int rejections_in_a_row{0};
  double nis_average{0.0};            ///< of the normalised innovation squared, over FilterOptions::converged_nis_time
  std::optional<double> settled_since;  ///< time since which the convergence conditions hold; none: they do not
  bool converged{false};              ///< has reported DYNAMIC since the last (re)start
};

/// The fallback: the pose forward statics gives for the measured lengths under the model's constant load
/// (the unloaded closed form, A = I, without gravity), velocity zero; kind none when there is no solution.
[[nodiscard]] Estimate quasi_static_estimate(const EstimatorModel& model, const Vec3& length);

/// The force the actuators exert on the platform, from what the sensors report (ForceSensing).
[[nodiscard]] Vec3 platform_force(const EstimatorModel& model, const Vec3& force_measured, const Vec3& length_rate);

/// One sample: predict the state to measurement.t with the dynamics driven by the forces (first-order hold
/// between the previous and this sample's platform-side force), correct it with the lengths and rates.
/// The first sample (or one after a gap, a divergence or non-finite input) starts the filter from the
/// quasi-static estimate at rest; until it has converged, and whenever it cannot serve, the quasi-static
/// estimate is returned with the reason. `model` must have passed validate().
[[nodiscard]] Estimate update(const EstimatorModel& model, EstimatorState& state, const Measurement& measurement);

/// Forget everything: the next sample starts the filter again.
void reset(EstimatorState& state);

}  // namespace tt::estimation
