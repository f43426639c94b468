// `ttctl kinematics`: offline kinematics and statics as a JSON-lines filter (DESIGN.md §8).
//
// Each stdin line is one request, answered by exactly one stdout line, in order, flushed, so a script can
// talk to it through a pipe:
//   {"op":"ik","r":[x,y,z]}            {"op":"fk","l":[l0,l1,l2]}
// optional members: "load": {"force":[..],"moment":[..]} (loaded statics, either part may be left out),
// "mechanism": {"d":..,"D":..,"k":..} (overrides the geometry for this line only), "id": anything (echoed).
// Answer: {"ok":true,"r":..,"euler_zyx":[psi,theta,phi],"l":..,"f":..,"tension":..,"within_limits":bool,
//          "violations":[..]}; a pose outside the limits is still answered, and flagged.
// Anything that cannot be served answers {"ok":false,"error":"..."} and the next line is read.

#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "subcommand.hpp"
#include "tt/core/kinematics.hpp"
#include "tt/core/mechanism_file.hpp"
#include "tt/core/statics.hpp"
#include "tt/core/workspace.hpp"

namespace tt::ttctl {
namespace {

using nlohmann::json;
using ordered = nlohmann::ordered_json;

constexpr const char* kUsage = R"(usage: ttctl kinematics [--mechanism FILE]

Reads JSON lines on stdin and writes one JSON line per input line on stdout (SI units, base frame).
  {"op":"ik","r":[x,y,z]}          centroid -> lengths, forces, tensions (closed form, PHYSICS.md §2)
  {"op":"fk","l":[l0,l1,l2]}       lengths -> centroid by trilateration (upper solution)
optional: "load":{"force":[Fx,Fy,Fz],"moment":[Mx,My,Mz]}  loaded statics (PHYSICS.md §4)
          "mechanism":{"d":..,"D":..,"k":..}               geometry for this line only
          "id":...                                         echoed in the answer
answer:   {"ok":true,"r":..,"euler_zyx":[psi,theta,phi],"l":..,"f":..,"tension":..,
           "within_limits":true|false,"violations":[..]}
          {"ok":false,"error":"..."} for a line that cannot be served; the next line is read.
f is the compressive actuator force [N], tension the top-cable tensions [N], angles [rad] (ZYX).

options:
  --mechanism FILE   mechanism file (deploy/mechanism/paper_rig.json format); default: the paper's rig
  -h, --help         this text
)";

// A request the tool cannot serve; the message becomes the "error" of the answer.
struct Refusal : std::runtime_error {
  using std::runtime_error::runtime_error;
};

Vec3 vec3_member(const json& request, const char* name, const std::string& where) {
  const auto it = request.find(name);
  if (it == request.end()) throw Refusal(where + name + ": missing");
  if (!it->is_array() || it->size() != 3) throw Refusal(where + name + ": must be an array of 3 numbers");
  Vec3 out;
  for (std::size_t i = 0; i < 3; ++i) {
    const json& v = (*it)[i];
    if (!v.is_number()) throw Refusal(where + name + "[" + std::to_string(i) + "]: must be a number");
    out(static_cast<Eigen::Index>(i)) = v.get<double>();
    if (!std::isfinite(out(static_cast<Eigen::Index>(i)))) {
      throw Refusal(where + name + "[" + std::to_string(i) + "]: must be finite");
    }
  }
  return out;
}

void only_known(const json& object, const std::string& where, std::initializer_list<const char*> known) {
  for (const auto& [key, unused] : object.items()) {
    bool found = false;
    for (const char* k : known) found = found || key == k;
    if (!found) throw Refusal(where + key + ": unknown field");
  }
}

Mechanism mechanism_for(const json& request, const Mechanism& configured) {
  const auto it = request.find("mechanism");
  if (it == request.end()) return configured;
  if (!it->is_object()) throw Refusal("mechanism: must be an object");
  only_known(*it, "mechanism.", {"d", "D", "k"});
  Mechanism m = configured;
  for (const auto& [name, field] : {std::pair{"d", &m.d}, std::pair{"D", &m.D}, std::pair{"k", &m.k}}) {
    const auto v = it->find(name);
    if (v == it->end()) continue;
    if (!v->is_number()) throw Refusal(std::string("mechanism.") + name + ": must be a number");
    *field = v->get<double>();
  }
  try {
    validate(m);
  } catch (const std::invalid_argument& e) {
    throw Refusal(e.what());
  }
  return m;
}

std::optional<Wrench> load_for(const json& request) {
  const auto it = request.find("load");
  if (it == request.end()) return std::nullopt;
  if (!it->is_object()) throw Refusal("load: must be an object");
  only_known(*it, "load.", {"force", "moment"});
  Wrench load;
  if (it->contains("force")) load.force = vec3_member(*it, "force", "load.");
  if (it->contains("moment")) load.moment = vec3_member(*it, "moment", "load.");
  return load;
}

ordered array(const Vec3& v) { return ordered::array({v(0), v(1), v(2)}); }

ordered serve(const json& request, const Mechanism& configured) {
  if (!request.is_object()) throw Refusal("request must be a JSON object");
  only_known(request, "", {"op", "r", "l", "load", "mechanism", "id"});
  const auto op_it = request.find("op");
  if (op_it == request.end()) throw Refusal("op: missing");
  if (!op_it->is_string()) throw Refusal("op: must be \"ik\" or \"fk\"");
  const std::string op = op_it->get<std::string>();
  if (op != "ik" && op != "fk") throw Refusal("unknown op '" + op + "' (ik or fk)");
  if (op == "ik" && request.contains("l")) throw Refusal("l: not an input of ik");
  if (op == "fk" && request.contains("r")) throw Refusal("r: not an input of fk");

  const Mechanism m = mechanism_for(request, configured);
  const std::optional<Wrench> load = load_for(request);

  StaticsResult statics;
  if (op == "ik") {
    const Vec3 r = vec3_member(request, "r", "");
    statics = load ? inverse_statics(m, r, *load) : unloaded_statics(m, r);
    if (!statics.converged) throw Refusal("no equilibrium: inverse statics did not converge");
  } else {
    const Vec3 l = vec3_member(request, "l", "");
    if (!(l.minCoeff() > 0.0)) throw Refusal("l: lengths must be > 0");
    const std::optional<Vec3> r = forward_kinematics(m, l);
    if (!r) throw Refusal("no solution: these lengths admit no equilibrium (no real trilateration)");
    if (load) {
      statics = forward_statics(m, l, *load);
      if (!statics.converged) {
        throw Refusal("no equilibrium: forward statics did not converge on the branch from the unloaded pose");
      }
    } else {
      statics = unloaded_statics(m, *r);
    }
  }
  const WorkspaceVerdict verdict = check_equilibrium(m, statics);
  const Vec3 euler = euler_zyx(statics.pose.A_world_platform);
  const Loading& loading = statics.loading;
  if (!statics.pose.r_world.allFinite() || !euler.allFinite() || !loading.length.allFinite() ||
      !loading.force.allFinite() || !loading.tension.allFinite()) {
    throw Refusal("no equilibrium: the answer is not finite");
  }
  ordered out;
  out["ok"] = true;
  if (request.contains("id")) out["id"] = request["id"];
  out["r"] = array(statics.pose.r_world);
  out["euler_zyx"] = array(euler);
  out["l"] = array(loading.length);
  out["f"] = array(loading.force);
  out["tension"] = array(loading.tension);
  out["within_limits"] = verdict.ok;
  json names = json::array();
  for (const LimitViolation& v : verdict.violations) names.push_back(name(v));
  out["violations"] = std::move(names);
  return out;
}

ordered refusal(const std::string& error, const json* request) {
  ordered out;
  out["ok"] = false;
  if (request != nullptr && request->is_object() && request->contains("id")) out["id"] = (*request)["id"];
  out["error"] = error;
  return out;
}

ordered answer_json(const std::string& line, const Mechanism& configured) {
  json request;
  try {
    request = json::parse(line);
  } catch (const json::out_of_range& e) {
    return refusal(std::string("number out of range (not finite): ") + e.what(), nullptr);
  } catch (const json::exception& e) {
    return refusal(std::string("not JSON: ") + e.what(), nullptr);
  }
  try {
    return serve(request, configured);
  } catch (const Refusal& e) {
    return refusal(e.what(), &request);
  } catch (const json::exception& e) {
    return refusal(std::string("bad request: ") + e.what(), &request);
  }
}

}  // namespace

std::string kinematics_answer(const std::string& line, const Mechanism& configured) {
  return answer_json(line, configured).dump(-1, ' ', false, json::error_handler_t::replace);
}

int run_kinematics(const Args& args) {
  Mechanism mechanism = paper_mechanism();
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "-h" || args[i] == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (args[i] == "--mechanism" && i + 1 < args.size()) {
      mechanism = load_mechanism(args[++i]);  // a bad file is a configuration error: exception, exit 1
      spdlog::info("kinematics: mechanism from {}", args[i]);
      continue;
    }
    spdlog::error("kinematics: unknown or incomplete option '{}'", args[i]);
    std::fputs(kUsage, stderr);
    return 2;
  }

  std::ios::sync_with_stdio(false);
  std::string line;
  while (std::getline(std::cin, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string out = kinematics_answer(line, mechanism);
    std::fwrite(out.data(), 1, out.size(), stdout);
    std::fputc('\n', stdout);
    std::fflush(stdout);  // one answer per line, now: a script waits for it before sending the next
  }
  return 0;
}

}  // namespace tt::ttctl
