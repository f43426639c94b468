#include "tt/convert/pose_estimate.hpp"

#include <cmath>

#include "tt/convert/vector.hpp"

namespace tt::convert {

namespace {

tt::PoseEstimate to_msg(estimation::EstimateKind kind) {
  switch (kind) {
    case estimation::EstimateKind::none: return tt::POSE_ESTIMATE_NONE;
    case estimation::EstimateKind::quasi_static: return tt::POSE_ESTIMATE_QUASI_STATIC;
    case estimation::EstimateKind::dynamic: return tt::POSE_ESTIMATE_DYNAMIC;
  }
  return tt::POSE_ESTIMATE_NONE;
}

}  // namespace

void write_pose_estimate(const estimation::Estimate& e, tt::RigState& state) {
  const bool valid = e.kind != estimation::EstimateKind::none;
  state.pose_valid(valid);
  state.pose_estimate_kind(to_msg(e.kind));
  state.position_estimate_base(to_array(valid ? e.r_world : Vec3::Constant(NAN)));
  state.orientation_estimate_wxyz(to_wxyz(valid ? e.q_world_platform : Eigen::Quaterniond::Identity()));
  state.velocity_estimate_base(to_array(valid ? e.v_world : Vec3::Zero()));
  state.angular_velocity_estimate_body(to_array(valid ? e.omega_body : Vec3::Zero()));
}

estimation::Estimate read_pose_estimate(const tt::RigState& state) {
  estimation::Estimate e;
  if (!state.pose_valid()) return e;
  estimation::EstimateKind kind = estimation::EstimateKind::none;
  switch (state.pose_estimate_kind()) {
    case tt::POSE_ESTIMATE_QUASI_STATIC: kind = estimation::EstimateKind::quasi_static; break;
    case tt::POSE_ESTIMATE_DYNAMIC: kind = estimation::EstimateKind::dynamic; break;
    default: return e;
  }
  const Eigen::Quaterniond q = from_wxyz(state.orientation_estimate_wxyz());
  const Vec3 r = to_eigen(state.position_estimate_base());
  const Vec3 v = to_eigen(state.velocity_estimate_base());
  const Vec3 omega = to_eigen(state.angular_velocity_estimate_body());
  if (!r.allFinite() || !v.allFinite() || !omega.allFinite() || !q.coeffs().allFinite() || q.norm() < 0.5) return e;
  e.kind = kind;
  e.r_world = r;
  e.q_world_platform = q.normalized();
  e.v_world = v;
  e.omega_body = omega;
  return e;
}

}  // namespace tt::convert
