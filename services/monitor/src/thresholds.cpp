#include "tt/monitor/thresholds.hpp"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace tt::monitor {
namespace {

using nlohmann::json;

json array_of(const Vec3& v) { return json::array({v[0], v[1], v[2]}); }

Vec3 vec3(const json& j, const std::string& what) {
  if (!j.is_array() || j.size() != 3) throw std::runtime_error(what + ": expected an array of 3 numbers");
  Vec3 v;
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number()) throw std::runtime_error(what + ": expected an array of 3 numbers");
    v[i] = j[i].get<double>();
  }
  return v;
}

}  // namespace

void ResidualStatistics::add(const Residual& r) {
  ++samples;
  worst_length = worst_length.cwiseMax(r.length.cwiseAbs());
  worst_force = worst_force.cwiseMax(r.force.cwiseAbs());
  sum_sq_length += r.length.cwiseAbs2();
  sum_sq_force += r.force.cwiseAbs2();
  if (r.position) {
    ++position_samples;
    worst_position = std::max(worst_position, *r.position);
  }
}

Vec3 ResidualStatistics::rms_length() const {
  return samples ? Vec3((sum_sq_length / static_cast<double>(samples)).cwiseSqrt()) : Vec3::Zero();
}
Vec3 ResidualStatistics::rms_force() const {
  return samples ? Vec3((sum_sq_force / static_cast<double>(samples)).cwiseSqrt()) : Vec3::Zero();
}

namespace {

Bounds bounds_of(const ResidualStatistics& healthy, double margin) {
  Bounds b;
  b.length = margin * healthy.worst_length;
  b.force = margin * healthy.worst_force;
  b.position = healthy.position_samples >= kMinimumLearningSamples ? margin * healthy.worst_position : 0.0;
  return b;
}

json statistics_json(const ResidualStatistics& l) {
  return {{"samples", l.samples},
          {"position_samples", l.position_samples},
          {"worst_length", array_of(l.worst_length)},
          {"worst_force", array_of(l.worst_force)},
          {"worst_position", l.worst_position},
          {"rms_length", array_of(l.rms_length())},
          {"rms_force", array_of(l.rms_force())}};
}

ResidualStatistics statistics_from(const json& l, const std::string& what) {
  ResidualStatistics s;
  s.samples = l.value("samples", std::uint64_t{0});
  s.position_samples = l.value("position_samples", std::uint64_t{0});
  if (l.contains("worst_length")) s.worst_length = vec3(l["worst_length"], what + ".worst_length");
  if (l.contains("worst_force")) s.worst_force = vec3(l["worst_force"], what + ".worst_force");
  s.worst_position = l.value("worst_position", 0.0);
  return s;
}

json bounds_json(const Bounds& b) {
  return {{"length", array_of(b.length)}, {"force", array_of(b.force)}, {"position", b.position}};
}

Bounds bounds_from(const json& j, const std::string& what) {
  Bounds b;
  b.length = vec3(j.at("length"), what + ".length");
  b.force = vec3(j.at("force"), what + ".force");
  b.position = j.at("position").get<double>();
  const auto positive = [](const Vec3& v) { return v.allFinite() && (v.array() > 0).all(); };
  if (!positive(b.length)) throw std::runtime_error(what + ".length: every threshold must be finite and > 0");
  if (!positive(b.force)) throw std::runtime_error(what + ".force: every threshold must be finite and > 0");
  if (!(b.position >= 0) || !std::isfinite(b.position))
    throw std::runtime_error(what + ".position: must be finite and >= 0 (0: not checked)");
  return b;
}

}  // namespace

