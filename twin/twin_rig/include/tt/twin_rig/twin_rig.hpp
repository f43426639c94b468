#pragma once
// The twin as a rig, without transport (DESIGN.md §1, §4): commands and lifecycle requests in; what the rig's
// own sensors report, and what only a twin knows, out. tt-twin (twin/app/twin_node.cpp) is its DDS adapter;
// unit tests drive it directly. Shaped like the bridge's BridgeCore and with the same rules
// (tt::rig::RigLifecycle, make_safe, command_timed_out, CommandFollower), so the two swap by configuration.
//
// Time. In sim time (lockstep) a command's stamp is the rig's next instant: the twin integrates up to it with
// the command it held, then applies the new one from its stamp on, so a run replays exactly what an offline
// run of the same commands computes. In wall time the twin integrates to the present of the steady clock on
// every tick, steering along the target the command stream defines (CommandFollower, as tt-bridge writes it to
// the servo controller). Every call takes the steady-clock instant it happens at: nothing here reads a clock.
//
// Safety. Commands are clamped to the stroke and the speed limit; a moving command's ramp ends at the stroke
// end (integration stops at the crossing and holds that actuator there); commands that stop for longer than the
// command timeout while the last one moved raise a fault and hold; slack cables, a stroke overrun and a failed
// integration raise faults; only a reset leaves FAULT, into DISABLED.
//
// The plant's state is a plain value (dynamics::State): it can be read, and the twin reset to a given
// (measured) one, going on from there as a fresh simulator started from that state would.

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "tt/core/mechanism.hpp"
#include "tt/dynamics/simulator.hpp"
#include "tt/estimation/pose_estimator.hpp"
#include "tt/rig_safety/command_follower.hpp"
#include "tt/rig_safety/rig_safety.hpp"

namespace tt::twin_rig {

enum class TimeBase { wall, sim };

struct Config {
  dynamics::Model model{};
  Vec3 start{0.0, 0.0, 0.5};  ///< starts at rest in equilibrium with its centroid here, base frame [m]
  TimeBase time_base{TimeBase::wall};
  /// Commands stopping for longer than this while the last one moved: hold and fault (steady clock) [s].
  double command_timeout{0.2};
  /// Sim time: a command stamped further ahead of the twin is refused (integrating to it would tie the process
  /// up: a wall-time stamp, a corrupt one) [s].
  double max_lockstep_jump{10.0};
  double noise_length{0.0};  ///< standard deviation of the measured lengths [m]
  double noise_force{0.0};   ///< standard deviation of the measured forces [N]
  std::uint64_t seed{1};     ///< of the sensor noise
  bool enabled{false};       ///< start ENABLED instead of DISABLED
};

/// Throws std::invalid_argument naming the bad field.
void validate(const Config& config);

/// The estimator's model of a rig of `model`: its mechanism, payload and gravity; a hydraulic rig's measured
/// force is the chamber force (cylinder friction included, ForceSensing); the estimator's default sensor noise
/// unless `noise_length` / `noise_force` (standard deviations, > 0) say otherwise.
[[nodiscard]] estimation::EstimatorModel estimator_model(const dynamics::Model& model, double noise_length = 0.0,
                                                         double noise_force = 0.0);

/// One ActuatorCommand as the rig receives it.
struct Command {
  std::uint64_t seq{0};
  std::int64_t stamp_ns{0};   ///< the instant it is for, in the run's clock [ns]
  Vec3 length{Vec3::Zero()};  ///< l_cmd [m]
  Vec3 rate{Vec3::Zero()};    ///< dl_cmd/dt [m/s]
};

/// What the rig's own sensors report, and the pose estimated from them (RigState).
struct Report {
  double t{0.0};                    ///< integration time of the measurement [s] (TwinRig::stamp_ns_of)
  estimation::Measurement measured; ///< lengths and forces with the sensor noise; hydraulic: the chamber forces
                                    ///< p_A A_A - p_B A_B a pressure-based load cell reports, without friction
  Vec3 pressure_a{Vec3::Zero()};    ///< hydraulic only [Pa]
  Vec3 pressure_b{Vec3::Zero()};    ///< hydraulic only [Pa]
  estimation::Estimate estimate;    ///< tt::estimation on the measurement, as tt-bridge estimates
  rig::RigMode mode{rig::RigMode::disabled};
  std::uint32_t faults{0};          ///< rig::fault bits
  std::string fault_text;
  std::uint64_t last_command_seq{0};
  bool clamped{false};              ///< the latest command was outside the stroke or speed limits
};

/// A line for the process's log.
struct Note {
  enum class Level { info, warn, error };
  Level level{Level::info};
  std::string text;
};

/// What a call did that the process acts on besides the state.
struct Outcome {
  std::optional<std::string> fault;    ///< the reason, when this call moved the rig into FAULT
  std::optional<std::string> refused;  ///< a lifecycle request that was not applied, and why
  bool publish{false};                 ///< readers should see the state now
  /// Sim time: the rig has just left ENABLED. The process publishes the state (the fault or the request's
  /// answer first), then calls settle_held_plant() and publishes again.
  bool settle{false};
  std::vector<Note> notes;
};

/// What settle_held_plant() did.
struct Settling {
  double duration{0.0};        ///< rig time until the plant was at rest [s]
  double speed{0.0};           ///< the centroid speed left [m/s]
  double angular_speed{0.0};   ///< [rad/s]
  bool estimator_converged{false};
  double estimator_time{0.0};  ///< rig time the estimator ran on after the rest [s]
  /// The reason, when the settling moved the rig into FAULT (a slack cable, a failed integration): a disabled
  /// rig's plant can still fault while it swings out.
  std::optional<std::string> fault;
};

class TwinRig {
 public:
  /// The twin at rest in equilibrium at config.start, holding; `steady_start_ns` is the steady-clock instant of
  /// integration time 0 (wall time). Throws std::invalid_argument for an invalid configuration,
  /// std::runtime_error when there is no equilibrium at the start.
  TwinRig(Config config, std::int64_t steady_start_ns);

