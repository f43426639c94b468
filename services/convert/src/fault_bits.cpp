// The rig core's fault bits (tt::rig::fault, DDS-free) are RigState.fault_flags' RIG_FAULT_* constants of
// idl/RigState.idl: this translation unit does not compile when the two disagree.

#include "tt/msgs/RigState.h"
#include "tt/rig_safety/rig_safety.hpp"

namespace tt::convert {

static_assert(rig::fault::command_timeout == tt::RIG_FAULT_COMMAND_TIMEOUT);
static_assert(rig::fault::estop == tt::RIG_FAULT_ESTOP);
static_assert(rig::fault::stroke_limit == tt::RIG_FAULT_STROKE_LIMIT);
static_assert(rig::fault::force_limit == tt::RIG_FAULT_FORCE_LIMIT);
static_assert(rig::fault::cable_slack == tt::RIG_FAULT_CABLE_SLACK);
static_assert(rig::fault::communication == tt::RIG_FAULT_COMMUNICATION);
static_assert(rig::fault::controller == tt::RIG_FAULT_CONTROLLER);
static_assert(rig::fault::internal == tt::RIG_FAULT_INTERNAL);

}  // namespace tt::convert
