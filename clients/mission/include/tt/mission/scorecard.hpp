#pragma once
// How well the rig followed a goal: the figures of the main job's summary, computed from what travelled on
// the topics (setpoints, the twin's truth, commands, states). No DDS here: the mission feeds it samples.

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace tt::mission {

/// Percentiles of a sample of non-negative values (errors [m], latencies [us]).
struct Spread {
  std::size_t count{0};
  double p50{0.0}, p99{0.0}, max{0.0}, rms{0.0};
};
[[nodiscard]] Spread spread(std::vector<double> values);

struct TrajectoryScore {
  std::string name;
  std::size_t samples{0};              ///< stamps where the setpoint and the truth met, after the first period
  double max_error_m{0.0};
  double rms_error_m{0.0};
  std::array<std::array<double, 2>, 3> force_range_N{};  ///< [min, max] per actuator (true forces)
  double min_tension_N{0.0};
  /// Following error: per RigState, max over the actuators of |measured - commanded length| at the state's
  /// stamp, the commanded path being the ActuatorCommands around it (Hermite in their lengths and rates) [m].
  Spread following_error_m{};
  /// The change of that signed error (per actuator, the largest) from one period before. What tt-ik commands
  /// includes a compensation by design (the servo's compliance, (f + c_a dl/dt) / k_a; the hydraulic position
  /// loop's offset), so measured - commanded is far from zero on a rig that tracks; on the paper's periodic
  /// trajectories that design offset repeats period after period, a disturbance (a late command, a starved
  /// cycle) does not [m].
  Spread following_error_change_m{};
  /// The rig's pose estimate (RigState.position_estimate_base) against the truth at the state's stamp [m].
  Spread estimate_error_m{};
};

/// Samples of one goal, keyed by stamp. Only scored setpoints (the goal proper) are kept. The truth is compared
/// with the commanded centroid at the truth's own stamp: in sim time the stamps coincide; in wall time the twin
/// ticks on its own clock, so the commanded centroid is carried from the latest setpoint at or before the stamp
/// by its velocity and acceleration (a setpoint is a state of the path, not a point).
class TrajectoryRecorder {
 public:
  explicit TrajectoryRecorder(std::string name) : name_(std::move(name)) {}

  void add_setpoint(std::int64_t stamp_ns, const std::array<double, 3>& position,
                    const std::array<double, 3>& velocity, const std::array<double, 3>& acceleration, bool scored);
  void add_truth(std::int64_t stamp_ns, const std::array<double, 3>& position, const std::array<double, 3>& force,
                 const std::array<double, 3>& tension);
  /// An ActuatorCommand: lengths [m] and rates [m/s] for the instant `stamp_ns`.
  void add_command(std::int64_t stamp_ns, const std::array<double, 3>& length, const std::array<double, 3>& rate);
  /// A RigState: measured lengths [m] and, when `pose_valid`, the pose estimate's centroid [m].
  void add_state(std::int64_t stamp_ns, const std::array<double, 3>& length_measured,
                 const std::array<double, 3>& position_estimate, bool pose_valid);

  /// Scores the truth samples from `skip_s` after the first scored setpoint to the last one. A truth sample
  /// farther than `max_hold_s` from the setpoint before it is not scored (the stream had a gap). The states of
  /// the same interval give the following error (a state between commands further apart than
  /// `command_gap_max_s` is not scored: the path there is not known), its change over one period `skip_s` (a
  /// state without one period before it is not scored) and the estimate's error (against the truth interpolated
  /// between samples at most `max_hold_s` apart).
  [[nodiscard]] TrajectoryScore score(double skip_s, double max_hold_s = 0.01, double command_gap_max_s = 0.02) const;

 private:
  struct Command {
    std::array<double, 3> length, rate;
  };
  struct State {
    std::array<double, 3> length, position;
    bool pose_valid;
  };
  /// The true centroid at `stamp_ns`, linear between the samples around it; false when there are none within
  /// `max_gap_s` of each other.
  bool truth_position_at(std::int64_t stamp_ns, double max_gap_s, std::array<double, 3>& out) const;
  /// The commanded lengths at `stamp_ns` from the commands around it; false when there is no pair within
  /// `max_gap_s` (a state exactly at a command's stamp takes that command).
  bool commanded_at(std::int64_t stamp_ns, double max_gap_s, std::array<double, 3>& out) const;

  struct Truth {
    std::array<double, 3> position, force, tension;
  };
  struct Commanded {
    std::array<double, 3> position, velocity, acceleration;
  };
  std::string name_;
  std::map<std::int64_t, Commanded> setpoints_;
  std::map<std::int64_t, Truth> truth_;
  std::map<std::int64_t, Command> commands_;
  std::map<std::int64_t, State> states_;
};

/// Percentiles of a sample of latencies, in microseconds.
struct LatencyStats {
  std::size_t count{0};
  double p50_us{0.0}, p99_us{0.0}, max_us{0.0};
};
[[nodiscard]] LatencyStats latency_stats(std::vector<double> latencies_us);

[[nodiscard]] nlohmann::json to_json(const TrajectoryScore& score);
[[nodiscard]] nlohmann::json to_json(const LatencyStats& stats);
[[nodiscard]] nlohmann::json to_json(const Spread& spread);

/// The figures of one rig path from its summary (what tt-mission writes): per trajectory the tracking error
/// against the rig's truth, the pose estimate's error against it, the following error and its change over a
/// period; the loop's deadline misses. Keyed "twin" or "bridge" by the summary's backend.
[[nodiscard]] std::pair<std::string, nlohmann::json> rig_figures(const nlohmann::json& summary);
/// The `rigs` section: both paths side by side (either summary may be the twin's).
[[nodiscard]] nlohmann::json rigs_section(const nlohmann::json& summary, const nlohmann::json& other);

}  // namespace tt::mission
