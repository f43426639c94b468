#pragma once
// tt-ik's DDS adapter: RigDescription and Setpoint in, ActuatorCommand and IkStatus out. Nothing here computes a
// command: tt::SetpointIk does (state along a goal, limit checks, which verdicts to report).

#include <cstdint>
#include <optional>
#include <string>

#include "tt/dds/node.hpp"
#include "tt/ik/setpoint_ik.hpp"
#include "tt/msgs/ActuatorCommandPubSubTypes.h"
#include "tt/msgs/IkStatusPubSubTypes.h"
#include "tt/msgs/RigDescriptionPubSubTypes.h"
#include "tt/msgs/SetpointPubSubTypes.h"

namespace tt::ik {

struct IkOptions {
  SetpointIkOptions core{};
  double payload_mass{0.0};  ///< carried in addition to the description's payload and each setpoint's [kg]
};

/// Logs at most one line per `period` of a repeated condition, and how many it left out.
class LogLimiter {
 public:
  explicit LogLimiter(std::int64_t period_ns = 1'000'000'000) : period_ns_(period_ns) {}
  /// True when a line may be logged now; `suppressed` is how many were held back since the last one.
  bool allow(std::int64_t steady_ns, std::uint64_t& suppressed);

 private:
  std::int64_t period_ns_;
  std::int64_t last_ns_{0};
  bool logged_once_{false};
  std::uint64_t held_{0};
};

class IkNode {
 public:
  IkNode(dds::Node& node, IkOptions options);

 private:
  void on_descriptions();
  void on_setpoints();
  void answer(const tt::Setpoint& setpoint);
  void publish_status(const tt::Setpoint& setpoint, bool accepted, tt::IkReason reason, const std::string& text);

  dds::Node& node_;
  IkOptions options_;
  dds::Reader<tt::RigDescriptionPubSubType> descriptions_;
  dds::Reader<tt::SetpointPubSubType> setpoints_;
  dds::Writer<tt::ActuatorCommandPubSubType> commands_;
  dds::Writer<tt::IkStatusPubSubType> statuses_;

  std::optional<tt::RigDescription> description_;  ///< the last one applied (header cleared)
  std::optional<SetpointIk> ik_;       ///< empty until a valid description arrives
  std::string no_description_text_{"no RigDescription received yet (is the rig running?)"};
  /// What tt/health says while STARTING (no valid description); tt-planner quotes it when it refuses a goal.
  static constexpr const char* kWaitingText = "waiting for the rig description";
  LogLimiter rejection_log_;
  LogLimiter no_description_log_;
  std::uint64_t accepted_{0};
  std::uint64_t rejected_{0};
};

}  // namespace tt::ik
