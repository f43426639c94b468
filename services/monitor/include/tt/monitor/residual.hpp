#pragma once
// What the rig measured minus what its shadow twin predicted for the same instant (DESIGN.md §9).

#include <cstdint>
#include <optional>

#include "tt/core/mechanism.hpp"

namespace tt::monitor {

struct Residual {
  std::int64_t stamp_ns{0};            ///< the measurement's (and the prediction's) stamp [ns]
  Vec3 length{Vec3::Zero()};           ///< length_measured - predicted, per axis [m]
  Vec3 force{Vec3::Zero()};            ///< force_measured - predicted, per axis [N]
  std::optional<double> position{};    ///< |estimated centroid - predicted|, when the estimate is dynamic [m]
};

}  // namespace tt::monitor
