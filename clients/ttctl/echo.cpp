// `ttctl echo TOPIC`: any tt/ topic as JSON lines on stdout (tt::msgjson's mapping and echo registry).

#include <cmath>
#include <cstdio>
#include <string>

#include <spdlog/spdlog.h>

#include "dds_cli.hpp"
#include "tt/msgjson/echo.hpp"
#include "tt/msgs/topics.hpp"

namespace tt::ttctl {
namespace {

constexpr const char* kEchoUsage = R"(usage: ttctl echo TOPIC [--count N] [--duration S] [--prefix P]
       ttctl echo --list

Prints the samples of TOPIC as JSON lines on stdout, one per sample, flushed as they arrive: members named as
in the IDL (idl/*.idl), enums as lower-case names ("enabled"), arrays as JSON arrays, NaN as null. The reader
takes the topic's QoS from the profile, so transient-local topics (tt/rig/description, tt/plan/goal_status)
also print their history.
options:
  --list          print the topic names, one per line, and exit
  --count N       exit after N samples (default: no limit)
  --duration S    exit after S seconds (default: no limit)
  --prefix P      read P/TOPIC (a shadow-mode twin's topics); the QoS stays that of TOPIC
  --timeout S     give up when no writer of the topic appears within S s (default 5; 0: wait forever)
exit status: 0 done (count reached, duration over, or Ctrl-C); 3 no writer within --timeout; 2 bad usage;
1 DDS error
)";

}  // namespace

int run_echo(const Args& args) {
  if (wants_help(args)) {
    std::fputs(usage_with_common(kEchoUsage).c_str(), stdout);
    return kExitOk;
  }
  CommonOptions common;
  const ParsedArgs parsed =
      parse_command_line(args, {{"--list", false}, {"--count", true}, {"--duration", true}, {"--prefix", true}},
                         common);
  if (parsed.has("--list")) {
    if (!parsed.positional.empty()) throw UsageError("--list takes no topic");
    for (const std::string_view topic : tt::topics::kAll) std::printf("%.*s\n", static_cast<int>(topic.size()), topic.data());
    std::fflush(stdout);
    return kExitOk;
  }
  if (parsed.positional.size() != 1) throw UsageError("echo takes one TOPIC (ttctl echo --list names them)");
  const std::string& topic = parsed.positional[0];
  const tt::msgjson::EchoFunction echo = tt::msgjson::echo_topic(topic);
  if (echo == nullptr) throw UsageError("unknown topic '" + topic + "' (ttctl echo --list names them)");

  tt::msgjson::EchoOptions options;
  options.prefix = parsed.value("--prefix").value_or("");
  if (auto v = parsed.value("--count")) options.count = parse_count(*v, "--count", 1);
  if (auto v = parsed.value("--duration")) {
    const double seconds = parse_non_negative(*v, "--duration");
    if (seconds <= 0.0) throw UsageError("--duration: must be > 0");
    options.duration = std::chrono::nanoseconds{std::llround(seconds * 1e9)};
  }
  options.writer_timeout = common.timeout;

  tt::dds::Participant participant = open_participant(common.dds);
  const std::string topic_name = tt::topics::with_prefix(options.prefix, topic);
  const tt::msgjson::EchoResult result = echo(participant, options);
  if (!result.writer_found) {
    if (interrupted()) return kExitInterrupted;
    // --duration shorter than --timeout: silence within the duration the user asked for is not an error.
    if (options.duration > std::chrono::nanoseconds::zero() && options.duration <= common.timeout) return kExitOk;
    spdlog::error("no writer of {} appeared on domain {} within {:g} s", topic_name, participant.domain_id(),
                  common.timeout_s);
    return kExitNoAnswer;
  }
  spdlog::debug("{}: {} samples", topic_name, result.printed);
  return kExitOk;
}

}  // namespace tt::ttctl
