#include "tt/core/mechanism_file.hpp"

#include <cmath>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <nlohmann/json.hpp>

namespace tt {
namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::invalid_argument(path + ": " + what);
}

const json& member(const json& object, const std::string& path, const char* name) {
  const auto it = object.find(name);
  if (it == object.end()) fail(path + "." + name, "missing");
  return *it;
}

double number(const json& value, const std::string& path) {
  if (!value.is_number()) fail(path, "must be a number");
  return value.get<double>();  // range is checked by validate(), which names the same path
}

double number_member(const json& object, const std::string& path, const char* name) {
  return number(member(object, path, name), path + "." + name);
}

const json& checked_object(const json& value, const std::string& here, std::initializer_list<const char*> known) {
  if (!value.is_object()) fail(here, "must be an object");
  for (const auto& [key, unused] : value.items()) {
    bool found = false;
    for (const char* k : known) found = found || key == k;
    if (!found) fail(here + "." + key, "unknown field");
  }
  return value;
}

const json& object_member(const json& object, const std::string& path, const char* name,
                          std::initializer_list<const char*> known) {
  return checked_object(member(object, path, name), path + "." + name, known);
}

// Where the parser is in the document, so that a number the parser itself rejects (1e999 overflows a
// double: the only way a non-finite value can be written in JSON) is reported under its field's name.
class PathTracker {
 public:
  bool operator()(int /*depth*/, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start: frames_.push_back({false, {}, 0}); break;
      case json::parse_event_t::array_start: frames_.push_back({true, {}, 0}); break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!frames_.empty()) frames_.pop_back();
        advance();
        break;
      case json::parse_event_t::key: frames_.back().key = parsed.get<std::string>(); break;
      case json::parse_event_t::value: advance(); break;
    }
    return true;
  }

  [[nodiscard]] std::string path() const {
    std::string out;
    for (const Frame& f : frames_) {
      if (f.array) {
        out += "[" + std::to_string(f.index) + "]";
      } else if (!f.key.empty()) {
        out += (out.empty() ? "" : ".") + f.key;
      }
    }
    return out.empty() ? "mechanism file" : out;
  }

 private:
  struct Frame {
    bool array;
    std::string key;
    std::size_t index;
  };
  void advance() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
  }
  std::vector<Frame> frames_;
};

json parse_root(std::string_view json_text) {
  json root;
  PathTracker tracker;
  try {
    root = json::parse(json_text, std::ref(tracker));
  } catch (const json::out_of_range& e) {
    fail(tracker.path(), std::string("must be finite (") + e.what() + ")");
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("mechanism file: not valid JSON: ") + e.what());
  }
  if (!root.is_object()) fail("mechanism file", "must be a JSON object");
  return root;
}

Mechanism mechanism_of(const json& root) {
  const std::string m = "mechanism";
  const auto found = root.find(m);
  if (found == root.end()) fail(m, "missing");
  const json& mj = checked_object(*found, m,
                                  {"d", "D", "k", "spring_damping", "cable_tension_min", "condition_number_max",
                                   "actuator", "platform"});
  Mechanism out;
  out.d = number_member(mj, m, "d");
  out.D = number_member(mj, m, "D");
  out.k = number_member(mj, m, "k");
  out.spring_damping = number_member(mj, m, "spring_damping");
  out.cable_tension_min = number_member(mj, m, "cable_tension_min");
  out.condition_number_max = number_member(mj, m, "condition_number_max");

  const json& aj = object_member(mj, m, "actuator",
                                 {"length_min", "length_max", "force_min", "force_max", "speed_max",
                                  "acceleration_max"});
  const std::string a = m + ".actuator";
  out.actuator.length_min = number_member(aj, a, "length_min");
  out.actuator.length_max = number_member(aj, a, "length_max");
  out.actuator.force_min = number_member(aj, a, "force_min");
  out.actuator.force_max = number_member(aj, a, "force_max");
  out.actuator.speed_max = number_member(aj, a, "speed_max");
  out.actuator.acceleration_max = number_member(aj, a, "acceleration_max");

  const json& pj = object_member(mj, m, "platform", {"mass", "inertia_body"});
  const std::string p = m + ".platform";
  out.platform.mass = number_member(pj, p, "mass");
  const json& ij = member(pj, p, "inertia_body");
  const std::string ip = p + ".inertia_body";
  if (!ij.is_array() || ij.size() != 3) fail(ip, "must be a 3 x 3 array of rows");
  for (std::size_t r = 0; r < 3; ++r) {
    const std::string rp = ip + "[" + std::to_string(r) + "]";
    if (!ij[r].is_array() || ij[r].size() != 3) fail(rp, "must be an array of 3 numbers");
    for (std::size_t c = 0; c < 3; ++c) {
      out.platform.inertia_body(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) =
          number(ij[r][c], rp + "[" + std::to_string(c) + "]");
    }
  }
  validate(out);
  return out;
}