  /// Once, before the first report. Sim time: runs the estimator over the equilibrium the plant starts in, so
  /// that the first state carries the dynamic estimate (see settle_held_plant()).
  [[nodiscard]] Outcome start();
  /// A command received at steady time `steady_ns`, `late_ns` after its stamp (wall time; 0 when the clocks
  /// are not comparable). Sim time: integrates to its stamp, applies it, publish. Refused unless ENABLED.
  [[nodiscard]] Outcome on_command(const Command& command, std::int64_t steady_ns, std::int64_t late_ns);
  [[nodiscard]] Outcome on_request(rig::Request request);
  /// Wall time: steer along the command stream's target and integrate to the present `steady_ns`.
  [[nodiscard]] Outcome tick(std::int64_t steady_ns);
  /// The command-timeout watchdog at steady time `steady_ns` (every ~10 ms).
  [[nodiscard]] Outcome watchdog(std::int64_t steady_ns);
  /// Sim time, after an Outcome with settle: only commands drive the twin's clock, and none come once the rig
  /// has left ENABLED, so a plant the hold caught mid-motion would stand still mid-swing until the next
  /// command. A physical rig settles while the operator reacts, over tens of seconds on these lightly damped
  /// springs; the twin integrates that settling at once (its clock jumps ahead by it), to well inside the
  /// planner's rest (tt/core/rest.hpp), then runs its estimator on, which the jump restarted, until it reports
  /// the dynamic estimate again: a quasi-static one carries no velocity and is not taken for rest.
  Settling settle_held_plant();

  /// The sensors' report now (draws the sensor noise, runs the estimator).
  [[nodiscard]] Report measure();
  /// What only a twin knows: the plant's true state now.
  [[nodiscard]] dynamics::Sample truth() const { return simulator_.sample(); }

  /// The present: in sim time the run clock's instant (the integration time); in wall time the steady-clock
  /// instant the integration time stands for [ns].
  [[nodiscard]] std::int64_t now_ns() const;
  [[nodiscard]] std::int64_t ns_of(double t) const;
  [[nodiscard]] const dynamics::State& state() const { return simulator_.state(); }
  [[nodiscard]] dynamics::CommandSample command() const { return simulator_.command(); }
  /// Restarts the plant from `state` (a snapshot, a measured state) with the command it holds going on from
  /// there; lifecycle, faults and the command stream stay; the estimator restarts. Sim time: state.t is the new
  /// present. Wall time: the clock goes on, state.t is ignored. Throws std::invalid_argument for a non-finite
  /// state.
  void reset(dynamics::State state);

  [[nodiscard]] const Config& config() const { return config_; }
  [[nodiscard]] const rig::RigLifecycle& lifecycle() const { return lifecycle_; }
  /// Steady time of the latest command received (0: none yet).
  [[nodiscard]] std::int64_t last_command_steady_ns() const { return last_command_steady_ns_; }

 private:
  [[nodiscard]] bool sim_time() const { return config_.time_base == TimeBase::sim; }
  [[nodiscard]] const ActuatorLimits& limits() const { return config_.model.mechanism.actuator; }
  [[nodiscard]] estimation::Measurement sense(const dynamics::Sample& s);
  void hold();
  void fault(std::uint32_t bits, const std::string& reason, Outcome& out);
  void apply(const Command& command, Outcome& out);
  void follow(const Command& command, std::int64_t steady_ns, std::int64_t late_ns, Outcome& out);
  void note_clamped(const Command& command, Outcome& out);
  void steer_to(double t, Outcome& out);
  [[nodiscard]] dynamics::AdvanceResult advance_within_stroke(double t);
  void advance_to(double t, Outcome& out);
  void run_estimator_on_equilibrium(Outcome& out);
  [[nodiscard]] bool run_estimator_on_plant(Outcome& out);

  Config config_;
  dynamics::Simulator simulator_;
  rig::RigLifecycle lifecycle_{};
  rig::CommandFollower follower_;  ///< wall time: the target the commands define
  std::mt19937_64 noise_;
  estimation::EstimatorModel estimator_model_;
  estimation::EstimatorState estimator_{};
  std::int64_t steady_start_ns_;   ///< wall time: integration time 0 is this steady instant
  Vec3 last_rate_{Vec3::Zero()};
  std::uint64_t last_command_seq_{0};
  std::int64_t last_command_steady_ns_{0};
  bool clamped_{false};
  bool settling_{false};
  std::uint64_t clamp_count_{0};
  std::uint64_t jump_refusals_{0};
  std::uint64_t refused_count_{0};
};

}  // namespace tt::twin_rig
