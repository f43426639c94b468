#pragma once
// What tt-replay publishes, and when: the pure part of the replay, unit-tested without DDS.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tt/mcap/mcap.hpp"

namespace tt::replay {

/// One recorded message ready to publish.
struct Item {
  const mcap::Message* message{nullptr};
  std::size_t output{0};  ///< index of the writer it goes to
  std::int64_t time_ns{0};  ///< on the replay axis: log time (wall replay) or header stamp (sim-time replay)
};

struct PlanOptions {
  std::int64_t start_ns{0};                ///< offset from the first message on the axis
  std::optional<std::int64_t> duration_ns;  ///< none: to the end
};

struct Plan {
  /// Transient-local samples published before `start` was reached (the latest of each instance), in axis
  /// order; they are published at once, before the timeline.
  std::vector<Item> preload;
  /// Messages in [first + start, first + start + duration), in axis order (ties: file order).
  std::vector<Item> timeline;
  std::int64_t window_begin_ns{0};  ///< axis time the timeline starts at (first + start)
};

/// Builds the plan from `items` (any order). `transient_local(output)` says whether a writer's topic is
/// transient-local; `instance(item)` names the DDS instance a sample belongs to (its key; one for unkeyed types).
[[nodiscard]] Plan make_plan(std::vector<Item> items, const PlanOptions& options,
                             const std::function<bool(std::size_t output)>& transient_local,
                             const std::function<std::string(const Item&)>& instance);

}  // namespace tt::replay
