#pragma once
// A centroid path in time: a sequence of segments, each a smooth function of time, that the planner samples
// at the control rate. Every segment joins the previous one with continuous position, velocity and
// acceleration, so the dynamic feed-forward never sees a jump.

#include <variant>
#include <vector>

#include "tt/core/trajectory.hpp"

namespace tt::planning {

/// Quintic in time per axis from (p0, v0, a0) to (p1, v1, a1) over `duration`; minimum-jerk when the end
/// velocities and accelerations are zero.
struct QuinticSegment {
  Vec3 p0{Vec3::Zero()}, v0{Vec3::Zero()}, a0{Vec3::Zero()};
  Vec3 p1{Vec3::Zero()}, v1{Vec3::Zero()}, a1{Vec3::Zero()};
};

/// Periodic curve r(phi) = centre + radius_a cos(phi) + radius_b sin(phi) (an ellipse; a line when
/// radius_b = 0), with a phase whose rate moves smoothly from rate_begin to rate_end [rad/s]:
/// phi(t) = phase_begin + rate_begin t + (rate_end - rate_begin) T S(t/T), S(s) = 2.5 s^4 - 3 s^5 + s^6,
/// so dphi/dt follows the minimum-jerk blend and its first two derivatives vanish at both ends.
struct PeriodicSegment {
  Vec3 centre{Vec3::Zero()};
  Vec3 radius_a{Vec3::Zero()};
  Vec3 radius_b{Vec3::Zero()};
  double phase_begin{0.0};  ///< [rad]
  double rate_begin{0.0};   ///< [rad/s]
  double rate_end{0.0};     ///< [rad/s]
};

struct Segment {
  double t_begin{0.0};   ///< [s] from the start of the path
  double duration{0.0};  ///< [s]
  std::variant<QuinticSegment, PeriodicSegment> shape{};
  bool measured{false};  ///< part of the goal proper (not a lead-in or run-out): tracking is scored here
};

class Path {
 public:
  /// Appends a segment starting where the previous one ends.
  void append(double duration, std::variant<QuinticSegment, PeriodicSegment> shape, bool measured = false);

  /// The centroid at time t from the start; held at the last sample after the end, first before the start.
  [[nodiscard]] CentroidSample sample(double t) const;
  [[nodiscard]] double duration() const;
  [[nodiscard]] bool empty() const { return segments_.empty(); }
  [[nodiscard]] const std::vector<Segment>& segments() const { return segments_; }

 private:
  std::vector<Segment> segments_;
};

/// The sample of one segment at local time tau in [0, duration].
[[nodiscard]] CentroidSample sample_segment(const Segment& segment, double tau);

}  // namespace tt::planning
