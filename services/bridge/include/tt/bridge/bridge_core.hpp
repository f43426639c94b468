#pragma once
// The bridge's cycle without transport: what the controller reported (or that it could not be read), the
// latest ActuatorCommand and the lifecycle requests in; the RigState to publish and the holding registers to
// write out. Unit-tested without a network or DDS (Drake's sender/receiver split).
//
// Lifecycle (ros2_control): UNCONFIGURED (never connected: nothing published) -> INACTIVE = RigMode DISABLED
// (connected, states read and published, commands refused, axes disabled) -> ACTIVE = ENABLED (axes enabled,
// commands written) -> FAULT / ESTOP (axes disabled: the controller holds; only RESET leaves, into DISABLED).
// The DDS behaviour is the twin's (tt::rig::RigLifecycle, make_safe, command_timed_out are shared).

#include <array>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <utility>

#include "tt/bridge/fault.hpp"
#include "tt/bridge/watches.hpp"

#include "tt/core/statics.hpp"
#include "tt/core/actuator.hpp"
#include "tt/estimation/pose_estimator.hpp"
#include "tt/modbus_map/register_map.hpp"
#include "tt/msgs/ActuatorCommand.h"
#include "tt/msgs/RigControl.h"
#include "tt/msgs/RigState.h"
#include "tt/rig_safety/command_follower.hpp"
#include "tt/rig_safety/rig_safety.hpp"

namespace tt::bridge {

/// How the Modbus client begins the text of a status whose registers arrived but were rejected (the connection
/// is fine, the controller is not; modbus_map::Failure::rejected): such a status faults with
/// RIG_FAULT_CONTROLLER, a transport failure with RIG_FAULT_COMMUNICATION. Text only: the core decides on the
/// Result's failure.
inline constexpr const char* kRejectedPrefix = "register value rejected: ";

struct BridgeConfig {
  Mechanism mechanism{paper_mechanism()};
  HydraulicParams hydraulic{};            ///< the cylinders (force from chamber pressures)
  double payload_mass{0.0};               ///< at the centroid [kg], for the pose estimate
  bool gravity{false};
  double gravity_acceleration{9.81};
  /// The servo controller's cycle: a status read is the state of its last cycle, up to this old; the pose
  /// estimate takes its stamp as that uncertain [s].
  double controller_cycle{1e-3};
  double command_timeout{0.2};            ///< [s], steady clock (the twin's default)
  double heartbeat_timeout{0.05};         ///< controller heartbeat unchanged this long -> FAULT [s]
  /// The controller's cycle period, when its heartbeat counts its cycles: a measurement is then stamped at the
  /// instant of the cycle that took it (HeartbeatWatch), not at the read; 0: at the read [s].
  double controller_period{0.0};
  /// A measured length bit-identical this long -> the transducer is frozen (a live one dithers in its last
  /// count) [s]; 0 disables the check.
  double sensor_stale_time{0.2};
  /// At rest (every |velocity| below rest_speed), measured forces further than this from the forces the
  /// forward statics predicts at the measured lengths, for force_mismatch_time, mean the mechanism is not the
  /// one described (a broken spring, a lost payload) -> FAULT (RIG_FAULT_FORCE_LIMIT) [N]; 0 disables.
  double force_mismatch_max{15.0};
  double force_mismatch_time{0.1};        ///< [s]
  double rest_speed{0.005};               ///< [m/s]
  /// While ENABLED and following a command received at most command_fresh_time ago (not clamped), the
  /// platform-side force (chamber force minus the described cylinder friction at the measured velocity) is
  /// compared with the command's feed-forward force: tt-ik's prediction for this instant, inertia included.
  /// Further apart than this for force_mismatch_time -> FAULT (RIG_FAULT_FORCE_LIMIT): a spring that breaks
  /// mid-goal is caught while moving, not only once the platform settles [N]; 0 disables.
  double force_mismatch_moving_max{15.0};
  double command_fresh_time{0.02};        ///< [s]
  /// While ENABLED, |target written - measured length| above this for following_error_time -> FAULT
  /// (RIG_FAULT_CONTROLLER): an axis that does not follow (a stuck valve) is caught by the bridge even when the
  /// controller's own check is looser or off [m]; 0 disables.
  double following_error_max{0.03};
  double following_error_time{0.1};       ///< [s]
  /// Every status read whose Modbus round trip took longer than this, for round_trip_time, -> FAULT
  /// (RIG_FAULT_COMMUNICATION): a link that answers, but too late for the control rate [s]; 0 disables.
  /// (A reply later than the response timeout is a miss, then a lost link, whatever this says.)
  double round_trip_max{0.01};
  double round_trip_time{0.2};            ///< [s]
  double reset_pulse_time{0.02};          ///< RESET bit held this long; controller faults ignored meanwhile [s]
};

/// What one cycle produces.
struct CycleOutput {
  std::optional<tt::RigState> state{};          ///< nullopt while unconfigured
  std::optional<modbus_map::HoldingImage> write{};  ///< nullopt: nothing to write (not connected)
};

class BridgeCore {
 public:
  /// Throws std::invalid_argument for an invalid mechanism or timeouts.
  explicit BridgeCore(BridgeConfig config);