Thresholds learn_thresholds(const HealthyRun& healthy, double margin, int persistence, double length_resolution) {
  if (!(length_resolution >= 0) || !std::isfinite(length_resolution))
    throw std::invalid_argument("the length resolution must be finite and >= 0");
  if (healthy.moving.samples < kMinimumLearningSamples)
    throw std::invalid_argument("a healthy run of " + std::to_string(healthy.moving.samples) +
                                " paired samples in motion is too short to learn from (at least " +
                                std::to_string(kMinimumLearningSamples) + ")");
  if (!(margin >= 1.0) || !std::isfinite(margin)) throw std::invalid_argument("margin must be >= 1");
  if (persistence < 1) throw std::invalid_argument("persistence must be >= 1");
  Thresholds t;
  t.moving = bounds_of(healthy.moving, margin);
  t.rest = healthy.rest.samples >= kMinimumLearningSamples ? bounds_of(healthy.rest, margin) : t.moving;
  if (healthy.rest.samples >= kMinimumLearningSamples && t.rest.position == 0.0) t.rest.position = t.moving.position;
  // A channel no healthy sample moved (a noise-free rig at rest) would alarm on rounding: its rest bound is the
  // moving one.
  for (int i = 0; i < 3; ++i) {
    if (!(t.rest.length[i] > 0)) t.rest.length[i] = t.moving.length[i];
    if (!(t.rest.force[i] > 0)) t.rest.force[i] = t.moving.force[i];
  }
  if (healthy.mean_window > 0 && healthy.moving_mean.samples >= kMinimumLearningSamples) {
    t.mean_window = healthy.mean_window;
    t.mean_persistence = std::max(1, healthy.mean_window / 5);
    t.moving_mean = bounds_of(healthy.moving_mean, margin);
    t.rest_mean = healthy.rest_mean.samples >= kMinimumLearningSamples ? bounds_of(healthy.rest_mean, margin) : t.moving_mean;
    for (int i = 0; i < 3; ++i) {
      if (!(t.rest_mean.length[i] > 0)) t.rest_mean.length[i] = t.moving_mean.length[i];
      if (!(t.rest_mean.force[i] > 0)) t.rest_mean.force[i] = t.moving_mean.force[i];
    }
  }
  const double floor = margin * 2.0 * length_resolution;
  for (Bounds* b : {&t.moving, &t.rest, &t.moving_mean, &t.rest_mean}) b->length = b->length.cwiseMax(Vec3::Constant(floor));
  t.persistence = persistence;
  t.margin = margin;
  t.learned_moving = healthy.moving;
  t.learned_rest = healthy.rest;
  t.learned_moving_mean = healthy.moving_mean;
  t.learned_rest_mean = healthy.rest_mean;
  return t;
}

Thresholds load_thresholds(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("thresholds " + path.string() + ": cannot be read");
  try {
    const json j = json::parse(in);
    Thresholds t;
    t.moving = bounds_from(j.at("moving"), "moving");
    t.rest = bounds_from(j.at("rest"), "rest");
    t.mean_window = j.value("mean_window", 0);
    if (t.mean_window < 0) throw std::runtime_error("mean_window: must be >= 0 (0: means not checked)");
    if (t.mean_window > 0) {
      t.mean_persistence = j.at("mean_persistence").get<int>();
      if (t.mean_persistence < 1) throw std::runtime_error("mean_persistence: must be >= 1");
      t.moving_mean = bounds_from(j.at("moving_mean"), "moving_mean");
      t.rest_mean = bounds_from(j.at("rest_mean"), "rest_mean");
    }
    t.persistence = j.at("persistence").get<int>();
    t.margin = j.value("margin", 0.0);
    if (j.contains("learned")) {
      if (j["learned"].contains("moving")) t.learned_moving = statistics_from(j["learned"]["moving"], "learned.moving");
      if (j["learned"].contains("rest")) t.learned_rest = statistics_from(j["learned"]["rest"], "learned.rest");
      if (j["learned"].contains("moving_mean"))
        t.learned_moving_mean = statistics_from(j["learned"]["moving_mean"], "learned.moving_mean");
      if (j["learned"].contains("rest_mean")) t.learned_rest_mean = statistics_from(j["learned"]["rest_mean"], "learned.rest_mean");
    }
    if (t.persistence < 1) throw std::runtime_error("persistence: must be >= 1");
    return t;
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("thresholds " + path.string() + ": " + e.what());
  } catch (const json::exception& e) {
    throw std::runtime_error("thresholds " + path.string() + ": " + e.what());
  }
}

void save_thresholds(const std::filesystem::path& path, const Thresholds& t, const std::string& description) {
  json j = {{"description", description},
            {"units", "length and position [m], force [N]"},
            {"moving", bounds_json(t.moving)},
            {"rest", bounds_json(t.rest)},
            {"persistence", t.persistence},
            {"margin", t.margin},
            {"mean_window", t.mean_window},
            {"learned",
             {{"moving", statistics_json(t.learned_moving)},
              {"rest", statistics_json(t.learned_rest)},
              {"moving_mean", statistics_json(t.learned_moving_mean)},
              {"rest_mean", statistics_json(t.learned_rest_mean)}}}};
  if (t.mean_window > 0) {
    j["mean_persistence"] = t.mean_persistence;
    j["moving_mean"] = bounds_json(t.moving_mean);
    j["rest_mean"] = bounds_json(t.rest_mean);
  }
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << j.dump(2) << '\n';
    if (!out) throw std::runtime_error("thresholds " + tmp.string() + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("thresholds " + path.string() + ": " + ec.message());
}

}  // namespace tt::monitor
