#pragma once
// tt-planner's DDS adapter: Goal, RigState and tt-ik's Health in, the goal runner of the planning core, GoalStatus and
// Setpoint out. Nothing here plans: tt::planning does.

#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include <fastdds/dds/common/InstanceHandle.hpp>

#include "tt/core/mechanism.hpp"
#include "tt/dds/node.hpp"
#include "tt/msgs/GoalPubSubTypes.h"
#include "tt/msgs/GoalStatusPubSubTypes.h"
#include "tt/msgs/HealthPubSubTypes.h"
#include "tt/msgs/RigDescriptionPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/SetpointPubSubTypes.h"
#include "tt/planning/goal_runner.hpp"
#include "tt/core/rest.hpp"

namespace tt::planner {

struct PlannerOptions {
  planning::RunnerOptions runner{};
  double rig_timeout{0.5};        ///< no RigState for this long (steady clock) aborts a goal [s]
  RestThresholds rest{};  ///< a goal is accepted only from rest
  double progress_period{0.1};    ///< GoalStatus progress updates [s]
  double resend_period{0.1};      ///< sim time: a setpoint whose state has not come back is sent again [s]
  double stall_timeout{5.0};      ///< sim time: no state for the outstanding setpoint this long aborts [s]
  /// Accept a goal only while an IK service (Health.process_name == ik_process_name) is alive and RUNNING on
  /// tt/health, and abort a goal when none is any more. Off only for a loop without tt-ik.
  bool require_ik{true};
  std::string ik_process_name{"tt-ik"};
  /// A goal is accepted only when the IK service's last Health is younger than this (steady clock; tt-ik writes
  /// one every 0.25 s) [s]. A running goal is aborted when no IK instance is alive any more: its last Health said
  /// it stops, its liveliness was lost (about 3 s after a kill), or all are silent for three times this.
  double ik_health_timeout{2.0};
};

/// What tt/health last said of one IK service's Health writer (one per process instance).
struct IkPeer {
  tt::ProcessMode mode{tt::PROCESS_MODE_STARTING};
  std::string last_error;
  bool stopped{false};           ///< its last sample said alive = false
  bool liveliness_lost{false};   ///< DDS liveliness: the writer (its process) is gone or frozen
  std::int64_t first_seen_steady_ns{0};
  std::int64_t last_seen_steady_ns{0};
};

/// How the IK service stands, when it is not ready.
enum class IkReadiness { never_heard, stopped, gone, silent, starting, degraded, stopping, failed, not_running };

struct IkNotReady {
  IkReadiness state{IkReadiness::never_heard};
  std::string text;  ///< for people: "tt-ik is starting (waiting for the rig description)"
};

/// Why the loop refuses a goal for now.
struct NotReady {
  planning::GoalReason code{planning::GoalReason::rig_not_ready};
  std::string text;
};

/// Why the IK service in `peers` is not ready, or nullopt when it is. There is one IK service in a loop (the only
/// writer of tt/ik/command): of the instances not known to be gone, the newest (first seen last: a restart)
/// decides, and it is ready when RUNNING and heard from within `timeout_s` before `steady_now_ns`.
[[nodiscard]] std::optional<IkNotReady> why_ik_not_ready(
    const std::map<eprosima::fastdds::dds::InstanceHandle_t, IkPeer>& peers, const std::string& ik_process_name,
    std::int64_t steady_now_ns, double timeout_s);

/// Why a running goal has lost its IK service (no instance in `peers` alive and heard from within `timeout_s`),
/// or nullopt while one is. A live instance's mode is not judged here: one restarted mid-goal is STARTING for
/// the moment it takes to get the rig description (sim time waits for it), and one that refuses a new
/// description rejects each setpoint, which the rig answers with its command timeout.
[[nodiscard]] std::optional<IkNotReady> why_ik_lost(
    const std::map<eprosima::fastdds::dds::InstanceHandle_t, IkPeer>& peers, const std::string& ik_process_name,
    std::int64_t steady_now_ns, double timeout_s);

class PlannerNode {
 public:
  PlannerNode(dds::Node& node, PlannerOptions options);

 private:
  void on_goals();
  void on_descriptions();
  void on_health();
  void on_health_liveliness();
  void on_states();
  void on_tick();        ///< wall time: one setpoint per control period
  void on_watchdog();    ///< both time bases: rig silence, progress
  void publish(const planning::GoalUpdate& update);
  void publish_setpoint(std::int64_t stamp_ns);
  [[nodiscard]] std::optional<NotReady> why_not_ready() const;
  /// Re-evaluates the IK service's readiness, logs a change, and aborts a running goal when it is lost.
  void check_ik();
  [[nodiscard]] std::int64_t now_ns() const;

  dds::Node& node_;
  PlannerOptions options_;
  dds::Reader<tt::GoalPubSubType> goals_;
  dds::Reader<tt::RigDescriptionPubSubType> descriptions_;
  dds::Reader<tt::RigStatePubSubType> states_;
  dds::Reader<tt::HealthPubSubType> health_;
  dds::Writer<tt::GoalStatusPubSubType> statuses_;
  dds::Writer<tt::SetpointPubSubType> setpoints_;
  planning::GoalRunner runner_;

  std::optional<Mechanism> mechanism_;
  std::map<eprosima::fastdds::dds::InstanceHandle_t, IkPeer> ik_peers_;  ///< by Health writer
  std::optional<IkNotReady> ik_not_ready_{IkNotReady{IkReadiness::never_heard, "not yet checked"}};  ///< to log changes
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
