#include "tt/replay/plan.hpp"

#include <algorithm>
#include <map>

namespace tt::replay {

Plan make_plan(std::vector<Item> items, const PlanOptions& options,
               const std::function<bool(std::size_t output)>& transient_local,
               const std::function<std::string(const Item&)>& instance) {
  Plan plan;
  if (items.empty()) return plan;
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.time_ns < b.time_ns; });
  const std::int64_t first = items.front().time_ns;
  plan.window_begin_ns = first + options.start_ns;
  // No duration: the end of the recording (an optional here trips GCC 12's -Wmaybe-uninitialized).
  const bool bounded = options.duration_ns.has_value();
  const std::int64_t end = bounded ? plan.window_begin_ns + *options.duration_ns : 0;

  // Latest sample per (writer, instance) before the window: what a late joiner would get from the original
  // writers' transient-local history (keep-last 1 per instance, as our profiles say).
  std::map<std::pair<std::size_t, std::string>, std::size_t> latest;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const Item& it = items[i];
    if (it.time_ns < plan.window_begin_ns) {
      if (transient_local(it.output)) latest[{it.output, instance(it)}] = i;
    } else if (!bounded || it.time_ns < end) {
      plan.timeline.push_back(it);
    }
  }
  std::vector<std::size_t> preload;
  for (const auto& [key, index] : latest) preload.push_back(index);
  std::sort(preload.begin(), preload.end());
  for (std::size_t index : preload) plan.preload.push_back(items[index]);
  return plan;
}

}  // namespace tt::replay
