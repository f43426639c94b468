#pragma once
// Latency summaries of the loop benchmarks, by the nearest-rank rule tt-mission's scorecard uses, so the
// figures of bench_loop_latency, the ping-pong and the main job compare.

#include <algorithm>
#include <cstddef>
#include <vector>

#include <nlohmann/json.hpp>

namespace tt::bench {

/// {"count", "p50", "p99", "max"} of `v_us` (zeros when empty).
inline nlohmann::json latency_stats(std::vector<double> v_us) {
  nlohmann::json j{{"count", v_us.size()}, {"p50", 0.0}, {"p99", 0.0}, {"max", 0.0}};
  if (v_us.empty()) return j;
  std::sort(v_us.begin(), v_us.end());
  const auto at = [&](double q) {
    return v_us[std::min(v_us.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v_us.size())))];
  };
  j["p50"] = at(0.50);
  j["p99"] = at(0.99);
  j["max"] = v_us.back();
  return j;
}

}  // namespace tt::bench
