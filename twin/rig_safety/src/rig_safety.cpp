#include "tt/rig_safety/rig_safety.hpp"

#include <algorithm>

namespace tt::rig {

std::string RigLifecycle::request(Request r) {
  switch (r) {
    case Request::enable:
      if (mode_ == RigMode::fault || mode_ == RigMode::estop) return "enable refused: the rig is in fault; reset first";
      mode_ = RigMode::enabled;
      return {};
    case Request::disable:
      if (mode_ == RigMode::enabled) mode_ = RigMode::disabled;
      return {};
    case Request::estop:
      mode_ = RigMode::estop;
      faults_ |= fault::estop;
      fault_text_ = fault_text_.empty() ? "e-stop" : fault_text_ + "; e-stop";
      return {};
    case Request::reset:
      mode_ = RigMode::disabled;
      faults_ = 0;
      fault_text_.clear();
      return {};
  }
  return "unknown request";
}

void RigLifecycle::raise(std::uint32_t bits, const std::string& reason) {
  if ((faults_ & bits) == bits && mode_ == RigMode::fault) return;
  faults_ |= bits;
  fault_text_ = fault_text_.empty() ? reason : fault_text_ + "; " + reason;
  if (mode_ != RigMode::estop) mode_ = RigMode::fault;
}

SafeCommand make_safe(const ActuatorLimits& limits, const Vec3& length, const Vec3& rate) {
  SafeCommand out;
  out.finite = length.allFinite() && rate.allFinite();
  if (!out.finite) return out;
  for (int i = 0; i < 3; ++i) {
    out.length[i] = std::clamp(length[i], limits.length_min, limits.length_max);
    out.rate[i] = std::clamp(rate[i], -limits.speed_max, limits.speed_max);
    // A length held at a stroke end must not keep a rate that drives it further.
    if ((out.length[i] == limits.length_max && out.rate[i] > 0) || (out.length[i] == limits.length_min && out.rate[i] < 0))
      out.rate[i] = 0.0;
  }
  out.clamped = out.length != length || out.rate != rate;
  return out;
}

}  // namespace tt::rig
