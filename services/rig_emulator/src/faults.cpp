#include "tt/rig_emulator/faults.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace tt::rig_emulator {
namespace {

double number(const std::string& text, const std::string& spec, const char* what) {
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(x) || x < 0.0)
    throw std::invalid_argument("fault '" + spec + "': " + what + " '" + text + "' is not a number >= 0");
  return x;
}

}  // namespace

Fault parse_fault(const std::string& spec) {
  Fault f;
  f.text = spec;
  const auto at = spec.find('@');
  if (at == std::string::npos) throw std::invalid_argument("fault '" + spec + "': missing @TIME");
  std::string head = spec.substr(0, at);
  std::string when = spec.substr(at + 1);
  if (const auto plus = when.find('+'); plus != std::string::npos) {
    f.duration_s = number(when.substr(plus + 1), spec, "duration");
    when = when.substr(0, plus);
  }
  f.at_s = number(when, spec, "time");
  std::string arg;
  if (const auto colon = head.find(':'); colon != std::string::npos) {
    arg = head.substr(colon + 1);
    head = head.substr(0, colon);
  }
  auto index = [&](const char* what) {
    const double x = number(arg, spec, what);
    if (x != std::floor(x) || x > 2) throw std::invalid_argument("fault '" + spec + "': " + what + " must be 0, 1 or 2");
    return static_cast<int>(x);
  };
  auto no_arg = [&] {
    if (!arg.empty()) throw std::invalid_argument("fault '" + spec + "': takes no argument");
  };
  if (head == "refuse") {
    no_arg();
    f.kind = Fault::Kind::refuse;
  } else if (head == "drop") {
    no_arg();
    f.kind = Fault::Kind::drop;
  } else if (head == "latency") {
    f.kind = Fault::Kind::latency;
    f.latency_s = number(arg, spec, "latency") * 1e-3;
  } else if (head == "freeze") {
    f.kind = Fault::Kind::freeze;
    f.index = index("axis");
  } else if (head == "stick") {
    f.kind = Fault::Kind::stick;
    f.index = index("axis");
  } else if (head == "break") {
    f.kind = Fault::Kind::break_spring;
    f.index = index("spring");
  } else if (head == "corrupt") {
    f.kind = Fault::Kind::corrupt;
    f.index = index("axis");
  } else if (head == "weaken" || head == "leak" || head == "drift") {
    const auto colon = arg.find(':');
    if (colon == std::string::npos)
      throw std::invalid_argument("fault '" + spec + "': expected " + head + ":INDEX:SIZE@T");
    const std::string size = arg.substr(colon + 1);
    arg = arg.substr(0, colon);
    f.index = index(head == "weaken" ? "spring" : "axis");
    if (head == "weaken") {
      f.kind = Fault::Kind::weaken;
      f.size = number(size, spec, "stiffness loss");
      if (f.size > 1.0) throw std::invalid_argument("fault '" + spec + "': the stiffness loss is a fraction 0..1");
    } else if (head == "leak") {
      f.kind = Fault::Kind::leak;
      f.size = number(size, spec, "leakage growth");
    } else {
      f.kind = Fault::Kind::drift;
      const bool negative = !size.empty() && size[0] == '-';
      f.size = number(negative ? size.substr(1) : size, spec, "drift rate") * (negative ? -1.0 : 1.0);
    }
  } else if (head == "payload") {
    f.kind = Fault::Kind::payload;
    f.size = number(arg, spec, "payload");
  } else if (head == "hang") {
    no_arg();
    f.kind = Fault::Kind::hang;
  } else {
    throw std::invalid_argument("fault '" + spec +
                                "': unknown kind (refuse, drop, latency:MS, freeze:AXIS, stick:AXIS, break:SPRING, hang, corrupt:AXIS, "
                                "weaken:SPRING:LOSS, payload:KG, leak:AXIS:RATE, drift:AXIS:RATE)");
  }
  if (f.kind != Fault::Kind::refuse && f.kind != Fault::Kind::latency && std::isfinite(f.duration_s))
    throw std::invalid_argument("fault '" + spec + "': only refuse and latency take a +DURATION");
  return f;
}

std::vector<Fault> load_faults(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot read fault file " + path.string());
  std::vector<Fault> faults;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    const auto b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos) continue;
    const auto e = line.find_last_not_of(" \t\r");
    try {
      faults.push_back(parse_fault(line.substr(b, e - b + 1)));
    } catch (const std::invalid_argument& err) {
      throw std::invalid_argument(path.string() + ":" + std::to_string(n) + ": " + err.what());
    }
  }
  return faults;
}

}  // namespace tt::rig_emulator
