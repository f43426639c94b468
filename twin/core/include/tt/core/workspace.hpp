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
/// distance to a singularity.
[[nodiscard]] WorkspaceVerdict check_workspace(const Mechanism& mechanism, const Vec3& r_world,
                                               const Wrench& load = {});

}  // namespace tt
