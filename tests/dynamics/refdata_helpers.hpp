#pragma once
// Reading the shared reference files into the twin's types (tests only).

#include <fstream>
#include <stdexcept>
#include <string>
#include <nlohmann/json.hpp>
#include "tt/dynamics/model.hpp"

namespace tt::dynamics::testing {

inline nlohmann::json load_refdata(const std::string& file) {
  const std::string path = std::string(TT_REFDATA_DIR) + "/" + file;
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  return nlohmann::json::parse(in);
}

inline Vec3 vec3(const nlohmann::json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

inline Mat3 mat3(const nlohmann::json& j) {
  Mat3 m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = j.at(r).at(c).get<double>();
  return m;
}

inline Quat quat_wxyz(const nlohmann::json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>(), j.at(3).get<double>()};
}

inline State state_from(const nlohmann::json& j) {
  State s{};
  s.t = j.at("t").get<double>();
  s.r_world = vec3(j.at("r"));
  s.q_world_platform = quat_wxyz(j.at("quat_wxyz"));
  s.v_world = vec3(j.at("v"));
  s.omega_body = vec3(j.at("omega_body"));
  return s;
}

/// The model of a refdata "params" block (d, D, k, m, c, Ib, gravity, and ka/ca for the servo).
inline Model model_from(const nlohmann::json& params, ActuatorKind kind) {
  Model m{};
  m.mechanism.d = params.at("d").get<double>();
  m.mechanism.D = params.at("D").get<double>();
  m.mechanism.k = params.at("k").get<double>();
  m.mechanism.spring_damping = params.at("c").get<double>();
  m.mechanism.platform.mass = params.at("m").get<double>();
  m.mechanism.platform.inertia_body = mat3(params.at("Ib"));
  m.gravity = params.at("gravity").get<bool>();
  m.actuator.kind = kind;
  if (kind == ActuatorKind::servo) {
    m.actuator.servo.k_a = params.at("ka").get<double>();
    m.actuator.servo.c_a = params.at("ca").get<double>();
  }
  return m;
}

}  // namespace tt::dynamics::testing
