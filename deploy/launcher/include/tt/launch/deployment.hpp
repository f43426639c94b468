#pragma once
// A deployment file: which processes run, with which DDS profile, domain id, time base and rig backend.
// Format (JSON) and semantics are documented in deploy/README.md.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace tt::launch {

struct ProcessSpec {
  std::string name;                          ///< log prefix, and how failures are reported
  std::string executable;                    ///< a sibling of tt-launch, or a path
  std::vector<std::string> args;
  std::map<std::string, std::string> env;    ///< extra environment for this process only
  bool task{false};  ///< a finite job: when it exits the deployment stops and returns its status
};

struct Deployment {
  std::string name;
  std::filesystem::path profile_file;  ///< Fast DDS XML, made absolute
  std::string profile;                 ///< participant profile name in it
  int domain_id{0};
  std::string time_base{"wall"};       ///< "wall" or "sim"
  std::string rig_backend;             ///< "twin" or "bridge"; empty on a host without the rig
  std::filesystem::path mechanism_file;
  std::vector<ProcessSpec> processes;  ///< the rig's processes first, then the others; never empty

  /// False for a host of a multi-host installation that runs no rig process (control, operator station).
  [[nodiscard]] bool has_rig() const { return !rig_backend.empty(); }
};

/// Parses and validates a deployment file; throws std::invalid_argument naming the file and field. The `rig`
/// section is optional (a host without the rig); a file with neither `rig` nor a non-empty `processes` is
/// refused.
[[nodiscard]] Deployment load_deployment(const std::filesystem::path& file);

}  // namespace tt::launch
