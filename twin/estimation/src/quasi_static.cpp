#include <optional>

#include "tt/core/statics.hpp"
#include "tt/estimation/pose_estimator.hpp"

namespace tt::estimation {

Estimate quasi_static_estimate(const EstimatorModel& model, const Vec3& length) {
  Estimate e;
  e.kind = EstimateKind::none;
  e.reason = FallbackReason::no_solution;
  if (!length.allFinite()) {
    e.reason = FallbackReason::non_finite_input;
    return e;
  }
  const double weight = model.gravity ? model.total_mass() * model.gravity_acceleration : 0.0;
  if (weight <= 0.0) {
    // Without a load the statics' answer is the closed form (A = I).
    const std::optional<Vec3> r = forward_kinematics(model.mechanism, length);
    if (!r) return e;
    e.r_world = *r;
    e.q_world_platform = Eigen::Quaterniond::Identity();
  } else {
    Wrench load;
    load.force = Vec3(0.0, 0.0, -weight);
    const StaticsResult s = forward_statics(model.mechanism, length, load);
    if (!s.exists || !s.converged) return e;
    e.r_world = s.pose.r_world;
    e.q_world_platform = Eigen::Quaterniond(s.pose.A_world_platform).normalized();
    if (e.q_world_platform.w() < 0.0) e.q_world_platform.coeffs() = -e.q_world_platform.coeffs();
  }
  e.kind = EstimateKind::quasi_static;
  e.reason = FallbackReason::none;
  return e;
}

}  // namespace tt::estimation
