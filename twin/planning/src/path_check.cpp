#include "tt/planning/path_check.hpp"

#include <cmath>
#include <cstdio>
#include <utility>

#include "tt/core/workspace.hpp"

namespace tt::planning {
namespace {

std::string format_vector(const Vec3& v) {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "[%.4f, %.4f, %.4f]", v.x(), v.y(), v.z());
  return buffer;
}

// The limits the sample breaks (empty when none), and the text that names them.
LimitViolations violations_at(const Mechanism& mechanism, const CentroidSample& sample, const Wrench& load,
                              std::string& reason) {
  LimitViolations out;
  if (!sample.position.allFinite() || !sample.velocity.allFinite() || !sample.acceleration.allFinite()) {
    out.push_back({.limit = Limit::not_finite, .quantity = Quantity::centroid});
    reason = "non-finite centroid";
    return out;
  }
  const WorkspaceVerdict verdict = check_workspace(mechanism, sample.position, load);
  if (!verdict.ok) {
    reason = "outside the workspace (" + names(verdict.violations) + ") at r = " + format_vector(sample.position);
    return verdict.violations;
  }
  const ActuatorRates rates = actuator_rates(mechanism, sample);
  check_speed(mechanism, Quantity::length_rate, rates.rate, out);
  check_acceleration(mechanism, rates.acceleration, out);
  if (!out.empty()) reason = describe(out.front());
  return out;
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
  if (!std::isfinite(T)) return {false, 0.0, {{.limit = Limit::not_finite}}, "non-finite path duration"};
  const long steps = static_cast<long>(std::ceil(T / dt));
  for (long n = 0; n <= steps; ++n) {
    const double t = std::min(T, static_cast<double>(n) * dt);
    std::string reason;
    LimitViolations violations = violations_at(mechanism, path.sample(t), load, reason);
    if (!violations.empty()) return {false, t, std::move(violations), std::move(reason)};
  }
  return {};
}

}  // namespace tt::planning
