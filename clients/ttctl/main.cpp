// ttctl: the command-line client of the rig. `ttctl <subcommand> [options]`; `ttctl <subcommand> --help`.
// stdout carries a subcommand's data; logs go to stderr.

#include <algorithm>
#include <cstdio>
#include <exception>
#include <span>
#include <string>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "subcommand.hpp"
#if TT_WITH_DDS
#include "tt/dds/logging.hpp"
#endif

namespace {

using tt::ttctl::Subcommand;

// Subcommands that need DDS sit inside #if TT_WITH_DDS, so that ttctl still builds without DDS.
constexpr Subcommand kSubcommands[] = {
    {"kinematics", "offline IK/FK/statics: JSON lines on stdin, one JSON answer per line on stdout",
     &tt::ttctl::run_kinematics},
#if TT_WITH_DDS
    {"goal", "send a goal (circle, line, move-to, waypoints, hold) to tt-planner; its status as JSON lines",
     &tt::ttctl::run_goal},
    {"cancel", "cancel a goal", &tt::ttctl::run_cancel},
    {"status", "goal statuses as JSON lines", &tt::ttctl::run_status},
    {"echo", "any tt/ topic as JSON lines", &tt::ttctl::run_echo},
    {"rig", "enable, disable, e-stop or reset the rig; its state", &tt::ttctl::run_rig},
#endif
};

void print_usage(std::FILE* out) {
  std::fprintf(out, "usage: ttctl <subcommand> [options]\n       ttctl <subcommand> --help\n\nsubcommands:\n");
  for (const Subcommand& s : kSubcommands) {
    std::fprintf(out, "  %-12.*s %.*s\n", static_cast<int>(s.name.size()), s.name.data(),
                 static_cast<int>(s.summary.size()), s.summary.data());
  }
}

}  // namespace

int main(int argc, char** argv) {
#if TT_WITH_DDS
  // The process logger also takes Fast DDS's own log, which would otherwise go to stdout among the data.
  try {
    tt::make_process_logger("ttctl");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ttctl: %s\n", e.what());
    return 2;
  }
#else
  spdlog::set_default_logger(spdlog::stderr_color_mt("ttctl"));
#endif
  const std::span<char*> args(argv, static_cast<std::size_t>(argc));
  if (args.size() < 2) {
    print_usage(stderr);
    return 2;
  }
  const std::string name = args[1];
  if (name == "--help" || name == "-h" || name == "help") {
    print_usage(stdout);
    return 0;
  }
  const auto* found = std::find_if(std::begin(kSubcommands), std::end(kSubcommands),
                                   [&](const Subcommand& s) { return s.name == name; });
  if (found == std::end(kSubcommands)) {
    spdlog::error("unknown subcommand '{}'", name);
    print_usage(stderr);
    return 2;
  }
  try {
    return found->run(tt::ttctl::Args(args.begin() + 2, args.end()));
  } catch (const tt::ttctl::UsageError& e) {
    spdlog::error("{}: {} (see ttctl {} --help)", name, e.what(), name);
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("{}: {}", name, e.what());
    return 1;
  }
}
