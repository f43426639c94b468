#include "tt/core/trajectory.hpp"

#include <cmath>
#include <numbers>

namespace tt {

CentroidSample paper_eq31(double t, double period) {
  const double w = 2.0 * std::numbers::pi / period;
  const double c = std::cos(w * t);
  const double s = std::sin(w * t);
  CentroidSample out;
  out.position = {0.2 * c + 0.1 * s, 0.1 * c + 0.2 * s, 0.4};
  out.velocity = {w * (-0.2 * s + 0.1 * c), w * (-0.1 * s + 0.2 * c), 0.0};
  out.acceleration = {-w * w * out.position.x(), -w * w * out.position.y(), 0.0};
  return out;
}

CentroidSample paper_eq32(double t, double period) {
  const double w = 2.0 * std::numbers::pi / period;
  CentroidSample out;
  out.position = {0.0, 0.1 * std::cos(w * t), 0.7};
  out.velocity = {0.0, -0.1 * w * std::sin(w * t), 0.0};
  out.acceleration = {0.0, -w * w * out.position.y(), 0.0};
  return out;
}

}  // namespace tt
