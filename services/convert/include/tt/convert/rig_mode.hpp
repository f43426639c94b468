#pragma once
// The rig core's lifecycle mode (tt::rig::RigMode, DDS-free) as RigState carries it. Its fault bits need no
// conversion: they are RigState.fault_flags' RIG_FAULT_* constants (checked at compile time in rig_mode.cpp).

#include "tt/msgs/RigState.h"
#include "tt/rig_safety/rig_safety.hpp"

namespace tt::convert {

[[nodiscard]] tt::RigMode to_msg(rig::RigMode mode);

}  // namespace tt::convert
