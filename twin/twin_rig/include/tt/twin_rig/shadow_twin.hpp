#pragma once
// The twin beside a running rig (shadow mode, DESIGN.md §9): fed the rig's own commands and its measurements,
// it predicts what the rig's sensors should report at each measurement's instant, from the nominal model. A
// monitor compares the two (services/monitor); this core knows neither DDS nor clocks.
//
// Time is the measurements'. Each measurement's stamp is the shadow's next instant: it integrates up to it,
// applying the commands the rig says it has applied by then (RigState.last_command_seq), and predicts there.
// How a command then moves the actuators' target is the rig's: in lockstep a first-order hold from its stamp
// (applied at the previous measurement's instant when that is later); on a real-time rig the command follower
// tt-bridge runs (rig::CommandFollower: extrapolated from its stamp, a step blended in over 30 ms, held after the
// timeout), fed each command at the instant the rig took it, and steered along by chords from measurement to
// measurement as tt-twin in wall time steers its plant. So a command that reached the rig late, which on a
// loaded host is tens of milliseconds, is late in the shadow too (to within one measurement period) instead of
// being a residual of speed x lateness. A rig that reports no sequence number (0) has its commands applied at
// their stamps. So a prediction pairs with one measurement by its stamp,
// on the wall clock of a bridge as in the sim time of a twin, and a slow shadow falls behind rather than
// mispredicting.
//
// Synchronisation without following a fault. The shadow starts from the rig's estimated state moved onto its
// measured lengths and rates, and is reset to the measured state the same way whenever the rig is enabled again
// (an operator's reset after a fault: the rig may stand anywhere by then), after predicting that instant.
// Between these it is not reset: the same commands drive the same closed-loop actuators, so the lengths are
// pinned to the command stream and the orientation settles by statics, and a healthy shadow cannot drift (the
// residual stays in the learned band over whole runs, tests/monitor), while a broken rig is not pulled along.
// A periodic reset (`resync_period`) is there for rigs whose model leaves slow states free; on the hardware
// path it costs more than it gives: a reset to a moving rig's estimate carries the estimate's error (issue 13)
// into the prediction (measured: 16 mm, 231 N after a 1 s reset on eq. 32).
//
// Mode. The shadow mirrors the rig's reported mode instead of reading tt/rig/control: commands stamped while
// the rig reports ENABLED are applied, others dropped (the rig refused them), and when the rig leaves ENABLED
// the shadow holds where its actuators stand, as the rig does.

#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "tt/dynamics/simulator.hpp"
#include "tt/estimation/pose_estimator.hpp"
#include "tt/rig_safety/command_follower.hpp"
#include "tt/twin_rig/twin_rig.hpp"

namespace tt::twin_rig {

/// How the rig turns its command stream into its actuators' target, which the shadow must do alike.
enum class CommandInterpretation {
  lockstep,  ///< each command a first-order hold from its stamp (tt-twin in sim time)
  follower,  ///< rig::CommandFollower, as tt-bridge and tt-twin in wall time: extrapolated, blended, held
};

struct ShadowConfig {
  dynamics::Model model{};
  CommandInterpretation commands{CommandInterpretation::lockstep};
  /// Period of a reset to the rig's measured state besides those at start and at each enable; 0: none [s].
  double resync_period{0.0};
  /// The rig's command timeout: a stream that stops holds its target from its last command's stamp plus this on,
  /// as the rig's command follower does (a stream ends at rest with a rate that is small, not zero) [s].
  double command_timeout{0.2};
};

/// Throws std::invalid_argument naming the bad field.
void validate(const ShadowConfig& config);

/// One RigState as the shadow reads it.
struct RigMeasurement {
  std::int64_t stamp_ns{0};          ///< the instant of the measurement, in the run's clock [ns]
  estimation::Measurement measured;  ///< lengths, rates, forces (measured.t is not read)
  Vec3 pressure_a{Vec3::Zero()};     ///< hydraulic only [Pa]
  Vec3 pressure_b{Vec3::Zero()};     ///< hydraulic only [Pa]
  estimation::Estimate estimate;     ///< the rig's pose estimate
  bool enabled{false};               ///< the rig reports ENABLED
  std::uint64_t last_command_seq{0}; ///< the latest command the rig applied (0: it does not say)
};

/// What the shadow expects the rig to have reported at a measurement's instant.
struct Prediction {
  std::int64_t stamp_ns{0};            ///< the measurement's stamp
  estimation::Measurement predicted;   ///< the rig's sensors without noise (hydraulic: the chamber force)
  dynamics::Sample plant;              ///< the shadow's plant there: pose, velocity, tensions, pressures
  std::uint64_t last_command_seq{0};   ///< the latest command applied
  bool resynced{false};                ///< after predicting, the shadow was reset to this measurement
};

/// What the rig's sensors report of a plant sample, without noise: lengths, rates, and the actuator forces
/// (hydraulic: the chamber force p_A A_A - p_B A_B, cylinder friction included, as a pressure-based load cell
/// reports it).
[[nodiscard]] estimation::Measurement sensed(const dynamics::Model& model, const dynamics::Sample& sample);

class ShadowTwin {
 public:
  /// Throws std::invalid_argument for an invalid configuration.
  explicit ShadowTwin(ShadowConfig config);

  /// A command the rig received (kept until a measurement after its stamp applies it). A non-finite command is
  /// dropped and counted.
  void on_command(const Command& command);
  /// The prediction for this measurement. nullopt for the first measurement with a pose (the shadow starts
  /// from it), before it (no pose to start from), and for a measurement not after the previous one. When the
  /// integration fails (the shadow's own trouble, not the rig's) it returns nullopt, `failure()` says why, and
  /// the shadow restarts from the next measurement.
  [[nodiscard]] std::optional<Prediction> on_measurement(const RigMeasurement& measurement);

  [[nodiscard]] bool started() const { return simulator_.has_value(); }
  [[nodiscard]] std::uint64_t resyncs() const { return resyncs_; }
  [[nodiscard]] std::uint64_t restarts() const { return restarts_; }
  [[nodiscard]] std::uint64_t dropped_commands() const { return dropped_commands_; }
  /// Why the last restart happened (empty when none).
  [[nodiscard]] const std::string& failure() const { return failure_; }
  [[nodiscard]] const ShadowConfig& config() const { return config_; }

 private:
  [[nodiscard]] double t_of(std::int64_t stamp_ns) const;
  void start(const RigMeasurement& m);
  void resync(const RigMeasurement& m);
  [[nodiscard]] bool apply_commands(const RigMeasurement& m);
  void steer_to(double t);
  [[nodiscard]] bool advance_to(double t);
  void hold();

  ShadowConfig config_;
  std::optional<dynamics::Simulator> simulator_;
  std::deque<Command> pending_;     ///< by stamp
  rig::CommandFollower follower_;   ///< CommandInterpretation::follower
  std::int64_t origin_ns_{0};       ///< integration time 0
  std::int64_t last_stamp_ns_{0};
  std::int64_t previous_stamp_ns_{0};
  double last_resync_t_{0.0};
  double last_command_t_{0.0};      ///< stamp of the latest command applied, integration time [s]
  bool held_{true};                 ///< lockstep: the command stands still (no ramp for the timeout to stop)
  bool enabled_{false};
  std::uint64_t last_command_seq_{0};
  std::uint64_t resyncs_{0};
  std::uint64_t restarts_{0};
  std::uint64_t dropped_commands_{0};
  std::string failure_;
};

}  // namespace tt::twin_rig
