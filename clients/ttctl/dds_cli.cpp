#include "dds_cli.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

#include "tt/dds/shutdown.hpp"

namespace tt::ttctl {

std::optional<std::string> ParsedArgs::value(std::string_view name) const {
  const auto it = values.find(name);
  if (it == values.end()) return std::nullopt;
  return it->second;
}

bool wants_help(const Args& args) {
  for (const std::string& arg : args) {
    if (arg == "--help" || arg == "-h") return true;
  }
  return false;
}

double parse_number(std::string_view text, std::string_view what) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc{} || ptr != end || !std::isfinite(value)) {
    throw UsageError(std::string{what} + ": '" + std::string{text} + "' is not a finite number");
  }
  return value;
}

double parse_non_negative(std::string_view text, std::string_view what) {
  const double value = parse_number(text, what);
  if (value < 0.0) throw UsageError(std::string{what} + ": must be >= 0, got " + std::string{text});
  return value;
}

std::uint32_t parse_count(std::string_view text, std::string_view what, std::uint32_t min_value) {
  std::uint32_t value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc{} || ptr != end || value < min_value) {
    throw UsageError(std::string{what} + ": '" + std::string{text} + "' is not an integer >= " +
                     std::to_string(min_value));
  }
  return value;
}

std::vector<double> parse_list(std::string_view text, std::size_t n, std::string_view what) {
  std::vector<double> values;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    values.push_back(parse_number(text.substr(start, comma == std::string_view::npos ? text.npos : comma - start),
                                  what));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (values.size() != n) {
    throw UsageError(std::string{what} + ": expected " + std::to_string(n) + " comma-separated numbers, got '" +
                     std::string{text} + "'");
  }
  return values;
}

ParsedArgs parse_command_line(Args args, std::initializer_list<OptionSpec> specs, CommonOptions& common) {
  try {
    common.dds = tt::dds::parse_dds_options(args);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  ParsedArgs parsed;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (!arg.starts_with("--")) {
      parsed.positional.push_back(arg);
      continue;
    }
    std::string name = arg;
    std::optional<std::string> value;
    if (const auto eq = arg.find('='); eq != std::string::npos) {
      name = arg.substr(0, eq);
      value = arg.substr(eq + 1);
    }
    bool takes_value = name == "--timeout";
    bool known = takes_value;
    for (const OptionSpec& spec : specs) {
      if (spec.name == name) {
        known = true;
        takes_value = spec.takes_value;
      }
    }
    if (!known) throw UsageError("unknown option '" + name + "'");
    if (!takes_value) {
      if (value) throw UsageError(name + " takes no value");
      parsed.flags.insert(name);
      continue;
    }
    if (!value) {
      if (i + 1 >= args.size()) throw UsageError(name + ": missing value");
      value = args[++i];
    }
    if (name == "--timeout") {
      common.timeout_s = parse_non_negative(*value, "--timeout");
      common.timeout = std::chrono::milliseconds{std::llround(common.timeout_s * 1000.0)};
    } else {
      parsed.values[name] = *value;
    }
  }
  return parsed;
}

tt::dds::Participant open_participant(const tt::dds::DdsOptions& options) {
  // First, before Fast DDS starts its threads: they must not take the signals.
  tt::dds::ShutdownSignal::instance();
  return tt::dds::Participant{options, "ttctl"};
}

std::chrono::milliseconds remaining(std::chrono::steady_clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
  return std::max(left, std::chrono::milliseconds::zero());
}

bool interrupted() { return tt::dds::ShutdownSignal::instance().requested(); }

void print_json_line(const nlohmann::json& line) {
  const std::string text = line.dump();
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fputc('\n', stdout);
  std::fflush(stdout);
}

std::string usage_with_common(std::string_view own) {
  std::string text{own};
  text += "\ncommon options:\n"
          "  --timeout SECONDS    how long to wait for an answer (default 5)\n"
          "  -h, --help           this text\n";
  text += tt::dds::dds_options_help();
  return text;
}

}  // namespace tt::ttctl
