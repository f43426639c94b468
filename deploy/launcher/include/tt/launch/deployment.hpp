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
  /// Seconds to wait after the previous process was started before starting this one (>= 0). For a client
  /// that must not race a server's start-up (e.g. the secure profile's clients a second after the rig).
  double start_delay_s{0.0};
  /// One of a redundant set (the discovery servers of an installation): its death is reported and makes the
  /// launcher's exit status non-zero, but stops the others only when nothing else is left running, since the
  /// other server keeps discovery working. Not a deployment-file field; set by load_installation's hosts.
  bool redundant{false};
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

/// True when FILE's top level has a "hosts" array: an installation (installation.hpp), not a deployment.
/// Throws std::invalid_argument as load_deployment does for a file that cannot be read or parsed.
[[nodiscard]] bool is_installation_file(const std::filesystem::path& file);

}  // namespace tt::launch
