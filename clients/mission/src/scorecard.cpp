#include "tt/mission/scorecard.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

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

void TrajectoryRecorder::add_command(std::int64_t stamp_ns, const std::array<double, 3>& length,
                                     const std::array<double, 3>& rate) {
  commands_[stamp_ns] = {length, rate};
}

void TrajectoryRecorder::add_state(std::int64_t stamp_ns, const std::array<double, 3>& length_measured,
                                   const std::array<double, 3>& position_estimate, bool pose_valid) {
  states_[stamp_ns] = {length_measured, position_estimate, pose_valid};
}

bool TrajectoryRecorder::truth_position_at(std::int64_t stamp_ns, double max_gap_s, std::array<double, 3>& out) const {
  const auto after = truth_.lower_bound(stamp_ns);
  if (after == truth_.end()) return false;
  if (after->first == stamp_ns) {
    out = after->second.position;
    return true;
  }
  if (after == truth_.begin()) return false;
  const auto before = std::prev(after);
  const double span = static_cast<double>(after->first - before->first);
  if (span > max_gap_s * 1e9) return false;
  const double w = static_cast<double>(stamp_ns - before->first) / span;
  for (int i = 0; i < 3; ++i) out[i] = (1.0 - w) * before->second.position[i] + w * after->second.position[i];
  return true;
}

bool TrajectoryRecorder::commanded_at(std::int64_t stamp_ns, double max_gap_s, std::array<double, 3>& out) const {
  const auto after = commands_.lower_bound(stamp_ns);
  if (after == commands_.end()) return false;
  if (after->first == stamp_ns) {
    out = after->second.length;
    return true;
  }
  if (after == commands_.begin()) return false;
  const auto before = std::prev(after);
  const double h = static_cast<double>(after->first - before->first) * 1e-9;
  if (h > max_gap_s) return false;
  // Cubic Hermite in the two commands' lengths and rates: the path between them to O(h^4).
  const double s = static_cast<double>(stamp_ns - before->first) * 1e-9 / h;
  const double h00 = 2 * s * s * s - 3 * s * s + 1, h10 = s * s * s - 2 * s * s + s;
  const double h01 = -2 * s * s * s + 3 * s * s, h11 = s * s * s - s * s;
  for (int i = 0; i < 3; ++i)
    out[i] = h00 * before->second.length[i] + h10 * h * before->second.rate[i] + h01 * after->second.length[i] +
             h11 * h * after->second.rate[i];
  return true;
}

TrajectoryScore TrajectoryRecorder::score(double skip_s, double max_hold_s, double command_gap_max_s) const {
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

  // Signed measured - commanded at every state of the goal (the first period included, for the change).
  std::map<std::int64_t, std::array<double, 3>> signed_error;
  for (const auto& [stamp, state] : states_) {
    std::array<double, 3> commanded{};
    if (!commanded_at(stamp, command_gap_max_s, commanded)) continue;
    std::array<double, 3>& d = signed_error[stamp];
    for (int i = 0; i < 3; ++i) d[i] = state.length[i] - commanded[i];
  }
  const auto period_ns = static_cast<std::int64_t>(std::llround(skip_s * 1e9));
  std::vector<double> following;
  std::vector<double> change;
  for (auto it = signed_error.lower_bound(from); it != signed_error.end() && it->first <= to; ++it) {
    double e = 0.0;
    for (int i = 0; i < 3; ++i) e = std::max(e, std::abs(it->second[i]));
    following.push_back(e);
    // One period before, linear between the two states around it.
    const auto after = signed_error.lower_bound(it->first - period_ns);
    if (after == signed_error.end()) continue;
    const bool exact = after->first == it->first - period_ns;
    if (!exact && after == signed_error.begin()) continue;
    const auto before = exact ? after : std::prev(after);
    const double span = static_cast<double>(after->first - before->first);
    if (span > command_gap_max_s * 1e9) continue;
    const double w = span > 0 ? static_cast<double>(it->first - period_ns - before->first) / span : 0.0;
    double c = 0.0;
    for (int i = 0; i < 3; ++i)
      c = std::max(c, std::abs(it->second[i] - ((1.0 - w) * before->second[i] + w * after->second[i])));
    change.push_back(c);
  }
  s.following_error_m = spread(std::move(following));
  s.following_error_change_m = spread(std::move(change));

  std::vector<double> estimate;
  for (auto st = states_.lower_bound(from); st != states_.end() && st->first <= to; ++st) {
    std::array<double, 3> truth{};
    if (st->second.pose_valid && truth_position_at(st->first, max_hold_s, truth)) {
      double e2 = 0.0;
      for (int i = 0; i < 3; ++i) e2 += std::pow(st->second.position[i] - truth[i], 2);
      estimate.push_back(std::sqrt(e2));
    }
  }
  s.estimate_error_m = spread(std::move(estimate));
  return s;
}