  /// The latest command from tt/ik/command, received at steady time `steady_ns`, `late_ns` after the instant it
  /// is for (its stamp, in the run's clock; 0 when the clocks are not comparable). The command is extrapolated
  /// from that instant; a lateness outside 0..kLateMax is taken as 0 (a stamp from the future or a far older
  /// one is a clock mismatch or no stamp, not a delay). Refused (ignored) unless ENABLED; returns false then.
  /// The target follows the stream as tt::rig::CommandFollower defines it (the twin's, too).
  bool on_command(const tt::ActuatorCommand& command, std::int64_t steady_ns, std::int64_t late_ns = 0);
  static constexpr std::int64_t kLateMax = rig::CommandFollower::kLateMax;  ///< [ns]
  static constexpr double kAccelerationGapMax = rig::CommandFollower::kAccelerationGapMax;  ///< [s]
  static constexpr double kAccelerationHold = rig::CommandFollower::kAccelerationHold;      ///< [s]
  static constexpr double kBlendTime = rig::CommandFollower::kBlendTime;                    ///< [s]
  static constexpr double kBlendMax = rig::CommandFollower::kBlendMax;                      ///< [m]
  /// A lifecycle request from tt/rig/control; returns a refusal message or "".
  std::string on_request(tt::RigRequest request, std::int64_t steady_ns);

  /// One cycle at steady time `steady_ns` (stamp `stamp_ns` in the run's time base). `status` is the decoded
  /// controller status, or nullopt with `error` and `failure` when the controller could not be read (transport:
  /// connection lost; rejected: a register value outside the map). Reads as its stages: a failed read; a new
  /// connection; the measurement; the controller's watches; the state and its pose; the target; the motion's
  /// watches; the registers to write.
  /// `read_round_trip_s` is how long the read of `status` took (request sent to reply decoded) [s]; 0 when
  /// unknown. The state's stamp is `stamp_ns`, the instant of the measurement, unless the controller's
  /// heartbeat has not moved since the last read (a repeated measurement keeps its first stamp), or the
  /// controller's period is configured (the instant of the cycle that took it).
  [[nodiscard]] CycleOutput cycle(std::int64_t steady_ns, std::int64_t stamp_ns,
                                  const modbus_map::Result<modbus_map::ControllerStatus>& status,
                                  double read_round_trip_s = 0.0);

  /// A write that failed in transport (the read of the same cycle worked): the link is gone, as for a failed
  /// read (RIG_FAULT_COMMUNICATION).
  void on_write_failed(const std::string& error);

  /// Connection state as the node's reconnect logic sees it.
  [[nodiscard]] bool configured() const { return configured_; }
  [[nodiscard]] const rig::RigLifecycle& lifecycle() const { return lifecycle_; }
  /// Every fault cause since the last reset ("e-stop" included), as published in RigState.fault_text.
  [[nodiscard]] std::string fault_text() const;
  [[nodiscard]] const BridgeConfig& config() const { return config_; }
  [[nodiscard]] const modbus_map::AxisRange& range() const { return range_; }
  /// Commands written to the controller with ENABLE set since start (the fault tests read it via logs).
  [[nodiscard]] long commands_written() const { return commands_written_; }

