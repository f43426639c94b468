#pragma once
// The planner's goal handling without any transport, so it can be tested as a plain object: goals are
// accepted or rejected, executed as setpoints at the control rate, and end succeeded, aborted or cancelled,
// like a ROS 2 action. The DDS adapter (tt-planner) feeds it goals, rig states and ticks, and publishes what
// it returns.
//
// Policy for a goal that arrives while another executes: it is REJECTED ("busy"), the running goal is not
// disturbed. A client that wants to preempt cancels first and sends the new goal once the status says
// CANCELLED. A cancelled goal does not stop dead: it brakes smoothly to rest (plan_stop) and reports CANCELLED
// when the centroid is at rest.

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "tt/planning/goal_paths.hpp"
#include "tt/planning/path_check.hpp"

namespace tt::planning {

enum class GoalKind { periodic, move_to, waypoints, hold };

struct GoalRequest {
  std::string id;
  GoalKind kind{GoalKind::hold};
  PeriodicGoal periodic{};           ///< kind periodic
  Vec3 target{Vec3::Zero()};         ///< kind move_to
  double duration{0.0};              ///< move_to: 0 = fastest within limits; hold: 0 = until cancelled [s]
  std::vector<Waypoint> waypoints{}; ///< kind waypoints
  double payload_mass{0.0};          ///< carried at the centroid during the goal [kg]
};

enum class GoalState { accepted, rejected, executing, succeeded, aborted, cancelled };
[[nodiscard]] const char* to_string(GoalState state);

/// Why a goal was rejected or ended as it did (tt::GoalReason on the wire): what clients decide on.
enum class GoalReason {
  none,
  no_rig,            ///< no rig description or state yet
  rig_disabled,      ///< the rig is DISABLED
  no_ik,             ///< no IK service reports RUNNING
  rig_not_ready,     ///< the rig is in FAULT or ESTOP, silent, or without a pose estimate
  busy,              ///< another goal executes
  invalid_goal,      ///< malformed parameters
  out_of_workspace,  ///< the path breaks a limit (first_failing_time, PathCheck::violations)
  rig_fault,         ///< the rig left ENABLED while the goal ran
  rig_silent,        ///< no rig state within the deadline
  loop_stalled,      ///< sim time: no rig state for an outstanding setpoint
  ik_lost,           ///< no IK service alive any more
  tracking_error,    ///< estimated centroid beyond the tracking bound
  cancelled,         ///< a client cancelled it
  internal,
  rig_moving,        ///< the platform is not at rest yet (rest.hpp)
};
[[nodiscard]] const char* to_string(GoalReason reason);

/// What the adapter publishes as GoalStatus.
struct GoalUpdate {
  std::string id;
  GoalState state{GoalState::accepted};
  GoalReason reason_code{GoalReason::none};
  std::string reason;               ///< for people
  double progress{0.0};             ///< 0..1
  double duration{0.0};             ///< planned duration [s]
  double first_failing_time{-1.0};  ///< rejected: path time of the first failing sample [s]
  std::int64_t start_stamp_ns{0};
};

/// What the adapter publishes as Setpoint.
struct SetpointOut {
  std::int64_t stamp_ns{0};
  std::string goal_id;
  CentroidSample centroid{};
  double payload_mass{0.0};
  bool scored{false};  ///< on the goal proper, not a lead-in, ramp or stop: tracking error counts here
};

struct RunnerOptions {
  MotionLimits limits{};
  double tracking_bound{0.05};        ///< |estimated - commanded centroid| that aborts a goal [m]
  std::int64_t control_period_ns{2'000'000};
  double check_period{0.002};         ///< path sampling of the pre-acceptance check [s]
};

class GoalRunner {
 public:
  explicit GoalRunner(RunnerOptions options = {});

  /// A new goal, planned from the centroid at rest at r_now. The answer is REJECTED (with the reason and the
  /// first failing time) or EXECUTING; its first setpoint is for start_stamp_ns = now_ns + one period.
  [[nodiscard]] GoalUpdate submit(const Mechanism& mechanism, const GoalRequest& goal, const Vec3& r_now,
                                  std::int64_t now_ns);
  /// Refuses a goal without planning it (no rig yet, rig disabled, ...).
  [[nodiscard]] GoalUpdate reject(const GoalRequest& goal, GoalReason code, const std::string& reason) const;

  /// Starts a smooth stop of the running goal; nullopt when `id` is not the running goal.
  [[nodiscard]] std::optional<GoalUpdate> cancel(const std::string& id, std::int64_t now_ns);
  /// Ends the running goal at once (rig fault, rig silent): no more setpoints. nullopt when idle.
  [[nodiscard]] std::optional<GoalUpdate> abort(GoalReason code, const std::string& reason);

  /// The setpoint for stamp t_ns, or nullopt when no goal runs. After the last setpoint of a goal, finished()
  /// returns its final update once.
  [[nodiscard]] std::optional<SetpointOut> setpoint_at(std::int64_t t_ns);
  [[nodiscard]] std::optional<GoalUpdate> take_finished();
  /// Progress of the running goal (EXECUTING), for periodic status updates.
  [[nodiscard]] std::optional<GoalUpdate> progress() const;

  /// A measured centroid at stamp t_ns: aborts the goal when it is farther than the bound from the setpoint
  /// written for that stamp. Returns the abort update if it did.
  [[nodiscard]] std::optional<GoalUpdate> observe(std::int64_t t_ns, const Vec3& r_measured);

  /// Where the last goal left the centroid at rest, while nothing has disturbed the rig since (forget_rest()).
  /// A goal that follows another starts there: the rig's pose estimate (forward kinematics of the measured
  /// lengths, with the equilibrium orientation) is off by the platform's residual sway, which would make the
  /// next lead-in start with a jump.
  [[nodiscard]] std::optional<Vec3> rest_position() const;
  /// The rig was disabled, faulted or otherwise left where the planner put it.
  void forget_rest() noexcept { rest_valid_ = false; }

  [[nodiscard]] bool busy() const noexcept { return running_.has_value(); }
  [[nodiscard]] const std::string& running_id() const;
  [[nodiscard]] const RunnerOptions& options() const noexcept { return options_; }

 private:
  struct Running {
    GoalRequest goal;
    Path path;
    std::int64_t start_ns{0};
    bool forever{false};                   ///< hold until cancelled
    bool stopping{false};                  ///< cancelled, braking
    Path stop_path{};
    std::int64_t stop_start_ns{0};
  };
  [[nodiscard]] GoalUpdate update(GoalState state, std::string reason = {}) const;

  RunnerOptions options_;
  std::optional<Running> running_;
  std::optional<GoalUpdate> finished_;
  std::optional<SetpointOut> last_setpoint_;
  bool rest_valid_{false};
  std::deque<std::pair<std::int64_t, Vec3>> recent_;  ///< (stamp, commanded centroid), for observe()
};

/// The path of a goal from r_start at rest (no check).
[[nodiscard]] Path plan_goal(const GoalRequest& goal, const Vec3& r_start, const MotionLimits& limits);

}  // namespace tt::planning
