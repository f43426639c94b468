#include "tt/dynamics/scenario.hpp"

#include <cmath>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>
#include <stdexcept>
#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>
#include "tt/core/trajectory.hpp"

namespace tt::dynamics {

namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::invalid_argument(path + ": " + what);
}

// Built by append: GCC 12 warns falsely (-Wrestrict) on "'" + s + "'".
std::string quoted(const std::string& s) {
  std::string q;
  q.reserve(s.size() + 2);
  q.push_back('\'');
  q.append(s);
  q.push_back('\'');
  return q;
}

void only_members(const json& j, const std::string& path, std::initializer_list<const char*> allowed) {
  if (!j.is_object()) fail(path, "must be an object");
  const std::set<std::string> names(allowed.begin(), allowed.end());
  for (const auto& [key, value] : j.items())
    if (names.count(key) == 0) fail(path + "." + key, "unknown member");
}

double number(const json& j, const std::string& path) {
  if (!j.is_number()) fail(path, "must be a number");
  const double x = j.get<double>();
  if (!std::isfinite(x)) fail(path, "must be finite");
  return x;
}

double positive_number(const json& j, const std::string& path) {
  const double x = number(j, path);
  if (x <= 0.0) fail(path, "must be > 0");
  return x;
}

Vec3 vec3(const json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 3) fail(path, "must be an array of 3 numbers");
  return {number(j[0], path + "[0]"), number(j[1], path + "[1]"), number(j[2], path + "[2]")};
}

Mat3 mat3(const json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 3) fail(path, "must be a 3x3 array of arrays");
  Mat3 m;
  for (int r = 0; r < 3; ++r) m.row(r) = vec3(j[static_cast<std::size_t>(r)], path + "[" + std::to_string(r) + "]");
  return m;
}

// Reads member `key` of object j into `out` when present.
template <typename F>
void optional_member(const json& j, const char* key, const std::string& path, F&& read) {
  if (const auto it = j.find(key); it != j.end()) read(*it, path + "." + key);
}

void parse_mechanism(const json& j, const std::string& path, Mechanism& m) {
  only_members(j, path, {"d", "D", "k", "cable_tension_min", "length_min", "length_max"});
  optional_member(j, "d", path, [&](const json& v, const std::string& p) { m.d = positive_number(v, p); });
  optional_member(j, "D", path, [&](const json& v, const std::string& p) { m.D = positive_number(v, p); });
  optional_member(j, "k", path, [&](const json& v, const std::string& p) { m.k = positive_number(v, p); });
  optional_member(j, "cable_tension_min", path,
                  [&](const json& v, const std::string& p) { m.cable_tension_min = number(v, p); });
  optional_member(j, "length_min", path,
                  [&](const json& v, const std::string& p) { m.actuator.length_min = positive_number(v, p); });
  optional_member(j, "length_max", path,
                  [&](const json& v, const std::string& p) { m.actuator.length_max = positive_number(v, p); });
}

void parse_platform(const json& j, const std::string& path, Model& model) {
  only_members(j, path, {"mass", "inertia_body", "payload_mass"});
  auto& platform = model.mechanism.platform;
  bool inertia_given = false;
  optional_member(j, "mass", path, [&](const json& v, const std::string& p) { platform.mass = positive_number(v, p); });
  optional_member(j, "inertia_body", path, [&](const json& v, const std::string& p) {
    platform.inertia_body = mat3(v, p);
    inertia_given = true;
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(platform.inertia_body);
    if (!platform.inertia_body.isApprox(platform.inertia_body.transpose()) || eig.eigenvalues().minCoeff() <= 0.0)
      fail(p, "must be symmetric positive definite");
  });
  optional_member(j, "payload_mass", path, [&](const json& v, const std::string& p) {
    model.payload_mass = number(v, p);
    if (model.payload_mass < 0.0) fail(p, "must be >= 0");
  });
  // A mass without an inertia scales the uniform equilateral plate of the mechanism's d.
  if (!inertia_given) {
    const double md2 = platform.mass * model.mechanism.d * model.mechanism.d;
    platform.inertia_body = Vec3(md2 / 8.0, md2 / 8.0, md2 / 4.0).asDiagonal();
  }
}

