#pragma once
// Translation between tt::RigDescription (what the rig says it is) and the core's constant descriptions.
// Kept apart from transport, as Drake keeps its message receivers: pure functions, tested without a network.

#include <string>

#include "tt/dynamics/model.hpp"
#include "tt/feedforward/feedforward.hpp"
#include "tt/msgs/RigDescription.h"

namespace tt::convert {

enum class Backend { twin, hardware };

/// What the rig publishes about itself: geometry, limits, inertia, gravity, actuator model and parameters.
[[nodiscard]] tt::RigDescription describe_rig(const dynamics::Model& model, Backend backend,
                                              const std::string& version, double command_timeout);

/// The mechanism a description states. Throws std::invalid_argument (via tt::validate) naming a bad field.
[[nodiscard]] Mechanism mechanism_from(const tt::RigDescription& description);

/// The twin model a description states (mechanism, payload, gravity, actuator model and parameters).
[[nodiscard]] dynamics::Model dynamics_model_from(const tt::RigDescription& description);

/// What tt-ik compensates for the rig it is told about: servo (k_a, c_a), rigid, or hydraulic with the cylinder,
/// valve and controller parameters of the description (the no-load speed recovered from the valve gain; the
/// Coulomb speed and the orifice smoothing, not on the wire, at the twin's defaults). Platform and description
/// payload plus `payload_mass`, gravity from gravity_base. Throws std::invalid_argument naming a bad field.
[[nodiscard]] feedforward::FeedForwardModel feedforward_model_from(const tt::RigDescription& description,
                                                                   double payload_mass);

}  // namespace tt::convert
