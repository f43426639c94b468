#pragma once
// What ttctl's DDS subcommands share: their command-line parsing, the participant, the timeout, JSON lines on
// stdout, and the exit statuses a script tests.

#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "subcommand.hpp"
#include "tt/dds/options.hpp"
#include "tt/dds/participant.hpp"

namespace tt::ttctl {

// Exit statuses of the DDS subcommands (each subcommand's --help lists the ones it uses).
inline constexpr int kExitOk = 0;
inline constexpr int kExitError = 1;        ///< DDS set-up failed, or an internal error
inline constexpr int kExitUsage = 2;        ///< bad command line
inline constexpr int kExitNoAnswer = 3;     ///< no planner / rig / writer answered within --timeout
inline constexpr int kExitRejected = 4;     ///< goal rejected; rig refused the mode; no such goal
inline constexpr int kExitAborted = 5;
inline constexpr int kExitCancelled = 6;
inline constexpr int kExitSucceeded = 7;    ///< cancel --wait only: the goal succeeded before the cancel took effect
inline constexpr int kExitInterrupted = 130;  ///< SIGINT/SIGTERM while waiting

/// One option a subcommand accepts.
struct OptionSpec {
  std::string_view name;  ///< with the dashes: "--count"
  bool takes_value;
};

/// A command line split into positionals, valued options and flags. Anything starting with "--" is an
/// option (so "-0.1,0,0.5" is a positional); "--name=value" is accepted too.
struct ParsedArgs {
  std::vector<std::string> positional;
  std::map<std::string, std::string, std::less<>> values;
  std::set<std::string, std::less<>> flags;

  [[nodiscard]] bool has(std::string_view name) const { return flags.contains(name) || values.contains(name); }
  [[nodiscard]] std::optional<std::string> value(std::string_view name) const;
};

/// The options every DDS subcommand has, taken out of the arguments first.
struct CommonOptions {
  tt::dds::DdsOptions dds{};
  std::chrono::milliseconds timeout{5000};  ///< --timeout SECONDS (default 5)
  double timeout_s{5.0};
};

/// True when args ask for --help / -h (checked before anything else is parsed).
[[nodiscard]] bool wants_help(const Args& args);

/// Strips the DDS options (--profile-file, --profile, --domain; env TT_DDS_PROFILE_FILE, ...) and --timeout,
/// then parses the rest against `specs`. Throws UsageError.
[[nodiscard]] ParsedArgs parse_command_line(Args args, std::initializer_list<OptionSpec> specs, CommonOptions& common);

/// Parsers of option values; each throws UsageError naming `what`.
[[nodiscard]] double parse_number(std::string_view text, std::string_view what);
[[nodiscard]] double parse_non_negative(std::string_view text, std::string_view what);
[[nodiscard]] std::uint32_t parse_count(std::string_view text, std::string_view what, std::uint32_t min_value);
/// "X,Y" or "X,Y,Z": exactly `n` finite numbers separated by commas.
[[nodiscard]] std::vector<double> parse_list(std::string_view text, std::size_t n, std::string_view what);

/// Installs the SIGINT/SIGTERM handling (so a wait ends cleanly on Ctrl-C) and creates ttctl's participant.
[[nodiscard]] tt::dds::Participant open_participant(const tt::dds::DdsOptions& options);

/// Time left until `deadline` on the steady clock, never negative.
[[nodiscard]] std::chrono::milliseconds remaining(std::chrono::steady_clock::time_point deadline);

/// True once SIGINT/SIGTERM arrived.
[[nodiscard]] bool interrupted();

/// One JSON line on stdout, flushed, so a pipe sees each sample when it happens.
void print_json_line(const nlohmann::json& line);

/// The usage text of a DDS subcommand: its own text followed by the common and DDS options.
[[nodiscard]] std::string usage_with_common(std::string_view own);

}  // namespace tt::ttctl
