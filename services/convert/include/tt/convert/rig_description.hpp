#pragma once
// Translation between tt::RigDescription (what the rig says it is) and the core's constant descriptions: the
// mechanism, the actuators and the load. Kept apart from transport, as Drake keeps its message receivers: pure
// functions, tested without a network. The twin's and the feed-forward's whole models are built from these in
// dynamics_model.hpp and feedforward_model.hpp.

#include <string>

#include "tt/core/actuator.hpp"
#include "tt/core/mechanism.hpp"
#include "tt/msgs/RigDescription.h"

namespace tt::convert {

enum class Backend { twin, hardware };

/// What a description says the platform carries besides its own mass.
struct RigLoad {
  double payload_mass{0.0};           ///< point mass fixed at the centroid [kg]
  bool gravity{false};                ///< gravity along -z of the base frame
  double gravity_acceleration{9.81};  ///< [m/s^2], when gravity
};

/// What the rig publishes about itself: geometry, limits, inertia, gravity, actuator model and parameters (the
/// hydraulic valve as its coefficient K_v).
[[nodiscard]] tt::RigDescription describe_rig(const Mechanism& mechanism, const ActuatorParams& actuator,
                                              const RigLoad& load, Backend backend, const std::string& version,
                                              double command_timeout);

/// The mechanism a description states. Throws std::invalid_argument (via tt::validate) naming a bad field.
[[nodiscard]] Mechanism mechanism_from(const tt::RigDescription& description);

/// The actuators a description states: the model, servo (k_a, c_a), and for a hydraulic rig the cylinder,
/// valve and controller parameters (the no-load speed recovered from the valve gain; the Coulomb speed, the
/// orifice smoothing and the end stops, not on the wire, at their defaults). Throws std::invalid_argument
/// naming a bad field or an unknown model.
[[nodiscard]] ActuatorParams actuator_from(const tt::RigDescription& description);

/// Payload and gravity (gravity on when gravity_base has a z component; its magnitude then is -z).
[[nodiscard]] RigLoad load_from(const tt::RigDescription& description);

}  // namespace tt::convert
