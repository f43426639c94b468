#pragma once
// tt::estimation's estimate -> RigState's pose fields, and the estimator's model of a twin's rig: what tt-twin
// and tt-bridge both publish, written once.

#include "tt/dynamics/model.hpp"
#include "tt/estimation/pose_estimator.hpp"
#include "tt/msgs/RigState.h"

namespace tt::convert {

/// Sets pose_valid, pose_estimate_kind, position/orientation/velocity/angular velocity estimates.
/// kind none: pose_valid false, position NaN, identity orientation, zero velocities.
void write_pose_estimate(const estimation::Estimate& estimate, tt::RigState& state);

/// The estimator's model of a rig described by `model`: its mechanism, payload and gravity; a hydraulic
/// rig's measured force is the chamber force (friction included, ForceSensing); the default sensor noise
/// unless `noise_length` / `noise_force` (standard deviations, > 0) say otherwise.
[[nodiscard]] estimation::EstimatorModel estimator_model_from(const dynamics::Model& model, double noise_length = 0.0,
                                                              double noise_force = 0.0);

}  // namespace tt::convert
