#pragma once
// Loaded statics (PHYSICS.md §4): platform wrench balance with an external force at r and moment about r.

#include <string>
#include <vector>
#include "tt/core/kinematics.hpp"

namespace tt {

/// External load on the platform, base frame.
struct Wrench {
  Vec3 force{Vec3::Zero()};   ///< acts at the centroid r [N]
  Vec3 moment{Vec3::Zero()};  ///< about r [N m]
};

/// Newton settings shared by both solvers.
struct StaticsOptions {
  int max_iterations{50};
  double tolerance{1e-12};  ///< on the residual norm (N, N m)
};

/// The answer of inverse or forward statics, with every verdict a planner needs.
struct StaticsResult {
  Pose pose{};
  Loading loading{};
  bool converged{false};       ///< Newton met the tolerance
  bool exists{false};          ///< an equilibrium was found at all (FK had a solution, Newton did not diverge)
  bool stable{false};          ///< reduced stiffness on the fixed-length manifold positive definite
  bool actuator_pulls{false};  ///< some f_i <= 0 (the strut would have to pull)
  bool cable_slack{false};     ///< some T_i <= 0
  Vec3 reduced_stiffness_eigenvalues{Vec3::Zero()};  ///< [N m / rad]
  int iterations{0};
  double residual_norm{0.0};
};

/// Inverse statics: given the centroid and the load, the orientation and the actuator forces.
[[nodiscard]] StaticsResult inverse_statics(const Mechanism& mechanism, const Vec3& r_world, const Wrench& load,
                                            const StaticsOptions& options = {});

/// Forward statics: given the actuator lengths and the load, the pose minimising V - F.r with the lengths
/// fixed; the actuator forces are the Lagrange multipliers.
[[nodiscard]] StaticsResult forward_statics(const Mechanism& mechanism, const Vec3& length, const Wrench& load,
                                            const StaticsOptions& options = {});

/// Cable tensions with the plate replaced by its three cables (load split F/3 per node).
[[nodiscard]] Vec3 cable_tensions(const Mechanism& mechanism, const Pose& pose, const Vec3& actuator_force,
                                  const Wrench& load);

}  // namespace tt