void parse_actuator(const json& j, const std::string& path, ActuatorParams& a) {
  if (!j.is_object()) fail(path, "must be an object");
  const auto model_it = j.find("model");
  if (model_it == j.end() || !model_it->is_string()) fail(path + ".model", "must be \"rigid\", \"servo\" or \"hydraulic\"");
  try {
    a.kind = actuator_kind_from_string(model_it->get<std::string>());
  } catch (const std::invalid_argument&) {
    fail(path + ".model", quoted(model_it->get<std::string>()).append(" is not one of rigid, servo, hydraulic"));
  }
  auto num = [&](const char* key, double& out) {
    optional_member(j, key, path, [&](const json& v, const std::string& p) { out = number(v, p); });
  };
  switch (a.kind) {
    case ActuatorKind::rigid:
      only_members(j, path, {"model", "baumgarte_beta"});
      num("baumgarte_beta", a.rigid.baumgarte_beta);
      break;
    case ActuatorKind::servo:
      only_members(j, path, {"model", "k_a", "c_a"});
      num("k_a", a.servo.k_a);
      num("c_a", a.servo.c_a);
      break;
    case ActuatorKind::hydraulic: {
      only_members(j, path,
                   {"model", "bore_diameter", "rod_diameter", "dead_volume", "bulk_modulus", "supply_pressure",
                    "tank_pressure", "no_load_speed", "spool_time_constant", "position_gain", "feedforward_gain",
                    "viscous_friction", "coulomb_friction", "coulomb_speed", "pressure_smoothing", "stop_stiffness",
                    "stop_damping"});
      auto& h = a.hydraulic;
      num("bore_diameter", h.bore_diameter);
      num("rod_diameter", h.rod_diameter);
      num("dead_volume", h.dead_volume);
      num("bulk_modulus", h.bulk_modulus);
      num("supply_pressure", h.supply_pressure);
      num("tank_pressure", h.tank_pressure);
      num("no_load_speed", h.no_load_speed);
      num("spool_time_constant", h.spool_time_constant);
      num("position_gain", h.position_gain);
      num("feedforward_gain", h.feedforward_gain);
      num("viscous_friction", h.viscous_friction);
      num("coulomb_friction", h.coulomb_friction);
      num("coulomb_speed", h.coulomb_speed);
      num("pressure_smoothing", h.pressure_smoothing);
      num("stop_stiffness", h.stop_stiffness);
      num("stop_damping", h.stop_damping);
      break;
    }
  }
}

TimedWrench parse_push(const json& j, const std::string& path) {
  only_members(j, path, {"force", "moment", "t_start", "t_end"});
  TimedWrench w{};
  optional_member(j, "force", path, [&](const json& v, const std::string& p) { w.wrench.force = vec3(v, p); });
  optional_member(j, "moment", path, [&](const json& v, const std::string& p) { w.wrench.moment = vec3(v, p); });
  if (!j.contains("t_start") || !j.contains("t_end")) fail(path, "needs t_start and t_end");
  w.window_start = number(j["t_start"], path + ".t_start");
  w.window_end = number(j["t_end"], path + ".t_end");
  if (w.window_end < w.window_start) fail(path + ".t_end", "must not be before t_start");
  return w;
}

void parse_integrator(const json& j, const std::string& path, IntegratorOptions& o) {
  only_members(j, path, {"relative_tolerance", "absolute_tolerance_position", "absolute_tolerance_velocity",
                         "absolute_tolerance_pressure", "max_step", "detect_slack"});
  auto num = [&](const char* key, double& out) {
    optional_member(j, key, path, [&](const json& v, const std::string& p) { out = positive_number(v, p); });
  };
  num("relative_tolerance", o.relative_tolerance);
  num("absolute_tolerance_position", o.absolute_tolerance_position);
  num("absolute_tolerance_velocity", o.absolute_tolerance_velocity);
  num("absolute_tolerance_pressure", o.absolute_tolerance_pressure);
  num("max_step", o.max_step);
  optional_member(j, "detect_slack", path, [&](const json& v, const std::string& p) {
    if (!v.is_boolean()) fail(p, "must be true or false");
    o.detect_slack = v.get<bool>();
  });
}

