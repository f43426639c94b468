#pragma once
// The bounds a healthy rig's residuals stay within, learned from a healthy run rather than chosen: each is
// `margin` times the worst residual of its channel over the run (sensor noise, the pose estimate's error and
// the command stream's timing, all as this rig and its deployment have them). Stored as JSON (README.md).

#include <cstdint>
#include <filesystem>
#include <string>

#include "tt/monitor/residual.hpp"

namespace tt::monitor {

/// The worst and the rms residual per channel over the samples added (of one class: moving or at rest).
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

/// The bounds of one class of samples.
struct Bounds {
  Vec3 length{Vec3::Zero()};   ///< per axis [m]
  Vec3 force{Vec3::Zero()};    ///< per axis [N]
  double position{0.0};        ///< [m]; 0: the pose is not checked (no dynamic estimate in the healthy run)
};

/// Moving and at rest apart: at rest a rig's residuals are its sensor noise, in motion they carry the command
/// stream's timing and the model's dynamic error, often a hundred times more; one bound for both would be blind
/// at rest (a leak, a drifting transducer).
struct Thresholds {
  Bounds moving;
  Bounds rest;                 ///< the moving bounds when the healthy run was not at rest long enough
  /// The same for the mean over `mean_window` samples (MeanFilter); mean_window 0: means are not checked.
  Bounds moving_mean;
  Bounds rest_mean;
  int mean_window{0};
  /// Consecutive means over a bound before an alarm (and under it before it clears): a fifth of the window by
  /// default, as a mean's excursion lasting a few samples is a healthy run's, while a bias stays.
  int mean_persistence{1};
  int persistence{3};          ///< consecutive samples over a threshold before an alarm is raised (and under it before it clears)
  double margin{0.0};          ///< what the worst healthy residuals were multiplied by
  ResidualStatistics learned_moving;  ///< the healthy run they come from
  ResidualStatistics learned_rest;
  ResidualStatistics learned_moving_mean;
  ResidualStatistics learned_rest_mean;

  [[nodiscard]] const Bounds& of(const Residual& r) const { return r.at_rest ? rest : moving; }
  [[nodiscard]] const Bounds& of_mean(const Residual& mean) const { return mean.at_rest ? rest_mean : moving_mean; }
};

/// Both classes of a healthy run, single samples and their means.
struct HealthyRun {
  ResidualStatistics moving;
  ResidualStatistics rest;
  ResidualStatistics moving_mean;
  ResidualStatistics rest_mean;
  int mean_window{0};
  void add(const Residual& r) { (r.at_rest ? rest : moving).add(r); }
  void add_mean(const Residual& mean) { (mean.at_rest ? rest_mean : moving_mean).add(mean); }
};

/// Least samples a healthy run must have given before thresholds are written from it.
inline constexpr std::uint64_t kMinimumLearningSamples = 1000;

/// margin x the worst residual of each channel, per class; no length bound under margin x 2 x
/// `length_resolution` (a transducer's count: what its rounding and dither give at a rest pose the healthy run
/// did not visit). Throws std::invalid_argument when the moving samples are fewer than kMinimumLearningSamples,
/// or margin < 1, or persistence < 1, or the resolution < 0. A rest class with fewer samples takes the moving
/// bounds.
[[nodiscard]] Thresholds learn_thresholds(const HealthyRun& healthy, double margin, int persistence,
                                          double length_resolution = 0.0);

/// Throws std::runtime_error naming the file and what is wrong (missing, not JSON, a field missing, not finite
/// or not > 0).
[[nodiscard]] Thresholds load_thresholds(const std::filesystem::path& path);
/// Written to a temporary file and renamed, so a reader never sees half a file. Throws std::runtime_error.
void save_thresholds(const std::filesystem::path& path, const Thresholds& thresholds, const std::string& description);

}  // namespace tt::monitor
