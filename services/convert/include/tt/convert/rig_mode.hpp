#pragma once
// The rig core's lifecycle (tt::rig, DDS-free) as the messages carry it: its mode in RigState, its requests in
// RigControl. Its fault bits need no conversion: they are RigState.fault_flags' RIG_FAULT_* constants (checked
// at compile time in rig_mode.cpp).

#include "tt/msgs/RigControl.h"
#include "tt/msgs/RigState.h"
#include "tt/rig_safety/rig_safety.hpp"

namespace tt::convert {

[[nodiscard]] tt::RigMode to_msg(rig::RigMode mode);
/// Throws std::invalid_argument for a value outside the IDL enum (a peer built from another IDL).
[[nodiscard]] rig::Request request_from(tt::RigRequest request);

}  // namespace tt::convert