// An optional number field: absent keeps `value`.
void optional_number(const json& object, const std::string& path, const char* name, double& value) {
  const auto it = object.find(name);
  if (it != object.end()) value = number(*it, path + "." + name);
}

RigModel model_of(const json& root) {
  RigModel out;
  const auto found = root.find("model");
  if (found == root.end()) return out;
  const std::string m = "model";
  const json& mj = checked_object(*found, m, {"spring_stiffness_scale", "payload_mass", "actuator"});
  if (const auto it = mj.find("spring_stiffness_scale"); it != mj.end()) {
    const std::string sp = m + ".spring_stiffness_scale";
    if (!it->is_array() || it->size() != 3) fail(sp, "must be an array of 3 numbers");
    for (std::size_t i = 0; i < 3; ++i) {
      const double v = number((*it)[i], sp + "[" + std::to_string(i) + "]");
      // 0 is a broken spring (the emulator's fault), which a rig file does not describe.
      if (!(v > 0) || !std::isfinite(v)) fail(sp + "[" + std::to_string(i) + "]", "must be finite and > 0");
      out.spring_stiffness_scale[static_cast<Eigen::Index>(i)] = v;
    }
  }
  optional_number(mj, m, "payload_mass", out.payload_mass);
  if (!(out.payload_mass >= 0) || !std::isfinite(out.payload_mass)) fail(m + ".payload_mass", "must be finite and >= 0");
  if (const auto it = mj.find("actuator"); it != mj.end()) {
    const std::string a = m + ".actuator";
    const json& aj = checked_object(*it, a, {"kind", "rigid", "servo", "hydraulic"});
    ActuatorParams p;
    const json& kind = member(aj, a, "kind");
    if (!kind.is_string()) fail(a + ".kind", "must be \"rigid\", \"servo\" or \"hydraulic\"");
    try {
      p.kind = actuator_kind_from_string(kind.get<std::string>());
    } catch (const std::invalid_argument&) {
      fail(a + ".kind", "must be \"rigid\", \"servo\" or \"hydraulic\"");
    }
    if (const auto r = aj.find("rigid"); r != aj.end()) {
      const json& rj = checked_object(*r, a + ".rigid", {"baumgarte_beta"});
      optional_number(rj, a + ".rigid", "baumgarte_beta", p.rigid.baumgarte_beta);
    }
    if (const auto sv = aj.find("servo"); sv != aj.end()) {
      const json& sj = checked_object(*sv, a + ".servo", {"k_a", "c_a"});
      optional_number(sj, a + ".servo", "k_a", p.servo.k_a);
      optional_number(sj, a + ".servo", "c_a", p.servo.c_a);
    }
    if (const auto hy = aj.find("hydraulic"); hy != aj.end()) {
      const std::string hp = a + ".hydraulic";
      HydraulicParams& h = p.hydraulic;
      const std::initializer_list<std::pair<const char*, double*>> fields = {
          {"bore_diameter", &h.bore_diameter},         {"rod_diameter", &h.rod_diameter},
          {"dead_volume", &h.dead_volume},             {"bulk_modulus", &h.bulk_modulus},
          {"supply_pressure", &h.supply_pressure},     {"tank_pressure", &h.tank_pressure},
          {"no_load_speed", &h.no_load_speed},         {"spool_time_constant", &h.spool_time_constant},
          {"position_gain", &h.position_gain},         {"feedforward_gain", &h.feedforward_gain},
          {"viscous_friction", &h.viscous_friction},   {"coulomb_friction", &h.coulomb_friction},
          {"coulomb_speed", &h.coulomb_speed},         {"pressure_smoothing", &h.pressure_smoothing},
          {"stop_stiffness", &h.stop_stiffness},       {"stop_damping", &h.stop_damping}};
      if (!hy->is_object()) fail(hp, "must be an object");
      for (const auto& [key, unused] : hy->items()) {
        bool known = false;
        for (const auto& [name, target] : fields) known = known || key == name;
        if (!known) fail(hp + "." + key, "unknown field");
      }
      for (const auto& [name, target] : fields) optional_number(*hy, hp, name, *target);
    }
    try {
      validate(p);
    } catch (const std::invalid_argument& e) {
      fail(m, e.what());
    }
    out.actuator = p;
  }
  return out;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("mechanism file " + path.string() + ": cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

Mechanism mechanism_from_json(std::string_view json_text) { return mechanism_of(parse_root(json_text)); }

RigFile rig_file_from_json(std::string_view json_text) {
  const json root = parse_root(json_text);
  return {mechanism_of(root), model_of(root)};
}

RigFile load_rig_file(const std::filesystem::path& path) {
  const std::string text = read_text(path);
  try {
    return rig_file_from_json(text);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("mechanism file " + path.string() + ": " + e.what());
  }
}

Mechanism load_mechanism(const std::filesystem::path& path) { return load_rig_file(path).mechanism; }

namespace {
nlohmann::ordered_json mechanism_json(const Mechanism& m) {
  json inertia = json::array();
  for (int r = 0; r < 3; ++r) {
    inertia.push_back({m.platform.inertia_body(r, 0), m.platform.inertia_body(r, 1), m.platform.inertia_body(r, 2)});
  }
  return {{"d", m.d},
        {"D", m.D},
        {"k", m.k},
        {"spring_damping", m.spring_damping},
        {"cable_tension_min", m.cable_tension_min},
        {"condition_number_max", m.condition_number_max},
        {"actuator",
         {{"length_min", m.actuator.length_min},
          {"length_max", m.actuator.length_max},
          {"force_min", m.actuator.force_min},
          {"force_max", m.actuator.force_max},
          {"speed_max", m.actuator.speed_max},
          {"acceleration_max", m.actuator.acceleration_max}}},
        {"platform", {{"mass", m.platform.mass}, {"inertia_body", inertia}}}};
}
}  // namespace

std::string mechanism_to_json(const Mechanism& m) {
  const nlohmann::ordered_json out = {{"mechanism", mechanism_json(m)}};
  return out.dump(2) + "\n";
}

std::string rig_file_to_json(const RigFile& rig, const std::string& description) {
  nlohmann::ordered_json out;
  if (!description.empty()) out["description"] = description;
  out["mechanism"] = mechanism_json(rig.mechanism);
  const RigModel& rm = rig.model;
  nlohmann::ordered_json model = {
      {"spring_stiffness_scale", {rm.spring_stiffness_scale[0], rm.spring_stiffness_scale[1], rm.spring_stiffness_scale[2]}},
      {"payload_mass", rm.payload_mass}};
  if (rm.actuator) {
    const ActuatorParams& a = *rm.actuator;
    const HydraulicParams& h = a.hydraulic;
    model["actuator"] = {
        {"kind", to_string(a.kind)},
        {"rigid", {{"baumgarte_beta", a.rigid.baumgarte_beta}}},
        {"servo", {{"k_a", a.servo.k_a}, {"c_a", a.servo.c_a}}},
        {"hydraulic",
         {{"bore_diameter", h.bore_diameter},         {"rod_diameter", h.rod_diameter},
          {"dead_volume", h.dead_volume},             {"bulk_modulus", h.bulk_modulus},
          {"supply_pressure", h.supply_pressure},     {"tank_pressure", h.tank_pressure},
          {"no_load_speed", h.no_load_speed},         {"spool_time_constant", h.spool_time_constant},
          {"position_gain", h.position_gain},         {"feedforward_gain", h.feedforward_gain},
          {"viscous_friction", h.viscous_friction},   {"coulomb_friction", h.coulomb_friction},
          {"coulomb_speed", h.coulomb_speed},         {"pressure_smoothing", h.pressure_smoothing},
          {"stop_stiffness", h.stop_stiffness},       {"stop_damping", h.stop_damping}}}};
  }
  out["model"] = model;
  return out.dump(2) + "\n";
}

}  // namespace tt
