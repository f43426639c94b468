#pragma once
// Access to the shared reference cases for the core tests. TT_REFDATA_DIR is a compile definition.

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "tt/core/mechanism.hpp"

namespace tt::test {

inline nlohmann::json load_refdata(const std::string& file) {
  const std::filesystem::path path = std::filesystem::path(TT_REFDATA_DIR) / file;
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read reference data " + path.string());
  return nlohmann::json::parse(in);
}

inline Vec3 vec3(const nlohmann::json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

inline Mat3 mat3(const nlohmann::json& rows) {
  Mat3 m;
  for (int r = 0; r < 3; ++r) m.row(r) = vec3(rows.at(static_cast<std::size_t>(r))).transpose();
  return m;
}

/// The geometry a reference file was computed with (its conventions.params), everything else paper defaults.
inline Mechanism refdata_mechanism(const nlohmann::json& file) {
  Mechanism m = paper_mechanism();
  const auto& p = file.at("conventions").at("params");
  m.d = p.at("d").get<double>();
  m.D = p.at("D").get<double>();
  m.k = p.at("k").get<double>();
  return m;
}

}  // namespace tt::test