  /// Worst values of the supervised quantities since the last take_statistics(), for the operator's log (what
  /// the thresholds above are tuned against).
  struct Statistics {
    double following_error_max{0.0};      ///< [m], while ENABLED
    double force_mismatch_moving_max{0.0};  ///< [N], measured platform force vs feed-forward, fresh commands
    double force_mismatch_rest_max{0.0};  ///< [N], measured vs statics, at rest
    double round_trip_max{0.0};           ///< [s]
    double command_gap_max{0.0};          ///< longest time between consecutive commands' stamps [s]
    double command_late_max{0.0};         ///< latest arrival of a command after its stamp [s]
    long cycles{0};
  };
  [[nodiscard]] Statistics take_statistics() { return std::exchange(statistics_, Statistics{}); }

 private:
  /// What the controller reported this cycle, in SI.
  struct Measurement {
    Vec3 length{Vec3::Zero()};      ///< [m]
    Vec3 velocity{Vec3::Zero()};    ///< [m/s]
    Vec3 force{Vec3::Zero()};       ///< chamber force p_A A_A - p_B A_B [N]
    Vec3 pressure_a{Vec3::Zero()};  ///< [Pa]
    Vec3 pressure_b{Vec3::Zero()};  ///< [Pa]
  };
  /// Where the axes are to be this cycle.
  struct Target {
    Vec3 length{Vec3::Zero()};  ///< [m]
    Vec3 rate{Vec3::Zero()};    ///< [m/s]
    Vec3 force{Vec3::Zero()};   ///< feed-forward [N]
    bool from_command{false};   ///< following a command at most command_fresh_time old
    bool clamped{false};        ///< clamped to stroke or speed
    bool finite{true};          ///< false: the command was not finite (nothing of it is used)
  };

  /// Records a fault (nothing for nullopt); each cause and axis once until a reset.
  void raise(const std::optional<Fault>& fault);
  [[nodiscard]] CycleOutput on_read_failed(std::int64_t stamp_ns,
                                           const modbus_map::Result<modbus_map::ControllerStatus>& status);
  void on_connected(const modbus_map::ControllerStatus& st, std::int64_t steady_ns, std::int64_t stamp_ns);
  void watch_controller(const modbus_map::ControllerStatus& st, std::int64_t steady_ns, std::int64_t stamp_ns,
                        double read_round_trip_s);
  [[nodiscard]] Target follow(std::int64_t steady_ns) const;
  /// The force check that applies this cycle (`moving`: against the feed-forward; else at rest against the
  /// statics), nullopt when none does [N].
  [[nodiscard]] std::optional<double> force_mismatch(const Measurement& m, const Target& target, bool pose_valid,
                                                     bool& moving);
  void watch_motion(const Measurement& m, const Target& target, bool pose_valid, std::int64_t steady_ns);
  [[nodiscard]] modbus_map::HoldingImage registers(const Target& target, const Vec3& length_measured,
                                                   std::int64_t steady_ns);
  void estimate_pose(tt::RigState& out, std::int64_t stamp_ns, const Measurement& m);
  modbus_map::HoldingImage hold_registers(const Vec3& length, std::uint16_t control);

  BridgeConfig config_;
  modbus_map::AxisRange range_{};
  rig::RigLifecycle lifecycle_{};
  bool configured_{false};
  bool connected_{false};
  // latest command
  std::optional<tt::ActuatorCommand> command_{};
  std::int64_t command_steady_ns_{0};      ///< when the latest command arrived (the timeout counts from here)
  rig::CommandFollower follower_;          ///< the target the stream of commands defines
  bool command_since_enable_{false};
  std::uint64_t last_command_seq_{0};
  bool clamped_{false};
  Vec3 enable_hold_length_{Vec3::Zero()};
  // held targets while not following a command
  Vec3 hold_length_{Vec3::Zero()};
  bool hold_valid_{false};
  // supervision
  HeartbeatWatch heartbeat_;
  RoundTripWatch round_trip_;
  std::array<StalenessWatch, 3> staleness_;
  ForceWatch force_;
  std::array<FollowingWatch, 3> following_;
  Statistics statistics_{};
  std::int64_t reset_until_ns_{0};
  std::uint16_t host_heartbeat_{0};
  long commands_written_{0};
  std::set<std::tuple<FaultCause, int>> raised_causes_{};  ///< (cause, axis) since the last reset
  std::string fault_text_{};               ///< every cause since the last reset, in order
  // the pose estimate (tt::estimation, as tt-twin's)
  estimation::EstimatorModel estimator_model_{};
  estimation::EstimatorState estimator_{};
  // last measurement, for the states published after the connection is lost
  tt::RigState last_state_{};
};

}  // namespace tt::bridge
