#pragma once
// Quintic Hermite interpolation of the centroid between two setpoints: position, velocity and acceleration
// match at both ends, so the interpolated path is C2 across setpoints (the feed-forward forces depend on
// the acceleration and must not jump).

#include "tt/feedforward/feedforward.hpp"

namespace tt::feedforward {

/// The quintic through (r, v, a) at `from` and at `to` (to.time > from.time), per axis.
class QuinticHermite {
 public:
  /// Throws std::invalid_argument unless to.time > from.time and both are finite.
  QuinticHermite(const PathPoint& from, const PathPoint& to);

  /// Position, velocity, acceleration and jerk at `time` (extrapolates outside [from, to]).
  [[nodiscard]] PathPoint operator()(double time) const;

  [[nodiscard]] double time_begin() const { return time_begin_; }
  [[nodiscard]] double duration() const { return duration_; }

 private:
  double time_begin_{0.0};
  double duration_{0.0};
  Eigen::Matrix<double, 3, 6> coefficients_{};  ///< column j multiplies s^j, s = (t - t0) / h, base frame [m]
};

}  // namespace tt::feedforward
