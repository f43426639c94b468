#pragma once
// tt-planner's DDS adapter: Goal and RigState in, the goal runner of the planning core, GoalStatus and
// Setpoint out. Nothing here plans: tt::planning does.

#include <cstdint>
#include <optional>

#include "tt/core/mechanism.hpp"
#include "tt/dds/node.hpp"
#include "tt/msgs/GoalPubSubTypes.h"
#include "tt/msgs/GoalStatusPubSubTypes.h"
#include "tt/msgs/RigDescriptionPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/SetpointPubSubTypes.h"
#include "tt/planning/goal_runner.hpp"

namespace tt::planner {

struct PlannerOptions {
  planning::RunnerOptions runner{};
  double rig_timeout{0.5};        ///< no RigState for this long (steady clock) aborts a goal [s]
  double progress_period{0.1};    ///< GoalStatus progress updates [s]
  double resend_period{0.1};      ///< sim time: a setpoint whose state has not come back is sent again [s]
  double stall_timeout{5.0};      ///< sim time: no state for the outstanding setpoint this long aborts [s]
};

class PlannerNode {
 public:
  PlannerNode(dds::Node& node, PlannerOptions options);

 private:
  void on_goals();
  void on_descriptions();
  void on_states();
  void on_tick();        ///< wall time: one setpoint per control period
  void on_watchdog();    ///< both time bases: rig silence, progress
  void publish(const planning::GoalUpdate& update);
  void publish_setpoint(std::int64_t stamp_ns);
  [[nodiscard]] std::optional<std::string> why_not_ready() const;
  [[nodiscard]] std::int64_t now_ns() const;

  dds::Node& node_;
  PlannerOptions options_;
  dds::Reader<tt::GoalPubSubType> goals_;
  dds::Reader<tt::RigDescriptionPubSubType> descriptions_;
  dds::Reader<tt::RigStatePubSubType> states_;
  dds::Writer<tt::GoalStatusPubSubType> statuses_;
  dds::Writer<tt::SetpointPubSubType> setpoints_;
  planning::GoalRunner runner_;

  std::optional<Mechanism> mechanism_;
  std::optional<tt::RigState> last_state_;
  std::int64_t last_state_steady_ns_{0};
  std::int64_t last_setpoint_stamp_ns_{0};   ///< sim time: the next setpoint waits for a state at this stamp
  bool awaiting_rig_{false};                 ///< sim time: a setpoint is out and its state not back yet
  std::optional<tt::Setpoint> outstanding_;  ///< sim time: that setpoint, to send again
  std::int64_t outstanding_since_steady_ns_{0};
  std::int64_t outstanding_sent_steady_ns_{0};
  std::int64_t last_progress_steady_ns_{0};
};

}  // namespace tt::planner
