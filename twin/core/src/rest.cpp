#include "tt/core/rest.hpp"

#include <cstdio>

namespace tt {

std::optional<std::string> why_moving(const Vec3& v_world, const Vec3& omega_body, const RestThresholds& rest) {
  const double speed = v_world.norm(), angular_speed = omega_body.norm();
  if (speed < rest.speed && angular_speed < rest.angular_speed) return std::nullopt;  // NaN is not rest
  char text[200];
  std::snprintf(text, sizeof text,
                "the platform is still moving (%.3g m/s, %.3g rad/s; at rest below %.3g m/s and %.3g rad/s): "
                "a goal starts from rest",
                speed, angular_speed, rest.speed, rest.angular_speed);
  return std::string(text);
}

}  // namespace tt
