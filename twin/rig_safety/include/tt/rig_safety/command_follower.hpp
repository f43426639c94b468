#pragma once
// How a rig interprets the stream of ActuatorCommands: the actuator target at any instant of its steady clock.
// One definition for every rig process (tt-bridge writes it to the servo controller each cycle, tt-twin in
// wall-clock time feeds it to the simulator each tick), so that the twin and the hardware it stands in for
// follow the same commands the same way. No DDS, no physics.
//
// The target is the latest command extrapolated from the instant it is FOR (its stamp on the steady clock: the
// arrival minus how late it came), not from its arrival: a command a loaded host delivers late would otherwise
// put the target behind the path by a delay that jitters from one command to the next (1.5 mm per ms at
// eq. 31's speed). The extrapolation follows a parabola (the acceleration from the latest two commands' rates)
// for kAccelerationHold, then its tangent (a command at rest, every |rate| below kMovingRate: its tangent
// only). A new command whose extrapolation would step the target by more than microns is blended in over
// kBlendTime. After the command timeout the target holds where the extrapolation then is (a stream that ended
// at rest is not ramped on for ever at its residual rate; a stream that stopped while moving is the caller's
// fault to raise).

#include <cstdint>
#include <optional>

#include "tt/core/mechanism.hpp"
#include "tt/rig_safety/rig_safety.hpp"

namespace tt::rig {

/// Where the actuators should be at one instant.
struct FollowerTarget {
  Vec3 length{Vec3::Zero()};  ///< commanded actuator lengths [m]
  Vec3 rate{Vec3::Zero()};    ///< their time derivative [m/s] (zero once held at the timeout)
};

class CommandFollower {
 public:
  /// A lateness outside 0..kLateMax is taken as 0: a stamp from the future or a far older one is a clock
  /// mismatch or no stamp, not a delay [ns].
  static constexpr std::int64_t kLateMax = 100'000'000;
  /// Two commands further apart than this (by stamp) give no acceleration estimate [s].
  static constexpr double kAccelerationGapMax = 0.05;
  /// How long the extrapolation of a late stream follows the estimated acceleration [s].
  static constexpr double kAccelerationHold = 0.05;
  /// A new command's step off the target so far is spread over this [s] ...
  static constexpr double kBlendTime = 0.03;
  /// ... when it is at most this large (a larger one is no hiccup of the stream: taken as it comes) [m] ...
  static constexpr double kBlendMax = 0.02;
  /// ... and at least this large (a smaller one is the stream's own extrapolation error: taken at once) [m].
  static constexpr double kBlendMin = 20e-6;

  /// `command_timeout` [s]: the target holds this long after the instant the latest command is for.
  /// Throws std::invalid_argument unless it is finite and > 0.
  explicit CommandFollower(double command_timeout);

  /// The latest command: lengths [m] and rates [m/s] for the instant `stamp_ns` (in the run's clock; only
  /// differences between commands' stamps are used, 0 = no stamp), received at steady time `steady_ns`,
  /// `late_ns` after that instant (0 when the clocks are not comparable). The caller has checked the values
  /// are finite if it cares; a non-finite acceleration estimate is dropped.
  void on_command(const Vec3& length, const Vec3& rate, std::int64_t stamp_ns, std::int64_t steady_ns,
                  std::int64_t late_ns);
  /// Forgets the stream (on entering ENABLED): no target until the next command, no acceleration from a
  /// command before the reset, nothing blended.
  void reset();

  /// The target at steady time `now_ns`; nullopt before the first command since construction or reset.
  [[nodiscard]] std::optional<FollowerTarget> target(std::int64_t now_ns) const;
  /// Time from the instant the latest command is for to `now_ns` [s] (0 before any command).
  [[nodiscard]] double age(std::int64_t now_ns) const;
  /// d(rate)/dt estimated from the latest two commands [m/s^2] (zero when there is no estimate, or the latest
  /// command is at rest).
  [[nodiscard]] const Vec3& acceleration() const { return acceleration_; }
  [[nodiscard]] double command_timeout() const { return command_timeout_; }

 private:
  /// Length and rate of the latest command at `now_ns` along its parabola, without hold or blend.
  [[nodiscard]] FollowerTarget extrapolate(const Vec3& length, const Vec3& rate, const Vec3& acceleration,
                                           std::int64_t for_ns, std::int64_t now_ns) const;
  /// What is left at `now_ns` of the step the latest command made, decaying linearly over kBlendTime.
  [[nodiscard]] Vec3 blend_offset(std::int64_t now_ns) const;

  double command_timeout_;
  bool has_command_{false};
  Vec3 length_{Vec3::Zero()};          ///< latest command [m]
  Vec3 rate_{Vec3::Zero()};            ///< latest command [m/s]
  std::int64_t stamp_ns_{0};           ///< its stamp, run's clock
  std::int64_t for_steady_ns_{0};      ///< the instant it is for, on the steady clock
  Vec3 acceleration_{Vec3::Zero()};    ///< [m/s^2]
  Vec3 blend_offset_{Vec3::Zero()};    ///< the step the latest command made, at blend_start_ns_ [m]
  std::int64_t blend_start_ns_{0};
};

}  // namespace tt::rig
