#pragma once
// The residuals and analytic Jacobians behind the statics solvers (PHYSICS.md §4), exposed so that tests can
// check each Jacobian against central finite differences and other solvers can reuse them.
//
// Orientation increments are spatial (base frame): A <- exp([delta]x) A, delta in rad.
// Unknown ordering of the forward problem: x = [r_world (3), delta (3), force (3)];
// residual ordering: [sum of forces on the platform (3) [N], sum of moments about r (3) [N m],
//                     actuator length minus target (3) [m]].
// The inverse problem uses the first six residual rows and the columns [delta, force].

#include <Eigen/Core>
#include "tt/core/statics.hpp"

namespace tt {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat9 = Eigen::Matrix<double, 9, 9>;

/// Platform wrench balance: [sum f_i s_i - k sum (p_i - b_i) + F ; sum moments about r + M], zero at
/// equilibrium. force = actuator forces (+ = compression) [N].
[[nodiscard]] Vec6 wrench_residual(const Mechanism& mechanism, const Pose& pose, const Vec3& force,
                                   const Wrench& load);

/// d wrench_residual / d[delta, force] (6 x 6) at the pose: the Newton matrix of inverse statics.
[[nodiscard]] Mat6 inverse_statics_jacobian(const Mechanism& mechanism, const Pose& pose, const Vec3& force);

/// Forward-statics (KKT) residual: [wrench_residual ; actuator_lengths(pose) - length].
[[nodiscard]] Vec9 forward_statics_residual(const Mechanism& mechanism, const Pose& pose, const Vec3& force,
                                            const Vec3& length, const Wrench& load);

/// d forward_statics_residual / d[r_world, delta, force] (9 x 9). The load does not enter: F and M are
/// constant in the base frame.
[[nodiscard]] Mat9 forward_statics_jacobian(const Mechanism& mechanism, const Pose& pose, const Vec3& force);

/// Actuator Jacobian dl/dr at fixed orientation (3 x 3, rows are the actuator unit vectors s_i).
[[nodiscard]] Mat3 actuator_jacobian(const Mechanism& mechanism, const Pose& pose);

/// Reduced stiffness on the fixed-length manifold [N m/rad]: the Hessian of V - F.r - sum f_i (l_i - L_i),
/// forces held at the given multipliers, in spatial rotation-increment coordinates with r slaved to keep the
/// lengths. Positive definite <=> the equilibrium is stable. With an external moment the (non-conservative)
/// moment is left out; only the symmetric part of the stiffness is returned.
[[nodiscard]] Mat3 reduced_stiffness(const Mechanism& mechanism, const Pose& pose, const Vec3& force);

}  // namespace tt
