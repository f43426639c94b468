#pragma once
// What the rig measured minus what its shadow twin predicted for the same instant (DESIGN.md §9).

#include <cstdint>
#include <deque>
#include <optional>

#include "tt/core/mechanism.hpp"

namespace tt::monitor {

struct Residual {
  std::int64_t stamp_ns{0};            ///< the measurement's (and the prediction's) stamp [ns]
  Vec3 length{Vec3::Zero()};           ///< length_measured - predicted, per axis [m]
  Vec3 force{Vec3::Zero()};            ///< force_measured - predicted, per axis [N]
  std::optional<double> position{};    ///< |estimated centroid - predicted|, when the estimate is dynamic [m]
  bool at_rest{false};                 ///< the rig has stood still for a while (RestTracker): the rest thresholds apply
};

/// Whether the rig is at rest for the thresholds: every length rate under `speed` for `hold` seconds of stamps
/// (tt-monitor feeds the prediction's rates: the rig at rest as commanded). A rig settling after a move is still
/// "moving" for `hold`, so its transient is judged as motion.
class RestTracker {
 public:
  explicit RestTracker(double speed = 1e-3, double hold = 1.0) : speed_(speed), hold_ns_(static_cast<std::int64_t>(hold * 1e9)) {}
  [[nodiscard]] bool update(std::int64_t stamp_ns, const Vec3& length_rate) {
    if (!(length_rate.cwiseAbs().maxCoeff() < speed_)) {
      still_since_ns_.reset();
      return false;
    }
    if (!still_since_ns_) still_since_ns_ = stamp_ns;
    return stamp_ns - *still_since_ns_ >= hold_ns_;
  }

 private:
  double speed_;              ///< [m/s]
  std::int64_t hold_ns_;
  std::optional<std::int64_t> still_since_ns_;
};

/// The mean of the last `window` residuals of one class (moving or at rest): a bias, such as a spring that lost
/// a fifth of its stiffness, that the noise and the timing spikes of single samples hide. The window restarts
/// when the class changes, so a mean never mixes the two. The centroid's mean needs it in every sample.
class MeanFilter {
 public:
  explicit MeanFilter(int window) : window_(window) {}
  /// The mean residual, stamped with the latest sample; nullopt until `window` samples of this class have come.
  [[nodiscard]] std::optional<Residual> update(const Residual& r) {
    if (window_ < 1) return std::nullopt;
    if (!samples_.empty() && samples_.front().at_rest != r.at_rest) clear();
    samples_.push_back(r);
    sum_length_ += r.length;
    sum_force_ += r.force;
    if (r.position) sum_position_ += *r.position; else ++missing_position_;
    if (static_cast<int>(samples_.size()) > window_) {
      const Residual& old = samples_.front();
      sum_length_ -= old.length;
      sum_force_ -= old.force;
      if (old.position) sum_position_ -= *old.position; else --missing_position_;
      samples_.pop_front();
    }
    if (static_cast<int>(samples_.size()) < window_) return std::nullopt;
    Residual mean;
    mean.stamp_ns = r.stamp_ns;
    mean.at_rest = r.at_rest;
    mean.length = sum_length_ / window_;
    mean.force = sum_force_ / window_;
    if (missing_position_ == 0) mean.position = sum_position_ / window_;
    return mean;
  }
  [[nodiscard]] int window() const { return window_; }

 private:
  void clear() {
    samples_.clear();
    sum_length_.setZero();
    sum_force_.setZero();
    sum_position_ = 0.0;
    missing_position_ = 0;
  }
  int window_;
  std::deque<Residual> samples_;
  Vec3 sum_length_{Vec3::Zero()};
  Vec3 sum_force_{Vec3::Zero()};
  double sum_position_{0.0};
  int missing_position_{0};
};

}  // namespace tt::monitor
