#include "tt/feedforward/hermite.hpp"

#include <cmath>
#include <stdexcept>

namespace tt::feedforward {
namespace {

bool finite(const PathPoint& p) {
  return std::isfinite(p.time) && p.centroid.position.allFinite() && p.centroid.velocity.allFinite() &&
         p.centroid.acceleration.allFinite();
}

}  // namespace

QuinticHermite::QuinticHermite(const PathPoint& from, const PathPoint& to) {
  if (!finite(from) || !finite(to)) throw std::invalid_argument("QuinticHermite: non-finite setpoint");
  if (!(to.time > from.time)) throw std::invalid_argument("QuinticHermite: to.time must be after from.time");
  time_begin_ = from.time;
  duration_ = to.time - from.time;
  const double h = duration_;
  // In s = (t - t0)/h the end derivatives scale by h and h^2; the three upper coefficients are the standard
  // quintic Hermite solution of the 3x3 end-condition system.
  const Vec3 dp = to.centroid.position - from.centroid.position;
  const Vec3 v0 = h * from.centroid.velocity;
  const Vec3 v1 = h * to.centroid.velocity;
  const Vec3 a0 = h * h * from.centroid.acceleration;
  const Vec3 a1 = h * h * to.centroid.acceleration;
  coefficients_.col(0) = from.centroid.position;
  coefficients_.col(1) = v0;
  coefficients_.col(2) = 0.5 * a0;
  coefficients_.col(3) = 10.0 * dp - 6.0 * v0 - 4.0 * v1 - 1.5 * a0 + 0.5 * a1;
  coefficients_.col(4) = -15.0 * dp + 8.0 * v0 + 7.0 * v1 + 1.5 * a0 - a1;
  coefficients_.col(5) = 6.0 * dp - 3.0 * v0 - 3.0 * v1 - 0.5 * a0 + 0.5 * a1;
}

PathPoint QuinticHermite::operator()(double time) const {
  const double h = duration_;
  const double s = (time - time_begin_) / h;
  const auto& c = coefficients_;
  // Horner in s for each derivative.
  const Vec3 p = c.col(0) + s * (c.col(1) + s * (c.col(2) + s * (c.col(3) + s * (c.col(4) + s * c.col(5)))));
  const Vec3 dp = c.col(1) + s * (2.0 * c.col(2) + s * (3.0 * c.col(3) + s * (4.0 * c.col(4) + s * 5.0 * c.col(5))));
  const Vec3 ddp = 2.0 * c.col(2) + s * (6.0 * c.col(3) + s * (12.0 * c.col(4) + s * 20.0 * c.col(5)));
  const Vec3 dddp = 6.0 * c.col(3) + s * (24.0 * c.col(4) + s * 60.0 * c.col(5));
  const Vec3 ddddp = 24.0 * c.col(4) + s * 120.0 * c.col(5);
  PathPoint out;
  out.time = time;
  out.centroid.position = p;
  out.centroid.velocity = dp / h;
  out.centroid.acceleration = ddp / (h * h);
  out.jerk = dddp / (h * h * h);
  out.snap = ddddp / (h * h * h * h);
  return out;
}

}  // namespace tt::feedforward
