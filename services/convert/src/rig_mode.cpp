#include "tt/convert/rig_mode.hpp"

#include <stdexcept>
#include <string>

namespace tt::convert {

// The rig core's fault bits are idl/RigState.idl's RIG_FAULT_* constants: this translation unit does not
// compile when the two disagree.
static_assert(rig::fault::command_timeout == tt::RIG_FAULT_COMMAND_TIMEOUT);
static_assert(rig::fault::estop == tt::RIG_FAULT_ESTOP);
static_assert(rig::fault::stroke_limit == tt::RIG_FAULT_STROKE_LIMIT);
static_assert(rig::fault::force_limit == tt::RIG_FAULT_FORCE_LIMIT);
static_assert(rig::fault::cable_slack == tt::RIG_FAULT_CABLE_SLACK);
static_assert(rig::fault::communication == tt::RIG_FAULT_COMMUNICATION);
static_assert(rig::fault::controller == tt::RIG_FAULT_CONTROLLER);
static_assert(rig::fault::internal == tt::RIG_FAULT_INTERNAL);

tt::RigMode to_msg(rig::RigMode mode) {
  switch (mode) {
    case rig::RigMode::disabled: return tt::RIG_MODE_DISABLED;
    case rig::RigMode::enabled: return tt::RIG_MODE_ENABLED;
    case rig::RigMode::fault: return tt::RIG_MODE_FAULT;
    case rig::RigMode::estop: return tt::RIG_MODE_ESTOP;
  }
  return tt::RIG_MODE_FAULT;
}

rig::Request request_from(tt::RigRequest request) {
  switch (request) {
    case tt::RIG_REQUEST_ENABLE: return rig::Request::enable;
    case tt::RIG_REQUEST_DISABLE: return rig::Request::disable;
    case tt::RIG_REQUEST_ESTOP: return rig::Request::estop;
    case tt::RIG_REQUEST_RESET: return rig::Request::reset;
  }
  throw std::invalid_argument("unknown rig request " + std::to_string(static_cast<int>(request)));
}

}  // namespace tt::convert
