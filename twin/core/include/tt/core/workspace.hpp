#pragma once
// Is a pose one the rig may be sent to? Every limit is checked and every violation named.

#include <string>
#include <vector>
#include "tt/core/statics.hpp"

namespace tt {

struct WorkspaceVerdict {
  bool ok{false};
  std::vector<std::string> violations;  ///< e.g. "stroke_max[1]", "force_min[0]", "cable_slack[2]", "unstable", "singular"
  double condition_number{0.0};         ///< of the actuator Jacobian dl/dr at the pose
  StaticsResult statics{};
};

/// Check a centroid under a load: stroke limits, force signs and limits, cable tension, stability, and the
/// distance to a singularity. A zero load uses the closed forms (unloaded_statics), any other load
/// inverse_statics.
[[nodiscard]] WorkspaceVerdict check_workspace(const Mechanism& mechanism, const Vec3& r_world,
                                               const Wrench& load = {});

/// The same checks on an equilibrium already computed (e.g. by forward_statics). Violation names, in this
/// order: "no_equilibrium" (statics did not converge: nothing else is checked), "below_base" (r_z <= 0, a
/// mirror solution), "stroke_min[i]",
/// "stroke_max[i]", "force_min[i]" (f_i below actuator.force_min, or f_i <= 0: the strut would pull),
/// "force_max[i]", "cable_slack[i]" (T_i <= cable_tension_min, or T_i <= 0), "unstable", "singular"
/// (condition number of dl/dr above condition_number_max).
[[nodiscard]] WorkspaceVerdict check_equilibrium(const Mechanism& mechanism, const StaticsResult& statics);

}  // namespace tt
