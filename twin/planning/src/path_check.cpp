#include "tt/planning/path_check.hpp"

#include <cmath>
#include <cstdio>

#include "tt/core/workspace.hpp"

namespace tt::planning {
namespace {

std::string format_vector(const Vec3& v) {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "[%.4f, %.4f, %.4f]", v.x(), v.y(), v.z());
  return buffer;
}

// The first limit the sample breaks, or an empty string.
std::string first_violation(const Mechanism& mechanism, const CentroidSample& sample, const Wrench& load) {
  if (!sample.position.allFinite() || !sample.velocity.allFinite() || !sample.acceleration.allFinite())
    return "non-finite centroid";
  const WorkspaceVerdict verdict = check_workspace(mechanism, sample.position, load);
  if (!verdict.ok) {
    std::string reason = "outside the workspace (";
    for (std::size_t i = 0; i < verdict.violations.size(); ++i)
      reason += (i ? ", " : "") + verdict.violations[i];
    return reason + ") at r = " + format_vector(sample.position);
  }
  const ActuatorRates rates = actuator_rates(mechanism, sample);
  for (int i = 0; i < 3; ++i) {
    char buffer[160];
    if (std::abs(rates.rate[i]) > mechanism.actuator.speed_max) {
      std::snprintf(buffer, sizeof buffer, "actuator %d speed %.3f m/s over its limit %.3f m/s", i,
                    std::abs(rates.rate[i]), mechanism.actuator.speed_max);
      return buffer;
    }
    if (std::abs(rates.acceleration[i]) > mechanism.actuator.acceleration_max) {
      std::snprintf(buffer, sizeof buffer, "actuator %d acceleration %.3f m/s^2 over its limit %.3f m/s^2", i,
                    std::abs(rates.acceleration[i]), mechanism.actuator.acceleration_max);
      return buffer;
    }
  }
  return {};
}

}  // namespace

ActuatorRates actuator_rates(const Mechanism& mechanism, const CentroidSample& centroid) {
  ActuatorRates out;
  for (int i = 0; i < 3; ++i) {
    const Vec3 strut = centroid.position + mechanism.platform_node_local((i + 1) % 3) - mechanism.base_node(i);
    const double l = strut.norm();
    const Vec3 s = strut / l;
    const double along = s.dot(centroid.velocity);
    out.length[i] = l;
    out.rate[i] = along;
    // d2l/dt2 = s.a + (|v|^2 - (s.v)^2) / l: the second term is the strut turning.
    out.acceleration[i] = s.dot(centroid.acceleration) + (centroid.velocity.squaredNorm() - along * along) / l;
  }
  return out;
}

PathCheck check_path(const Mechanism& mechanism, const Path& path, const Wrench& load, double dt) {
  const double T = path.duration();
  if (!std::isfinite(T)) return {false, 0.0, "non-finite path duration"};
  const long steps = static_cast<long>(std::ceil(T / dt));
  for (long n = 0; n <= steps; ++n) {
    const double t = std::min(T, static_cast<double>(n) * dt);
    const std::string reason = first_violation(mechanism, path.sample(t), load);
    if (!reason.empty()) return {false, t, reason};
  }
  return {};
}

}  // namespace tt::planning
