#include "tt/record/schemas.hpp"

#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace tt::record {

namespace {
std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

void inline_file(std::string_view name, const std::map<std::string, std::string, std::less<>>& files,
                 std::set<std::string, std::less<>>& done, std::vector<std::string>& stack, std::string& out) {
  for (const auto& open : stack) {
    if (open == name) throw std::invalid_argument("IDL include cycle through '" + std::string{name} + "'");
  }
  if (done.contains(name)) return;
  auto it = files.find(name);
  if (it == files.end()) throw std::invalid_argument("unknown IDL file '" + std::string{name} + "'");
  stack.emplace_back(name);
  std::istringstream lines{it->second};
  std::string line;
  std::string text;
  while (std::getline(lines, line)) {
    std::string_view t = trim(line);
    if (t.empty() || t.front() != '#') {
      text += line;
      text += '\n';
      continue;
    }
    if (t.starts_with("#include")) {
      std::string_view arg = trim(t.substr(8));
      if (arg.size() < 2 || arg.front() != '"' || arg.back() != '"') {
        throw std::invalid_argument("'" + std::string{name} + "': only #include \"file.idl\" is supported: " + line);
      }
      inline_file(arg.substr(1, arg.size() - 2), files, done, stack, out);
    } else if (t.starts_with("#ifndef") || t.starts_with("#define") || t.starts_with("#endif")) {
      // include guards: inlining each file once does their job
    } else {
      throw std::invalid_argument("'" + std::string{name} + "': unsupported preprocessor directive: " + line);
    }
  }
  stack.pop_back();
  done.emplace(name);
  out += "// ---- " + std::string{name} + "\n";
  out += text;
}
}  // namespace

std::string resolve_idl(std::string_view idl_file, const std::map<std::string, std::string, std::less<>>& files) {
  std::set<std::string, std::less<>> done;
  std::vector<std::string> stack;
  std::string out;
  inline_file(idl_file, files, done, stack, out);
  return out;
}

std::string self_contained_idl(std::string_view idl_file) { return resolve_idl(idl_file, detail::embedded_idl_files()); }

}  // namespace tt::record
