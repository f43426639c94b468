// libFuzzer target of the `ttctl kinematics` request line (clients/ttctl/kinematics.cpp, kinematics_answer):
// any line (the input up to its first newline, as the tool reads stdin) gets exactly one answer, never an
// exception: a JSON object with "ok" true and finite "r", "euler_zyx", "l", "f", "tension" (three numbers
// each), or "ok" false and a non-empty "error". A crash, a hang, an out-of-bounds read (ASan) or undefined
// behaviour (UBSan) is a finding too. Built by tests/fuzz (a clang sub-build).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include "subcommand.hpp"
#include "tt/core/mechanism.hpp"

namespace {

[[noreturn]] void broken(const char* what, const std::string& answer) {
  std::fprintf(stderr, "kinematics_line_fuzz: %s: %s\n", what, answer.c_str());
  std::abort();
}

bool three_finite(const nlohmann::json& answer, const char* name) {
  const auto it = answer.find(name);
  if (it == answer.end() || !it->is_array() || it->size() != 3) return false;
  for (const auto& v : *it) {
    if (!v.is_number() || !std::isfinite(v.get<double>())) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const tt::Mechanism mechanism = tt::paper_mechanism();
  std::string line(reinterpret_cast<const char*>(data), size);
  line = line.substr(0, line.find('\n'));
  const std::string answer = tt::ttctl::kinematics_answer(line, mechanism);
  if (answer.find('\n') != std::string::npos) broken("an answer of more than one line", answer);
  const auto j = nlohmann::json::parse(answer, nullptr, false);
  if (j.is_discarded() || !j.is_object()) broken("the answer is not a JSON object", answer);
  const auto ok = j.find("ok");
  if (ok == j.end() || !ok->is_boolean()) broken("the answer has no boolean \"ok\"", answer);
  if (ok->get<bool>()) {
    for (const char* name : {"r", "euler_zyx", "l", "f", "tension"}) {
      if (!three_finite(j, name)) broken("an ok answer without three finite numbers in a member", answer);
    }
    if (!j.contains("within_limits") || !j["within_limits"].is_boolean()) broken("no within_limits", answer);
  } else {
    const auto error = j.find("error");
    if (error == j.end() || !error->is_string() || error->get<std::string>().empty()) {
      broken("a refusal without an error", answer);
    }
  }
  return 0;
}
