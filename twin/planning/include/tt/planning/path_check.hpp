#pragma once
// Before a goal is accepted, its whole path is checked against the workspace of the rig and the actuators'
// speed and acceleration limits. The first failing time and its reason are reported.

#include <string>

#include "tt/core/limits.hpp"
#include "tt/core/statics.hpp"
#include "tt/planning/path.hpp"

namespace tt::planning {

struct PathCheck {
  bool ok{true};
  double t_fail{0.0};     ///< first failing time from the start of the path [s]
  LimitViolations violations;  ///< at t_fail: the workspace's, or else the speed and acceleration limits'
  std::string reason;     ///< for people, e.g. "outside the workspace (stroke_max[1]) at r = [..]"
};

/// Samples the path every `dt` seconds (and at its end).
[[nodiscard]] PathCheck check_path(const Mechanism& mechanism, const Path& path, const Wrench& load = {},
                                   double dt = 0.002);

/// Actuator length rates and accelerations of the unloaded pose (A = I) moving with the centroid sample.
struct ActuatorRates {
  Vec3 length{Vec3::Zero()};        ///< [m]
  Vec3 rate{Vec3::Zero()};          ///< dl/dt [m/s]
  Vec3 acceleration{Vec3::Zero()};  ///< d2l/dt2 [m/s^2]
};
[[nodiscard]] ActuatorRates actuator_rates(const Mechanism& mechanism, const CentroidSample& centroid);

}  // namespace tt::planning
