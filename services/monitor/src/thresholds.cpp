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

Thresholds learn_thresholds(const ResidualStatistics& healthy, double margin, int persistence) {
  if (healthy.samples < kMinimumLearningSamples)
    throw std::invalid_argument("a healthy run of " + std::to_string(healthy.samples) + " paired samples is too short to learn from (at least " +
                                std::to_string(kMinimumLearningSamples) + ")");
  if (!(margin >= 1.0) || !std::isfinite(margin)) throw std::invalid_argument("margin must be >= 1");
  if (persistence < 1) throw std::invalid_argument("persistence must be >= 1");
  Thresholds t;
  t.length = margin * healthy.worst_length;
  t.force = margin * healthy.worst_force;
  t.position = healthy.position_samples >= kMinimumLearningSamples ? margin * healthy.worst_position : 0.0;
  t.persistence = persistence;
  t.margin = margin;
  t.learned = healthy;
  return t;
}

Thresholds load_thresholds(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("thresholds " + path.string() + ": cannot be read");
  try {
    const json j = json::parse(in);
    Thresholds t;
    t.length = vec3(j.at("length"), "length");
    t.force = vec3(j.at("force"), "force");
    t.position = j.at("position").get<double>();
    t.persistence = j.at("persistence").get<int>();
    t.margin = j.value("margin", 0.0);
    if (j.contains("learned")) {
      const json& l = j["learned"];
      t.learned.samples = l.value("samples", std::uint64_t{0});
      t.learned.position_samples = l.value("position_samples", std::uint64_t{0});
      if (l.contains("worst_length")) t.learned.worst_length = vec3(l["worst_length"], "learned.worst_length");
      if (l.contains("worst_force")) t.learned.worst_force = vec3(l["worst_force"], "learned.worst_force");
      t.learned.worst_position = l.value("worst_position", 0.0);
    }
    const auto positive = [](const Vec3& v) { return v.allFinite() && (v.array() > 0).all(); };
    if (!positive(t.length)) throw std::runtime_error("length: every threshold must be finite and > 0");
    if (!positive(t.force)) throw std::runtime_error("force: every threshold must be finite and > 0");
    if (!(t.position >= 0) || !std::isfinite(t.position)) throw std::runtime_error("position: must be finite and >= 0 (0: not checked)");
    if (t.persistence < 1) throw std::runtime_error("persistence: must be >= 1");
    return t;
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("thresholds " + path.string() + ": " + e.what());
  } catch (const json::exception& e) {
    throw std::runtime_error("thresholds " + path.string() + ": " + e.what());
  }
}

void save_thresholds(const std::filesystem::path& path, const Thresholds& t, const std::string& description) {
  const ResidualStatistics& l = t.learned;
  json j = {{"description", description},
            {"units", "length and position [m], force [N]"},
            {"length", array_of(t.length)},
            {"force", array_of(t.force)},
            {"position", t.position},
            {"persistence", t.persistence},
            {"margin", t.margin},
            {"learned",
             {{"samples", l.samples},
              {"position_samples", l.position_samples},
              {"worst_length", array_of(l.worst_length)},
              {"worst_force", array_of(l.worst_force)},
              {"worst_position", l.worst_position},
              {"rms_length", array_of(l.rms_length())},
              {"rms_force", array_of(l.rms_force())}}}};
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
