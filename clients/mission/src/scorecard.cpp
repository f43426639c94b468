#include "scorecard.hpp"

#include <algorithm>
#include <cmath>

namespace tt::mission {

void TrajectoryRecorder::add_setpoint(std::int64_t stamp_ns, const std::array<double, 3>& position,
                                      const std::array<double, 3>& velocity, const std::array<double, 3>& acceleration,
                                      bool scored) {
  if (scored) setpoints_[stamp_ns] = {position, velocity, acceleration};
}

void TrajectoryRecorder::add_truth(std::int64_t stamp_ns, const std::array<double, 3>& position,
                                   const std::array<double, 3>& force, const std::array<double, 3>& tension) {
  truth_[stamp_ns] = {position, force, tension};
}

TrajectoryScore TrajectoryRecorder::score(double skip_s, double max_hold_s) const {
  TrajectoryScore s;
  s.name = name_;
  for (auto& range : s.force_range_N) range = {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  s.min_tension_N = std::numeric_limits<double>::infinity();
  if (setpoints_.empty()) return s;
  const std::int64_t from = setpoints_.begin()->first + static_cast<std::int64_t>(std::llround(skip_s * 1e9));
  const std::int64_t to = setpoints_.rbegin()->first;
  double sum_sq = 0.0;
  for (auto t = truth_.lower_bound(from); t != truth_.end() && t->first <= to; ++t) {
    auto sp = setpoints_.upper_bound(t->first);
    if (sp == setpoints_.begin()) continue;
    --sp;
    const double dt = static_cast<double>(t->first - sp->first) * 1e-9;
    if (dt > max_hold_s) continue;  // truth is best effort and streams can pause: a gap is skipped, not guessed
    double e2 = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double commanded = sp->second.position[i] + sp->second.velocity[i] * dt + 0.5 * sp->second.acceleration[i] * dt * dt;
      e2 += std::pow(t->second.position[i] - commanded, 2);
    }
    s.max_error_m = std::max(s.max_error_m, std::sqrt(e2));
    sum_sq += e2;
    ++s.samples;
    for (int i = 0; i < 3; ++i) {
      s.force_range_N[i][0] = std::min(s.force_range_N[i][0], t->second.force[i]);
      s.force_range_N[i][1] = std::max(s.force_range_N[i][1], t->second.force[i]);
      s.min_tension_N = std::min(s.min_tension_N, t->second.tension[i]);
    }
  }
  if (s.samples > 0) s.rms_error_m = std::sqrt(sum_sq / static_cast<double>(s.samples));
  return s;
}

LatencyStats latency_stats(std::vector<double> v) {
  LatencyStats s;
  s.count = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) { return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))]; };
  s.p50_us = at(0.50);
  s.p99_us = at(0.99);
  s.max_us = v.back();
  return s;
}

nlohmann::json to_json(const TrajectoryScore& s) {
  nlohmann::json ranges = nlohmann::json::array();
  for (const auto& r : s.force_range_N) ranges.push_back({r[0], r[1]});
  return {{"name", s.name},         {"samples", s.samples},      {"max_error_m", s.max_error_m},
          {"rms_error_m", s.rms_error_m}, {"force_range_N", ranges}, {"min_tension_N", s.min_tension_N}};
}

nlohmann::json to_json(const LatencyStats& s) {
  return {{"count", s.count}, {"p50", s.p50_us}, {"p99", s.p99_us}, {"max", s.max_us}};
}

}  // namespace tt::mission
