#pragma once
// What tt-ik does with one setpoint, without DDS: keep the feed-forward's state along a goal, turn the setpoint
// into an actuator command, and refuse it (with the reason) when the command would leave the rig's limits.
//
//   tt::ik::SetpointIk ik{model_from_description, {.mode = IkMode::dynamic}};   // throws on a bad model
//   for each setpoint:
//     SetpointAnswer a = ik.on_setpoint({.goal_id = .., .stamp_ns = .., .centroid = .., .payload_mass = ..});
//     if (a.command) write it;            // present exactly when a.reason == IkReason::ok
//     if (a.report) write an IkStatus;    // every rejection; acceptances on a change, a (re)start, or periodically
//
// Dynamic mode runs step() along consecutive setpoints of a goal, with the time in seconds since the goal's first
// stamp (so that double precision is not spent on the epoch). A stamp that does not advance, a gap longer than
// `max_gap`, a change of payload or a rejected setpoint restart it at equilibrium_state() at that setpoint. A new
// goal id restarts it too unless `continue_across_goals` (the default), none of the above, and its first setpoint
// continues the previous one's motion (position and velocity within 0.1 mm and 0.01 m/s of the extrapolation; a
// goal started at rest after an aborted one does not): then the orientation state carries over, because the
// platform's motion does (a start at rest there would leave the previous goal's orientation oscillation
// uncompensated; setpoint_ik_twin_test measures the difference).
// Quasi-static mode answers each setpoint on its own with quasi_static().
//
// A repeat of the last accepted setpoint (same goal, stamp, payload and centroid: the planner re-sends a setpoint
// whose state has not come back) is answered with the same command and leaves the state alone. Treating it as a
// stamp that did not advance would restart the feed-forward at rest in mid-motion, where the command it gives
// breaks the speed limits.
//
// Checks (all violations are named in reason_text; `reason` is the first in this order):
//   not_finite        NaN or infinity in the setpoint (or its payload), or in the result
//   no_equilibrium    loaded statics has no converged solution at the setpoint's centroid
//   out_of_stroke     a length, or a commanded length, outside [length_min, length_max]; a centroid at or below
//                     the base plane
//   speed_limit       |dl/dt|, |dl_cmd/dt| over speed_max, or |d2l/dt2| over acceleration_max
//   unstable          the static equilibrium at the centroid is not stable (where the rig would rest if the stream
//                     stopped)
//   actuator_pulls    a feed-forward force <= 0 or below force_min
//   force_limit       a feed-forward force over force_max
//   cable_slack       a top-cable tension <= max(0, cable_tension_min) (dynamic: with the platform's inertia as a
//                     d'Alembert load)
//   near_singularity  condition number of dl/dr at the pose over condition_number_max
// Dynamic mode checks lengths, rates, forces, tensions and the condition number at the dynamic pose (the one the
// command is for); quasi-static mode at the static pose (tt::check_workspace). A hydraulic valve that cannot
// deliver the motion (feedforward::Evaluation::saturated) is not a limit of the command: it is accepted and noted.
//
// After construction nothing here throws: on_setpoint() answers internal failures with IkReason::internal.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tt/core/workspace.hpp"
#include "tt/feedforward/feedforward.hpp"

