#pragma once
// The paper's reference trajectories of the centroid (base frame, SI), and their derivatives.

#include "tt/core/mechanism.hpp"

namespace tt {

struct CentroidSample {
  Vec3 position{Vec3::Zero()};      ///< [m]
  Vec3 velocity{Vec3::Zero()};      ///< [m/s]
  Vec3 acceleration{Vec3::Zero()};  ///< [m/s^2]
};

/// Eq. 31: ellipse x = 0.2 cos w t + 0.1 sin w t, y = 0.1 cos w t + 0.2 sin w t, z = 0.4, w = 2 pi / period.
[[nodiscard]] CentroidSample paper_eq31(double t, double period = 1.0);
/// Eq. 32: line x = 0, y = 0.1 cos w t, z = 0.7.
[[nodiscard]] CentroidSample paper_eq32(double t, double period = 1.0);

}  // namespace tt