Spread spread(std::vector<double> v) {
  Spread s;
  s.count = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) { return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))]; };
  s.p50 = at(0.50);
  s.p99 = at(0.99);
  s.max = v.back();
  double sum_sq = 0.0;
  for (const double x : v) sum_sq += x * x;
  s.rms = std::sqrt(sum_sq / static_cast<double>(v.size()));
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
  return {{"name", s.name},
          {"samples", s.samples},
          {"max_error_m", s.max_error_m},
          {"rms_error_m", s.rms_error_m},
          {"force_range_N", ranges},
          {"min_tension_N", s.min_tension_N},
          {"following_error_m", to_json(s.following_error_m)},
          {"following_error_change_m", to_json(s.following_error_change_m)},
          {"estimate_error_m", to_json(s.estimate_error_m)}};
}

nlohmann::json to_json(const Spread& s) {
  return {{"count", s.count}, {"p50", s.p50}, {"p99", s.p99}, {"max", s.max}, {"rms", s.rms}};
}

nlohmann::json to_json(const LatencyStats& s) {
  return {{"count", s.count}, {"p50", s.p50_us}, {"p99", s.p99_us}, {"max", s.max_us}};
}

std::pair<std::string, nlohmann::json> rig_figures(const nlohmann::json& summary) {
  const nlohmann::json& rig = summary.at("rig");
  const std::string path = rig.at("backend").get<std::string>() == "twin" ? "twin" : "bridge";
  nlohmann::json trajectories = nlohmann::json::object();
  for (const auto& t : summary.at("trajectories")) {
    const nlohmann::json none = to_json(Spread{});
    const nlohmann::json& f = t.contains("following_error_m") ? t["following_error_m"] : none;
    const nlohmann::json& c = t.contains("following_error_change_m") ? t["following_error_change_m"] : none;
    const nlohmann::json& e = t.contains("estimate_error_m") ? t["estimate_error_m"] : none;
    trajectories[t.at("name").get<std::string>()] = {
        {"tracking_error_max_m", t.at("max_error_m")},   {"tracking_error_rms_m", t.at("rms_error_m")},
        {"tracking_samples", t.at("samples")},           {"estimate_error_p50_m", e.at("p50")},
        {"estimate_error_max_m", e.at("max")},           {"following_error_p50_m", f.at("p50")},
        {"following_error_p99_m", f.at("p99")},          {"following_error_max_m", f.at("max")},
        {"following_error_change_p99_m", c.at("p99")},   {"following_error_change_max_m", c.at("max")},
        {"states_scored", f.at("count")}};
  }
  return {path,
          {{"label", summary.value("label", "")},
           {"time_base", summary.at("time_base")},
           {"actuator_model", rig.at("actuator_model")},
           {"trajectories", trajectories},
           {"deadline_misses", summary.at("deadline_misses")},
           {"deadline_period_s", summary.at("deadline_period_s")},
           {"rig_state_deadlines_missed", summary.at("rig_state_deadlines_missed")},
           {"latency_p99_us", summary.at("latency_us").at("p99")}}};
}

nlohmann::json rigs_section(const nlohmann::json& summary, const nlohmann::json& other) {
  nlohmann::json rigs = nlohmann::json::object();
  for (const nlohmann::json* s : {&summary, &other}) {
    auto [path, figures] = rig_figures(*s);
    rigs[path] = std::move(figures);
  }
  return rigs;
}

}  // namespace tt::mission
