#include "tt/launch/deployment.hpp"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "json_fields.hpp"

namespace tt::launch {
namespace detail {

using nlohmann::json;

void fail(const std::filesystem::path& file, const std::string& field, const std::string& what) {
  throw std::invalid_argument(file.string() + ": " + field + ": " + what);
}

json read_json_object(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file.string() + ": cannot be read");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error& e) {
    throw std::invalid_argument(file.string() + ": not valid JSON: " + e.what());
  } catch (const json::out_of_range& e) {  // a number beyond double, e.g. 1e999
    throw std::invalid_argument(file.string() + ": a number out of range (not finite): " + e.what());
  }
  if (!j.is_object()) fail(file, "(top level)", "must be an object");
  return j;
}

std::string required_string(const std::filesystem::path& file, const json& object, const std::string& key,
                            const std::string& where) {
  if (!object.contains(key)) fail(file, where + key, "missing");
  if (!object[key].is_string() || object[key].get<std::string>().empty())
    fail(file, where + key, "must be a non-empty string");
  return object[key].get<std::string>();
}

ProcessSpec parse_process(const std::filesystem::path& file, const json& j, const std::string& where) {
  if (!j.is_object()) fail(file, where, "must be an object");
  ProcessSpec spec;
  spec.name = required_string(file, j, "name", where + ".");
  spec.executable = j.contains("executable") ? required_string(file, j, "executable", where + ".") : spec.name;
  if (j.contains("args")) {
    if (!j["args"].is_array()) fail(file, where + ".args", "must be an array of strings");
    for (std::size_t i = 0; i < j["args"].size(); ++i) {
      const json& a = j["args"][i];
      if (a.is_string()) spec.args.push_back(a.get<std::string>());
      else if (a.is_number()) spec.args.push_back(a.dump());
      else fail(file, where + ".args[" + std::to_string(i) + "]", "must be a string or a number");
    }
  }
  if (j.contains("env")) {
    if (!j["env"].is_object()) fail(file, where + ".env", "must be an object of strings");
    for (const auto& [key, value] : j["env"].items()) {
      if (!value.is_string()) fail(file, where + ".env." + key, "must be a string");
      spec.env[key] = value.get<std::string>();
    }
  }
  if (j.contains("task")) {
    if (!j["task"].is_boolean()) fail(file, where + ".task", "must be true or false");
    spec.task = j["task"].get<bool>();
  }
  if (j.contains("start_delay_s")) {
    const json& delay = j["start_delay_s"];
    // An upper bound catches a value meant in milliseconds; an hour is longer than any start-up race.
    if (!delay.is_number() || !std::isfinite(delay.get<double>()) || delay.get<double>() < 0.0 ||
        delay.get<double>() > 3600.0)
      fail(file, where + ".start_delay_s", "must be a number of seconds in 0..3600");
    spec.start_delay_s = delay.get<double>();
  }
  return spec;
}

std::filesystem::path relative_to(const std::filesystem::path& file, const std::string& path) {
  const std::filesystem::path p(path);
  return p.is_absolute() ? p : std::filesystem::absolute(file.parent_path() / p);
}

}  // namespace detail

namespace {
using nlohmann::json;
using detail::fail;
using detail::parse_process;
using detail::relative_to;
using detail::required_string;
}  // namespace

Deployment load_deployment(const std::filesystem::path& file) {
  const json j = detail::read_json_object(file);
  Deployment d;
  d.name = j.value("name", file.stem().string());
  d.profile_file = relative_to(file, required_string(file, j, "profile_file", ""));
  if (!std::filesystem::exists(d.profile_file)) fail(file, "profile_file", d.profile_file.string() + " does not exist");
  d.profile = required_string(file, j, "profile", "");
  if (!j.contains("domain_id") || !j["domain_id"].is_number_integer()) fail(file, "domain_id", "missing or not an integer");
  d.domain_id = j["domain_id"].get<int>();
  if (d.domain_id < 0 || d.domain_id > 232) fail(file, "domain_id", "must be in 0..232");
  d.time_base = j.value("time_base", std::string("wall"));
  if (d.time_base != "wall" && d.time_base != "sim") fail(file, "time_base", "must be \"wall\" or \"sim\"");
  if (j.contains("mechanism")) {
    d.mechanism_file = relative_to(file, required_string(file, j, "mechanism", ""));
    if (!std::filesystem::exists(d.mechanism_file)) fail(file, "mechanism", d.mechanism_file.string() + " does not exist");
  }

  // The rig section is optional: in a multi-host installation only the rig computer carries it, and the
  // control and operator hosts' deployments list their processes only. A file with neither would start
  // nothing, which is a mistake in the file, not a deployment.
  if (j.contains("rig")) {
    const json& rig = j["rig"];
    if (!rig.is_object()) fail(file, "rig", "must be an object");
    d.rig_backend = required_string(file, rig, "backend", "rig.");
    if (d.rig_backend != "twin" && d.rig_backend != "bridge") fail(file, "rig.backend", "must be \"twin\" or \"bridge\"");
    if (!rig.contains("processes") || !rig["processes"].is_array() || rig["processes"].empty())
      fail(file, "rig.processes", "missing or empty");
    for (std::size_t i = 0; i < rig["processes"].size(); ++i)
      d.processes.push_back(parse_process(file, rig["processes"][i], "rig.processes[" + std::to_string(i) + "]"));
  }

  if (j.contains("processes")) {
    if (!j["processes"].is_array()) fail(file, "processes", "must be an array");
    for (std::size_t i = 0; i < j["processes"].size(); ++i)
      d.processes.push_back(parse_process(file, j["processes"][i], "processes[" + std::to_string(i) + "]"));
  }
  if (d.processes.empty())
    fail(file, "rig, processes", "neither is given (or both are empty): the deployment would start nothing");
  for (std::size_t a = 0; a < d.processes.size(); ++a)
    for (std::size_t b = a + 1; b < d.processes.size(); ++b)
      if (d.processes[a].name == d.processes[b].name)
        fail(file, "processes", "the name \"" + d.processes[a].name + "\" is used twice");
  return d;
}

bool is_installation_file(const std::filesystem::path& file) {
  const json j = detail::read_json_object(file);
  return j.contains("hosts") && j["hosts"].is_array();
}

}  // namespace tt::launch
