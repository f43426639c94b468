#include "tt/monitor/detector.hpp"

#include <cmath>
#include <cstdio>

namespace tt::monitor {
namespace {

const char* unit(AlarmKind k) { return k == AlarmKind::force_divergence ? "N" : "m"; }

std::string describe(AlarmKind kind, int member, bool raised, double residual, double threshold) {
  char text[200];
  const char* what = kind == AlarmKind::length_divergence  ? "length"
                     : kind == AlarmKind::force_divergence ? "force"
                                                           : "centroid";
  if (member >= 0)
    std::snprintf(text, sizeof text, "%s of actuator %d %s the shadow's prediction: %s %.3g %s (threshold %.3g %s)", what,
                  member, raised ? "left" : "is back at", raised ? "residual" : "worst residual", residual, unit(kind),
                  threshold, unit(kind));
  else
    std::snprintf(text, sizeof text, "%s %s the shadow's prediction: %s %.3g m (threshold %.3g m)", what,
                  raised ? "left" : "is back at", raised ? "residual" : "worst residual", residual, threshold);
  return text;
}

}  // namespace

const char* to_string(AlarmKind kind) {
  switch (kind) {
    case AlarmKind::length_divergence: return "length_divergence";
    case AlarmKind::force_divergence: return "force_divergence";
    case AlarmKind::pose_divergence: return "pose_divergence";
    case AlarmKind::prediction_lost: return "prediction_lost";
  }
  return "?";
}

Detector::Detector(Thresholds thresholds) : thresholds_(std::move(thresholds)) {
  for (auto* channels : {&channels_, &mean_channels_}) {
    const bool mean = channels == &mean_channels_;
    for (int i = 0; i < 3; ++i) {
      (*channels)[i] = {.kind = AlarmKind::length_divergence, .member = i, .mean = mean};
      (*channels)[3 + i] = {.kind = AlarmKind::force_divergence, .member = i, .mean = mean};
    }
    (*channels)[6] = {.kind = AlarmKind::pose_divergence, .member = -1, .mean = mean};
  }
}

void Detector::check(Channel& c, double residual, double threshold, std::int64_t stamp_ns,
                     std::vector<AlarmEvent>& out) const {
  const double magnitude = std::abs(residual);
  // A non-finite residual is over any threshold: a NaN must not read as agreement.
  const bool over = !(magnitude <= threshold);
  if (over) {
    if (c.over++ == 0) c.since_ns = stamp_ns;
    c.under = 0;
    if (c.standing) c.worst = std::max(c.worst, magnitude);
  } else {
    c.over = 0;
    ++c.under;
  }
  const std::string over_what = c.mean ? " (mean of " + std::to_string(thresholds_.mean_window) + " samples)" : "";
  const int persistence = c.mean ? thresholds_.mean_persistence : thresholds_.persistence;
  if (!c.standing && c.over >= persistence) {
    c.standing = true;
    c.worst = magnitude;
    out.push_back({c.kind, c.member, true, residual, threshold, c.since_ns, stamp_ns,
                   describe(c.kind, c.member, true, residual, threshold) + over_what});
  } else if (c.standing && c.under >= persistence) {
    c.standing = false;
    out.push_back({c.kind, c.member, false, c.worst, threshold, c.since_ns, stamp_ns,
                   describe(c.kind, c.member, false, c.worst, threshold) + over_what});
  }
}

std::vector<AlarmEvent> Detector::update(std::array<Channel, 7>& channels, const Bounds& b, const Residual& r) {
  std::vector<AlarmEvent> out;
  for (int i = 0; i < 3; ++i) {
    check(channels[i], r.length[i], b.length[i], r.stamp_ns, out);
    check(channels[3 + i], r.force[i], b.force[i], r.stamp_ns, out);
  }
  if (r.position && b.position > 0) check(channels[6], *r.position, b.position, r.stamp_ns, out);
  return out;
}

std::vector<AlarmEvent> Detector::update(const Residual& r) { return update(channels_, thresholds_.of(r), r); }

std::vector<AlarmEvent> Detector::update_mean(const Residual& mean) {
  if (thresholds_.mean_window < 1) return {};
  return update(mean_channels_, thresholds_.of_mean(mean), mean);
}

std::vector<AlarmEvent> Detector::prediction(bool lost, std::int64_t stamp_ns, const std::string& why) {
  std::vector<AlarmEvent> out;
  if (lost == lost_) return out;
  lost_ = lost;
  if (lost) lost_since_ns_ = stamp_ns;
  out.push_back({AlarmKind::prediction_lost, -1, lost, 0.0, 0.0, lost_since_ns_, stamp_ns,
                 lost ? "no prediction from the shadow twin: " + why : "the shadow twin's predictions are back"});
  return out;
}

int Detector::standing() const {
  int n = lost_ ? 1 : 0;
  for (const Channel& c : channels_) n += c.standing ? 1 : 0;
  for (const Channel& c : mean_channels_) n += c.standing ? 1 : 0;
  return n;
}

}  // namespace tt::monitor