namespace tt::ik {

enum class IkMode {
  dynamic,       ///< step() along the goal (default)
  quasi_static,  ///< quasi_static() per setpoint: closed form unloaded, loaded statics with payload or gravity
};

/// "dynamic" or "quasi-static" (also "quasi_static"); anything else is std::invalid_argument.
[[nodiscard]] IkMode parse_ik_mode(std::string_view text);
[[nodiscard]] const char* to_string(IkMode mode);

/// Why a setpoint got no command (the values of tt::IkReason, without NO_DESCRIPTION, which only the service
/// can tell).
enum class IkReason {
  ok,
  not_finite,
  out_of_stroke,
  speed_limit,
  no_equilibrium,
  unstable,
  actuator_pulls,
  force_limit,
  cable_slack,
  near_singularity,
  internal,
};

[[nodiscard]] const char* to_string(IkReason reason);

struct SetpointIkOptions {
  IkMode mode{IkMode::dynamic};
  /// A longer gap between consecutive stamps restarts the feed-forward at rest [s]. Shorter gaps (setpoints
  /// lost on a loaded host or link) are integrated across, which stays far closer to the unbroken stream than a
  /// restart at rest (setpoint_ik_test). Just over the rig's command timeout (0.2 s): any silence a moving rig
  /// survives is integrated across.
  double max_gap{0.25};
  /// Accepted setpoints are reported at least this far apart in stamp time, besides changes and starts [s].
  double report_period{0.2};
  /// RK4 substep of the orientation integration between setpoints [s].
  double max_step{5e-4};
  /// A new goal that follows the previous one without a gap continues its orientation state (false: restart).
  bool continue_across_goals{true};
};

/// One setpoint, as tt::Setpoint carries it.
struct SetpointInput {
  std::string_view goal_id;
  std::int64_t stamp_ns{0};   ///< the instant the setpoint is for [ns]
  CentroidSample centroid;    ///< base frame [m, m/s, m/s^2]
  double payload_mass{0.0};   ///< carried at the centroid on top of the model's payload [kg]
};

/// What goes into tt::ActuatorCommand.
struct IkCommand {
  Vec3 length_commanded{Vec3::Zero()};       ///< [m]
  Vec3 length_rate_commanded{Vec3::Zero()};  ///< [m/s]
  Vec3 force_feedforward{Vec3::Zero()};      ///< compression + [N]
};

struct SetpointAnswer {
  IkReason reason{IkReason::ok};
  /// Rejected: every violation, e.g. "length[1] = 1.2031 m > length_max 1.2 m". Accepted: empty, or a note
  /// (hydraulic valve saturated, feed-forward restarted).
  std::string reason_text;
  std::optional<IkCommand> command;  ///< present exactly when reason == ok
  bool restarted{false};  ///< this setpoint (re)started the feed-forward at rest (first setpoint, gap, ...)
  bool first_of_goal{false};  ///< its goal id differs from the previous accepted setpoint's
  bool repeated{false};   ///< a repeat of the last accepted setpoint, answered with the same command
  bool report{false};     ///< worth an IkStatus: every rejection; acceptances on a change, a (re)start, a new goal, periodically
  feedforward::Evaluation evaluation;  ///< what the feed-forward computed (for logs and tests); meaningless if not_finite
  [[nodiscard]] bool accepted() const { return reason == IkReason::ok; }
};

class SetpointIk {
 public:
  /// `model`'s payload is the rig's own (RigDescription plus any configured one); each setpoint's payload is added.
  /// Throws std::invalid_argument for an invalid model or options.
  SetpointIk(feedforward::FeedForwardModel model, SetpointIkOptions options = {});

  /// Answers one setpoint; never throws.
  [[nodiscard]] SetpointAnswer on_setpoint(const SetpointInput& setpoint);

  /// Forget the goal in progress: the next setpoint starts at rest.
  void reset();

  [[nodiscard]] const feedforward::FeedForwardModel& model() const { return model_; }
  [[nodiscard]] const SetpointIkOptions& options() const { return options_; }

 private:
  struct Track {  // the goal being followed (dynamic mode)
    std::string goal_id;
    std::int64_t t0_ns{0};      // stamp of its first setpoint: feedforward::PathPoint::time = (stamp - t0) * 1e-9
    std::int64_t last_ns{0};
    double payload_mass{0.0};
    feedforward::PathPoint last_point;
    feedforward::OrientationState state;
    IkCommand last_command;     // what the setpoint at last_ns got (a repeat gets it again)
    feedforward::Evaluation last_evaluation;
  };
  struct Violation {  // one broken limit as the answer names it
    IkReason reason;
    std::string text;
  };
  struct Step {  // what one setpoint does to the feed-forward
    feedforward::Evaluation evaluation;
    Track track;               // the track after it (kept only when the setpoint is accepted)
    bool restarted{false};
    std::string note;          // why it restarted, or that it continues across goals
  };
  [[nodiscard]] bool is_repeat(const SetpointInput& setpoint) const;
  [[nodiscard]] SetpointAnswer answer(const SetpointInput& setpoint);
  /// Why the dynamic feed-forward cannot continue its track with this setpoint; empty when it can.
  [[nodiscard]] std::string restart_reason(const SetpointInput& setpoint, bool first_of_goal) const;
  [[nodiscard]] Step step_quasi_static(const feedforward::FeedForwardModel& model, const SetpointInput& setpoint) const;
  /// Throws std::runtime_error when there is no equilibrium to restart from.
  [[nodiscard]] Step step_dynamic(const feedforward::FeedForwardModel& model, const SetpointInput& setpoint, bool first_of_goal);
  /// The limits where the rig would rest (any mode) and of the command at the pose it is for.
  [[nodiscard]] std::vector<Violation> violations(const feedforward::FeedForwardModel& model, const SetpointInput& setpoint,
                                                  const WorkspaceVerdict& rest, const Step& step) const;
  [[nodiscard]] const feedforward::FeedForwardModel& model_with_payload(double payload_mass);
  void decide_report(const SetpointInput& setpoint, SetpointAnswer& out);

  feedforward::FeedForwardModel model_;
  SetpointIkOptions options_;
  feedforward::FeedForwardModel loaded_model_;  // model_ with the payload of the current setpoint
  std::optional<Track> track_;
  bool after_rejection_{false};  // the last setpoint was refused (why the next one starts at rest)
  // Reporting of acceptances: the verdict of the last setpoint and the stamp of the last report.
  std::optional<std::string> last_verdict_;
  std::int64_t last_report_ns_{0};
};

}  // namespace tt::ik
