#pragma once
// The options of a service's command line after the DDS options are taken out (tt::dds::run_main):
// `--name value` or `--name=value`, flags `--name`. Each service takes what it knows, then calls finish(),
// which refuses anything left over, so a misspelt option is an error and not silently ignored.

#include <cmath>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace tt::cli {

class Args {
 public:
  explicit Args(std::vector<std::string> args) : args_(std::move(args)) {}

  /// True when --help or -h is present.
  [[nodiscard]] bool help() const {
    for (const std::string& a : args_)
      if (a == "--help" || a == "-h") return true;
    return false;
  }

  [[nodiscard]] bool flag(const std::string& name) {
    for (auto it = args_.begin(); it != args_.end(); ++it)
      if (*it == name) {
        args_.erase(it);
        return true;
      }
    return false;
  }

  [[nodiscard]] std::optional<std::string> value(const std::string& name) {
    for (auto it = args_.begin(); it != args_.end(); ++it) {
      if (*it == name) {
        if (std::next(it) == args_.end()) throw std::invalid_argument(name + ": missing value");
        std::string v = *std::next(it);
        args_.erase(it, it + 2);
        return v;
      }
      if (it->rfind(name + "=", 0) == 0) {
        std::string v = it->substr(name.size() + 1);
        args_.erase(it);
        return v;
      }
    }
    return std::nullopt;
  }

  [[nodiscard]] std::string string(const std::string& name, const std::string& fallback) {
    return value(name).value_or(fallback);
  }

  /// A finite number; std::invalid_argument naming the option otherwise.
  [[nodiscard]] double number(const std::string& name, double fallback) {
    const std::optional<std::string> v = value(name);
    if (!v) return fallback;
    char* end = nullptr;
    const double x = std::strtod(v->c_str(), &end);
    if (end == v->c_str() || *end != '\0' || !std::isfinite(x))
      throw std::invalid_argument(name + ": '" + *v + "' is not a finite number");
    return x;
  }

  /// A number > 0.
  [[nodiscard]] double positive(const std::string& name, double fallback) {
    const double x = number(name, fallback);
    if (!(x > 0)) throw std::invalid_argument(name + ": must be > 0");
    return x;
  }

  /// Refuses whatever no one took.
  void finish() const {
    if (!args_.empty()) throw std::invalid_argument("unknown option '" + args_.front() + "' (see --help)");
  }

 private:
  std::vector<std::string> args_;
};

}  // namespace tt::cli
