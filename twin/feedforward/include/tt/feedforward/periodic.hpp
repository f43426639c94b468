#pragma once
// The periodic orientation motion along a periodic centroid path (PHYSICS.md §5): a start that is not
// consistent leaves an ~8 Hz orientation oscillation that decays only as fast as the spring damping lets it,
// so for a periodic path we solve for the initial orientation and angular velocity that repeat after one
// period (single shooting, Newton with a finite-difference monodromy matrix on the 6-dimensional tangent
// space: rotation increment in the platform frame, angular velocity).

#include "tt/feedforward/feedforward.hpp"

namespace tt::feedforward {

struct PeriodicOptions {
  int max_iterations{20};
  double tolerance{1e-11};          ///< on |rotation mismatch| [rad] + |omega mismatch| [rad/s] after a period
  double max_step{5e-4};            ///< RK4 step of the orientation integration [s]
  double perturbation{1e-6};        ///< finite-difference step for the monodromy matrix [rad, rad/s]
  double max_newton_increment{0.5}; ///< Newton increments are scaled down to this norm (robustness far away)
};

struct PeriodicResult {
  OrientationState state;  ///< at time t0: q and omega that repeat after one period
  bool converged{false};
  int iterations{0};
  double residual_norm{0.0};  ///< of the final period mismatch
  /// Eigenvalue moduli of the monodromy matrix at the solution: all < 1 means the periodic motion attracts
  /// nearby starts (it does, through the spring damping); close to 1 means slowly.
  Eigen::Matrix<double, 6, 1> floquet_moduli{Eigen::Matrix<double, 6, 1>::Zero()};
};

/// Newton shooting from `guess` (its time is replaced by t0). Throws std::invalid_argument for a period
/// that is not positive and finite; a path on which the evaluation fails reports converged = false.
[[nodiscard]] PeriodicResult find_periodic_orientation(const FeedForwardModel& model, const CentroidPath& path,
                                                       double t0, double period, const OrientationState& guess,
                                                       const PeriodicOptions& options = {});

}  // namespace tt::feedforward
