#pragma once
// tt::RigDescription <-> the twin's whole model (tt::dynamics::Model). Its own target (tt::convert_dynamics) so
// that only the processes that integrate a plant link the dynamics and SUNDIALS.

#include <string>

#include "tt/convert/rig_description.hpp"
#include "tt/dynamics/model.hpp"
#include "tt/dynamics/simulator.hpp"
#include "tt/msgs/TwinTruth.h"

namespace tt::convert {

/// What a twin of `model` publishes about itself (describe_rig of its mechanism, actuators and load).
[[nodiscard]] tt::RigDescription describe_rig(const dynamics::Model& model, Backend backend,
                                              const std::string& version, double command_timeout);

/// The twin model a description states (mechanism, payload, gravity, actuator model and parameters).
/// Throws std::invalid_argument naming a bad field.
[[nodiscard]] dynamics::Model dynamics_model_from(const tt::RigDescription& description);

/// The TwinTruth of one true state of a plant of `model` (the twin's, or the rig emulator's), stamped `stamp_ns`.
[[nodiscard]] tt::TwinTruth twin_truth_from(const dynamics::Model& model, const dynamics::Sample& sample,
                                            std::int64_t stamp_ns);

}  // namespace tt::convert
