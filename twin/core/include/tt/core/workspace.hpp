#pragma once
// Is a pose one the rig may be sent to? Every limit is checked and every violation named.

#include "tt/core/limits.hpp"
#include "tt/core/statics.hpp"

namespace tt {

struct WorkspaceVerdict {
  bool ok{false};
  LimitViolations violations;           ///< in the order check_equilibrium() names; name() gives "stroke_max[1]"
  double condition_number{0.0};         ///< of the actuator Jacobian dl/dr at the pose
  StaticsResult statics{};
};

/// Check a centroid under a load: stroke limits, force signs and limits, cable tension, stability, and the
/// distance to a singularity. A zero load uses the closed forms (unloaded_statics), any other load
/// inverse_statics.
[[nodiscard]] WorkspaceVerdict check_workspace(const Mechanism& mechanism, const Vec3& r_world,
                                               const Wrench& load = {});

/// The same checks on an equilibrium already computed (e.g. by forward_statics). Violations, in this order:
/// no_equilibrium (statics did not converge: nothing else is checked), below_base, stroke_min / stroke_max per
/// actuator, force_min / force_max per actuator, cable_slack per cable, unstable, singular (tt/core/limits.hpp).
[[nodiscard]] WorkspaceVerdict check_equilibrium(const Mechanism& mechanism, const StaticsResult& statics);

}  // namespace tt
