#pragma once
// How well the rig followed a goal: the figures of the main job's summary, computed from what travelled on
// the topics (setpoints, the twin's truth, commands, states). No DDS here: the mission feeds it samples.

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tt::mission {

struct TrajectoryScore {
  std::string name;
  std::size_t samples{0};              ///< stamps where the setpoint and the truth met, after the first period
  double max_error_m{0.0};
  double rms_error_m{0.0};
  std::array<std::array<double, 2>, 3> force_range_N{};  ///< [min, max] per actuator (true forces)
  double min_tension_N{0.0};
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

  /// Scores the truth samples from `skip_s` after the first scored setpoint to the last one. A truth sample
  /// farther than `max_hold_s` from the setpoint before it is not scored (the stream had a gap).
  [[nodiscard]] TrajectoryScore score(double skip_s, double max_hold_s = 0.01) const;

 private:
  struct Truth {
    std::array<double, 3> position, force, tension;
  };
  struct Commanded {
    std::array<double, 3> position, velocity, acceleration;
  };
  std::string name_;
  std::map<std::int64_t, Commanded> setpoints_;
  std::map<std::int64_t, Truth> truth_;
};

/// Percentiles of a sample of latencies, in microseconds.
struct LatencyStats {
  std::size_t count{0};
  double p50_us{0.0}, p99_us{0.0}, max_us{0.0};
};
[[nodiscard]] LatencyStats latency_stats(std::vector<double> latencies_us);

[[nodiscard]] nlohmann::json to_json(const TrajectoryScore& score);
[[nodiscard]] nlohmann::json to_json(const LatencyStats& stats);

}  // namespace tt::mission
