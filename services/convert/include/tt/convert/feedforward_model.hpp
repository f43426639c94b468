#pragma once
// tt::RigDescription -> what tt-ik compensates (tt::feedforward::FeedForwardModel). Its own target
// (tt::convert_feedforward): the feed-forward is pure, no SUNDIALS.

#include "tt/feedforward/feedforward.hpp"
#include "tt/msgs/RigDescription.h"

namespace tt::convert {

/// The mechanism and actuators of the description (actuator_from), platform and description payload plus
/// `payload_mass`, gravity from gravity_base; the feed-forward's own settings at their defaults. Throws
/// std::invalid_argument naming a bad field.
[[nodiscard]] feedforward::FeedForwardModel feedforward_model_from(const tt::RigDescription& description,
                                                                   double payload_mass);

}  // namespace tt::convert
