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
  int max_iterations{50};   ///< Newton iterations per load step
  /// On the residual norm (N, N m, m), relative to the rig's force scale: converged when
  /// |residual| <= tolerance * (1 + k D + |F| + |M| / d).
  double tolerance{1e-12};
  /// Smallest load-continuation step (fraction of the load) before the solver reports that no equilibrium
  /// exists on the branch continued from the unloaded pose (a fold).
  double continuation_step_min{1.0 / 256.0};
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

/// Inverse statics: given the centroid and the load, the orientation and the actuator forces (Newton on the
/// 6 wrench equations in a rotation increment and the 3 forces, from the unloaded pose A = I; if the full
/// load does not converge directly, the load is applied in continuation steps).
[[nodiscard]] StaticsResult inverse_statics(const Mechanism& mechanism, const Vec3& r_world, const Wrench& load,
                                            const StaticsOptions& options = {});

/// Forward statics: given the actuator lengths and the load, the pose minimising V - F.r with the lengths
/// fixed; the actuator forces are the Lagrange multipliers. Newton on the KKT system from the unloaded FK
/// solution, following the stable branch by load continuation: exists = false when the lengths have no
/// unloaded solution or the branch ends at a fold before the full load. With a moment the pose is solved
/// from the wrench balance with the length constraints (the moment has no potential).
[[nodiscard]] StaticsResult forward_statics(const Mechanism& mechanism, const Vec3& length, const Wrench& load,
                                            const StaticsOptions& options = {});

/// The unloaded equilibrium at r (PHYSICS.md §2, A = I, f = k l, T = k D) as a full StaticsResult, with its
/// reduced stiffness: what the loaded solvers return for a zero load, without any iteration.
[[nodiscard]] StaticsResult unloaded_statics(const Mechanism& mechanism, const Vec3& r_world);

/// Cable tensions with the plate replaced by its three cables (load split F/3 per node): the least-squares
/// solution of the 9 node balances for the 3 tensions, exact when the platform is in equilibrium. A moment
/// M (which the node balances cannot see otherwise) is applied as the minimum-norm node forces phi_i with
/// sum phi_i = 0 and sum (A U_i) x phi_i = M; that split is a convention (the refdata has no tensions for
/// moment cases).
[[nodiscard]] Vec3 cable_tensions(const Mechanism& mechanism, const Pose& pose, const Vec3& actuator_force,
                                  const Wrench& load);

}  // namespace tt
