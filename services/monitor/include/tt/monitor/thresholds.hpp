#pragma once
// The bounds a healthy rig's residuals stay within, learned from a healthy run rather than chosen: each is
// `margin` times the worst residual of its channel over the run (sensor noise, the pose estimate's error and
// the command stream's timing, all as this rig and its deployment have them). Stored as JSON (README.md).

#include <cstdint>
#include <filesystem>
#include <string>

#include "tt/monitor/residual.hpp"

namespace tt::monitor {

/// The worst and the rms residual per channel over the samples added.
struct ResidualStatistics {
  std::uint64_t samples{0};
  std::uint64_t position_samples{0};
  Vec3 worst_length{Vec3::Zero()};
  Vec3 worst_force{Vec3::Zero()};
  double worst_position{0.0};
  Vec3 sum_sq_length{Vec3::Zero()};
  Vec3 sum_sq_force{Vec3::Zero()};

  void add(const Residual& r);
  [[nodiscard]] Vec3 rms_length() const;
  [[nodiscard]] Vec3 rms_force() const;
};

struct Thresholds {
  Vec3 length{Vec3::Zero()};   ///< per axis [m]
  Vec3 force{Vec3::Zero()};    ///< per axis [N]
  double position{0.0};        ///< [m]; 0: the pose is not checked (no dynamic estimate in the healthy run)
  int persistence{3};          ///< consecutive samples over a threshold before an alarm is raised (and under it before it clears)
  double margin{0.0};          ///< what the worst healthy residuals were multiplied by
  ResidualStatistics learned;  ///< the healthy run they come from
};

/// Least samples a healthy run must have given before thresholds are written from it.
inline constexpr std::uint64_t kMinimumLearningSamples = 1000;

/// margin x the worst residual of each channel. Throws std::invalid_argument when the statistics hold fewer than
/// kMinimumLearningSamples, or margin < 1, or persistence < 1.
[[nodiscard]] Thresholds learn_thresholds(const ResidualStatistics& healthy, double margin, int persistence);

/// Throws std::runtime_error naming the file and what is wrong (missing, not JSON, a field missing, not finite
/// or not > 0).
[[nodiscard]] Thresholds load_thresholds(const std::filesystem::path& path);
/// Written to a temporary file and renamed, so a reader never sees half a file. Throws std::runtime_error.
void save_thresholds(const std::filesystem::path& path, const Thresholds& thresholds, const std::string& description);

}  // namespace tt::monitor