State parse_initial(const json& j, const std::string& path, const Model& model) {
  if (!j.is_object()) fail(path, "must be an object");
  if (j.contains("equilibrium_at")) {
    only_members(j, path, {"equilibrium_at"});
    const Vec3 r = vec3(j["equilibrium_at"], path + ".equilibrium_at");
    try {
      return equilibrium_state(model, r);
    } catch (const std::invalid_argument& e) {
      fail(path + ".equilibrium_at", e.what());
    }
  }
  only_members(j, path, {"r", "quat_wxyz", "v", "omega_body", "p_a", "p_b"});
  if (!j.contains("r")) fail(path, "needs \"r\" (or \"equilibrium_at\")");
  State s{};
  s.r_world = vec3(j["r"], path + ".r");
  optional_member(j, "quat_wxyz", path, [&](const json& v, const std::string& p) {
    if (!v.is_array() || v.size() != 4) fail(p, "must be an array of 4 numbers [w, x, y, z]");
    s.q_world_platform = Quat(number(v[0], p + "[0]"), number(v[1], p + "[1]"), number(v[2], p + "[2]"),
                              number(v[3], p + "[3]"));
    const double norm = s.q_world_platform.norm();
    if (std::abs(norm - 1.0) > 1e-6) fail(p, "must be a unit quaternion (|q| = " + std::to_string(norm) + ")");
    s.q_world_platform.normalize();
  });
  optional_member(j, "v", path, [&](const json& v, const std::string& p) { s.v_world = vec3(v, p); });
  optional_member(j, "omega_body", path, [&](const json& v, const std::string& p) { s.omega_body = vec3(v, p); });
  if (model.actuator.kind == ActuatorKind::hydraulic) {
    // Default: the chambers carry the unloaded equilibrium force k l at the start lengths.
    const Pose pose{s.r_world, s.q_world_platform.toRotationMatrix()};
    set_pressures_for_force(model, s, model.mechanism.k * actuator_lengths(model.mechanism, pose));
    optional_member(j, "p_a", path, [&](const json& v, const std::string& p) { s.pressure_a = vec3(v, p); });
    optional_member(j, "p_b", path, [&](const json& v, const std::string& p) { s.pressure_b = vec3(v, p); });
  } else if (j.contains("p_a") || j.contains("p_b")) {
    fail(path, "p_a and p_b are for the hydraulic model only");
  }
  return s;
}

CommandSchedule parse_commands(const json& j, const std::string& path, const Model& model) {
  if (!j.is_object()) fail(path, "must be an object");
  if (j.contains("trajectory")) {
    only_members(j, path, {"trajectory", "period", "length_scale"});
    const json& name = j["trajectory"];
    if (!name.is_string()) fail(path + ".trajectory", "must be \"eq31\" or \"eq32\"");
    double period = 1.0;
    double scale = 1.0;
    optional_member(j, "period", path, [&](const json& v, const std::string& p) { period = positive_number(v, p); });
    optional_member(j, "length_scale", path,
                    [&](const json& v, const std::string& p) { scale = positive_number(v, p); });
    if (name == "eq31")
      return ik_command_schedule(model.mechanism, [period](double t) { return paper_eq31(t, period); }, scale);
    if (name == "eq32")
      return ik_command_schedule(model.mechanism, [period](double t) { return paper_eq32(t, period); }, scale);
    fail(path + ".trajectory", quoted(name.get<std::string>()).append(" is not one of eq31, eq32"));
  }
  only_members(j, path, {"t", "l"});
  if (!j.contains("t") || !j.contains("l")) fail(path, "needs \"t\" and \"l\" (or \"trajectory\")");
  const json& t = j["t"];
  const json& l = j["l"];
  if (!t.is_array() || t.empty()) fail(path + ".t", "must be a non-empty array of times");
  if (!l.is_array() || l.size() != t.size())
    fail(path + ".l", "must be an array of as many length triples as there are times (" + std::to_string(t.size()) + ")");
  std::vector<double> times;
  std::vector<Vec3> lengths;
  for (std::size_t k = 0; k < t.size(); ++k) {
    times.push_back(number(t[k], path + ".t[" + std::to_string(k) + "]"));
    lengths.push_back(vec3(l[k], path + ".l[" + std::to_string(k) + "]"));
    if (k > 0 && times[k] < times[k - 1]) fail(path + ".t[" + std::to_string(k) + "]", "times must not decrease");
  }
  return CommandSchedule(std::move(times), std::move(lengths));
}

}  // namespace

