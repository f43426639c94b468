#pragma once
// An MCAP recording of tt/ topics (tt-record's) -> the identifier's input (tt::calibration::Recording):
// tt/rig/state samples taken while the rig was ENABLED become measurements, tt/ik/command samples commands,
// both in the order of their header stamps. tt/twin/truth is never read.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "tt/calibration/calibration.hpp"
#include "tt/core/actuator.hpp"
#include "tt/mcap/mcap.hpp"

namespace tt::calibrate {

/// What the rig said of itself (tt/rig/description): only what the identifier takes as known, never the
/// parameters it identifies.
struct RecordedRig {
  bool described{false};       ///< a RigDescription was recorded
  ActuatorKind actuator_kind{ActuatorKind::servo};
  bool gravity{false};         ///< gravity_base is not zero
  double gravity_acceleration{9.81};  ///< |gravity_base| [m/s^2]
  std::string backend;         ///< "twin" or "hardware"
};

struct LoadedRecording {
  calibration::Recording recording;
  RecordedRig rig;
  std::size_t states{0};          ///< tt/rig/state samples in the file
  std::size_t states_enabled{0};  ///< of those, taken while ENABLED and without a clamped command
  std::size_t commands{0};
  std::vector<std::string> problems;  ///< damage the MCAP reader found, undecodable samples
};

/// The CDR bytes of one recorded message (with their encapsulation header) -> a sample of a generated type;
/// false when they do not decode.
template <class PubSubType>
bool decode(const mcap::Bytes& bytes, typename PubSubType::type& out) {
  mcap::Bytes cdr = bytes;
  eprosima::fastrtps::rtps::SerializedPayload_t payload;
  payload.data = cdr.data();
  payload.length = static_cast<std::uint32_t>(cdr.size());
  payload.max_size = payload.length;
  bool ok = false;
  try {
    ok = PubSubType{}.deserialize(&payload, &out);
  } catch (const std::exception&) {
    ok = false;  // Fast CDR throws on a buffer that ends early
  }
  payload.data = nullptr;  // not the payload's to free
  return ok;
}

/// Throws std::runtime_error with a message for people when the file cannot be read, is not MCAP, or holds
/// no tt/rig/state or no tt/ik/command channel.
[[nodiscard]] LoadedRecording read_recording(const std::filesystem::path& path);

}  // namespace tt::calibrate
