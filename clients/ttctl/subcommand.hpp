#pragma once
// ttctl's subcommands. Each one lives in its own file and is listed once in the table in main.cpp; adding a
// subcommand means adding its file, its declaration here and one line in that table.

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace tt {
struct Mechanism;
}

namespace tt::ttctl {

/// The arguments after the subcommand name.
using Args = std::vector<std::string>;

struct Subcommand {
  std::string_view name;
  std::string_view summary;  ///< one line for `ttctl --help`
  int (*run)(const Args& args);  ///< returns the process exit status
};

/// A bad command line: main logs it with a pointer to the subcommand's --help and exits 2.
struct UsageError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// `ttctl kinematics [--mechanism FILE]`: offline IK/FK, JSON lines on stdin -> JSON lines on stdout.
int run_kinematics(const Args& args);
/// The answer line of `ttctl kinematics` to one request line (no newline): {"ok":true,...} or {"ok":false,
/// "error":...}; never throws for any line (tests/fuzz fuzzes it).
std::string kinematics_answer(const std::string& line, const Mechanism& configured);

#if TT_WITH_DDS
// The DDS subcommands; each one's --help says its options and exit statuses.
/// `ttctl goal circle|line|move-to|waypoints|hold ...`: a goal to tt-planner, its GoalStatus as JSON lines.
int run_goal(const Args& args);
/// `ttctl cancel ID [--wait]`
int run_cancel(const Args& args);
/// `ttctl status [--id ID] [--follow]`
int run_status(const Args& args);
/// `ttctl echo TOPIC [--count N] [--duration S]`, `ttctl echo --list`
int run_echo(const Args& args);
/// `ttctl rig enable|disable|estop|reset|state`
int run_rig(const Args& args);
#endif

}  // namespace tt::ttctl