Scenario parse_scenario(std::string_view json_text) {
  json j;
  try {
    j = json::parse(json_text);
  } catch (const json::parse_error& e) {
    fail("scenario", std::string("not valid JSON: ") + e.what());
  } catch (const json::out_of_range& e) {  // a number beyond double, e.g. 1e999
    fail("scenario", std::string("a number out of range (not finite): ") + e.what());
  }
  const std::string root = "scenario";
  only_members(j, root,
               {"description", "mechanism", "platform", "spring_damping", "actuator", "gravity",
                "gravity_acceleration", "payload_mass", "pushes", "initial", "commands", "duration", "output_every",
                "integrator"});
  Scenario s{};
  Model& m = s.model;
  optional_member(j, "mechanism", root, [&](const json& v, const std::string& p) { parse_mechanism(v, p, m.mechanism); });
  {
    // The plate inertia default follows the mechanism's d, so the platform is read after the mechanism.
    const json empty = json::object();
    parse_platform(j.contains("platform") ? j["platform"] : empty, root + ".platform", m);
  }
  optional_member(j, "spring_damping", root, [&](const json& v, const std::string& p) {
    m.mechanism.spring_damping = number(v, p);
    if (m.mechanism.spring_damping < 0.0) fail(p, "must be >= 0");
  });
  optional_member(j, "payload_mass", root, [&](const json& v, const std::string& p) {
    m.payload_mass = number(v, p);
    if (m.payload_mass < 0.0) fail(p, "must be >= 0");
  });
  if (!j.contains("actuator")) fail(root + ".actuator", "missing (an object with \"model\")");
  parse_actuator(j["actuator"], root + ".actuator", m.actuator);
  optional_member(j, "gravity", root, [&](const json& v, const std::string& p) {
    if (!v.is_boolean()) fail(p, "must be true or false");
    m.gravity = v.get<bool>();
  });
  optional_member(j, "gravity_acceleration", root,
                  [&](const json& v, const std::string& p) { m.gravity_acceleration = positive_number(v, p); });
  optional_member(j, "pushes", root, [&](const json& v, const std::string& p) {
    if (!v.is_array()) fail(p, "must be an array of {force, moment, t_start, t_end}");
    for (std::size_t k = 0; k < v.size(); ++k) m.pushes.push_back(parse_push(v[k], p + "[" + std::to_string(k) + "]"));
  });
  optional_member(j, "integrator", root, [&](const json& v, const std::string& p) { parse_integrator(v, p, m.integrator); });
  try {
    validate(m);
  } catch (const std::invalid_argument& e) {
    fail(root, e.what());
  }
  if (!j.contains("initial")) fail(root + ".initial", "missing ({r, quat_wxyz, v, omega_body} or {equilibrium_at})");
  s.initial = parse_initial(j["initial"], root + ".initial", m);
  if (!j.contains("commands")) fail(root + ".commands", "missing ({t, l} or {trajectory, period})");
  s.commands = parse_commands(j["commands"], root + ".commands", m);
  if (!j.contains("duration")) fail(root + ".duration", "missing");
  s.duration = positive_number(j["duration"], root + ".duration");
  optional_member(j, "output_every", root,
                  [&](const json& v, const std::string& p) { s.output_every = positive_number(v, p); });
  if (s.duration / s.output_every > 1e8) fail(root + ".output_every", "gives more than 1e8 output lines");
  return s;
}

Scenario load_scenario(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path.string() + ": cannot open");
  std::stringstream text;
  text << in.rdbuf();
  try {
    return parse_scenario(text.str());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path.string() + ": " + e.what());
  }
}

std::string sample_to_json_line(const Model& model, const Sample& s) {
  using ordered = nlohmann::ordered_json;  // keeps "t" first, as a reader of the lines expects
  auto arr = [](const Vec3& v) { return ordered::array({v.x(), v.y(), v.z()}); };
  ordered j;
  j["t"] = s.t;
  j["r"] = arr(s.r_world);
  const Quat& q = s.q_world_platform;
  j["quat_wxyz"] = ordered::array({q.w(), q.x(), q.y(), q.z()});
  j["euler_zyx"] = arr(s.euler_zyx);
  j["v"] = arr(s.v_world);
  j["omega_body"] = arr(s.omega_body);
  j["l"] = arr(s.length);
  j["f"] = arr(s.force);
  j["tension"] = arr(s.tension);
  j["energy"] = s.energy;
  j["l_cmd"] = arr(s.command.length);
  const double t_min = model.mechanism.cable_tension_min;
  j["slack"] = ordered::array({s.tension[0] <= t_min, s.tension[1] <= t_min, s.tension[2] <= t_min});
  if (model.actuator.kind == ActuatorKind::hydraulic) {
    j["p_a"] = arr(s.pressure_a);
    j["p_b"] = arr(s.pressure_b);
  }
  return j.dump(-1, ' ', false, ordered::error_handler_t::replace);
}

}  // namespace tt::dynamics
