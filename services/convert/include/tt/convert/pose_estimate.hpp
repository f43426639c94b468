#pragma once
// tt::estimation's estimate <-> RigState's pose fields: what tt-twin and tt-bridge both publish, written once,
// and read back by a shadow twin.
// (The estimator's model of a twin: tt::twin_rig::estimator_model.)

#include "tt/estimation/pose_estimator.hpp"
#include "tt/msgs/RigState.h"

namespace tt::convert {

/// Sets pose_valid, pose_estimate_kind, position/orientation/velocity/angular velocity estimates.
/// kind none: pose_valid false, position NaN, identity orientation, zero velocities.
void write_pose_estimate(const estimation::Estimate& estimate, tt::RigState& state);
/// The estimate a RigState carries: kind none when pose_valid is false, the kind is unknown, or a field is not
/// finite (a NaN must not pass for a pose). position_std and innovation_nis are not on the wire (0).
[[nodiscard]] estimation::Estimate read_pose_estimate(const tt::RigState& state);

}  // namespace tt::convert
