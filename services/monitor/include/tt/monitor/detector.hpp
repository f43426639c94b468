#pragma once
// Alarms from residuals: a channel (a length or force axis, the centroid) raises an alarm when its residual
// stays over its threshold for `persistence` consecutive samples, and clears it after as many under it. A
// single noisy sample neither raises nor clears one.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "tt/monitor/residual.hpp"
#include "tt/monitor/thresholds.hpp"

namespace tt::monitor {

enum class AlarmKind { length_divergence, force_divergence, pose_divergence, prediction_lost };
[[nodiscard]] const char* to_string(AlarmKind kind);

struct AlarmEvent {
  AlarmKind kind{AlarmKind::length_divergence};
  int member{-1};              ///< axis 0..2; -1: the whole rig
  bool raised{true};           ///< false: cleared
  double residual{0.0};        ///< at the stamp when raised; the worst while it stood when cleared [m or N]
  double threshold{0.0};
  std::int64_t since_ns{0};    ///< first sample over the threshold
  std::int64_t stamp_ns{0};    ///< the sample that raised or cleared it
  std::string text;
};

class Detector {
 public:
  explicit Detector(Thresholds thresholds);
  /// The alarms this residual raised or cleared.
  [[nodiscard]] std::vector<AlarmEvent> update(const Residual& residual);
  /// The alarms this mean residual (MeanFilter over thresholds().mean_window) raised or cleared.
  [[nodiscard]] std::vector<AlarmEvent> update_mean(const Residual& mean);
  /// The shadow's predictions stopped (lost = true) or came back, at `stamp_ns`.
  [[nodiscard]] std::vector<AlarmEvent> prediction(bool lost, std::int64_t stamp_ns, const std::string& why);
  /// Alarms standing now.
  [[nodiscard]] int standing() const;
  [[nodiscard]] const Thresholds& thresholds() const { return thresholds_; }

 private:
  struct Channel {
    AlarmKind kind;
    int member;
    bool mean{false};
    int over{0};
    int under{0};
    bool standing{false};
    std::int64_t since_ns{0};
    double worst{0.0};
  };
  void check(Channel& c, double residual, double threshold, std::int64_t stamp_ns, std::vector<AlarmEvent>& out) const;

  Thresholds thresholds_;
  [[nodiscard]] std::vector<AlarmEvent> update(std::array<Channel, 7>& channels, const Bounds& b, const Residual& r);

  std::array<Channel, 7> channels_;       ///< length 0..2, force 0..2, position
  std::array<Channel, 7> mean_channels_;  ///< the same, of the means
  bool lost_{false};
  std::int64_t lost_since_ns_{0};
};

}  // namespace tt::monitor
