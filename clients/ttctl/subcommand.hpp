#pragma once
// ttctl's subcommands. Each one lives in its own file and is listed once in the table in main.cpp; adding a
// subcommand means adding its file, its declaration here and one line in that table.

#include <string>
#include <string_view>
#include <vector>

namespace tt::ttctl {

/// The arguments after the subcommand name.
using Args = std::vector<std::string>;

struct Subcommand {
  std::string_view name;
  std::string_view summary;  ///< one line for `ttctl --help`
  int (*run)(const Args& args);  ///< returns the process exit status
};

/// `ttctl kinematics [--mechanism FILE]`: offline IK/FK, JSON lines on stdin -> JSON lines on stdout.
int run_kinematics(const Args& args);

}  // namespace tt::ttctl
