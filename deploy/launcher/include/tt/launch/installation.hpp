#pragma once
// An installation file (deploy/multihost/hosts.json): the hosts of a multi-host installation, their addresses
// and processes, and the Fast DDS discovery servers they carry. tt-launch --host NAME runs one host of it;
// tt-launch --render OUTDIR writes every host's folder for copying to the hosts (deploy/multihost/README.md).

#include <filesystem>
#include <string>
#include <vector>

#include "tt/launch/deployment.hpp"

namespace tt::launch {

/// At most two servers: the first is the profile's tt_ds_primary, the second tt_ds_backup.
inline constexpr std::size_t kMaxDiscoveryServers = 2;
inline constexpr int kDefaultDiscoveryPort = 11811;

struct DiscoveryServer {
  std::size_t index{0};  ///< position in discovery_servers: 0 primary, 1 backup
  std::string name;      ///< "primary", "backup" unless the file names them
  std::string host;
  std::string address;   ///< IPv4, one of the host's addresses
  int port{kDefaultDiscoveryPort};

  /// The participant profile of the template that this server runs (tt_ds_primary, tt_ds_backup).
  [[nodiscard]] std::string profile() const;
  /// fastdds discovery's GUID prefix convention for server i, "DS" i "_EPROSIMA": 44.53.<ii>.5f.45.50.52.4f.53.49.4d.41.
  [[nodiscard]] std::string guid_prefix() const;
};

struct InstallationProcess {
  ProcessSpec spec;
  bool rig{false};         ///< one of the rig's processes (exactly one host carries them)
  std::string profile;     ///< participant profile for this process only (e.g. tt_multihost_super); may be empty
};

struct InstallationHost {
  std::string name;
  std::vector<std::string> addresses;  ///< IPv4; the first is the clients' metatraffic locator
  std::vector<InstallationProcess> processes;
  [[nodiscard]] bool has_rig() const;
};

struct Installation {
  std::filesystem::path file;          ///< the installation file, absolute
  std::string name{"multihost"};
  std::filesystem::path profile_file;  ///< the profile template (absolute)
  std::string profile{"tt_multihost"}; ///< the participant profile of every process without its own
  int domain_id{0};
  std::string time_base{"wall"};
  std::string rig_backend{"twin"};
  std::filesystem::path mechanism_file;  ///< empty when the file names none
  std::vector<DiscoveryServer> discovery_servers;
  std::vector<InstallationHost> hosts;

  /// The host named NAME; throws std::invalid_argument listing the host names when there is none.
  [[nodiscard]] const InstallationHost& host(const std::string& name) const;
  [[nodiscard]] std::vector<std::string> host_names() const;
  /// The servers that run on HOST, in index order.
  [[nodiscard]] std::vector<DiscoveryServer> servers_on(const InstallationHost& host) const;
};

/// Parses and validates an installation file; throws std::invalid_argument naming the file and the field
/// ("FILE: discovery_servers[1].port: ..."); exit status 2 in tt-launch.
[[nodiscard]] Installation load_installation(const std::filesystem::path& file);

/// The Fast DDS profile of HOST: the installation's template with HOST's addresses in every interface
/// whitelist and in the clients' metatraffic locator, every client's server list set to all servers, and each
/// server profile given its own prefix and locator and the other servers as its remote servers. Throws
/// std::invalid_argument when the template cannot be parsed or lacks an element it must have.
[[nodiscard]] std::string render_profile(const Installation& installation, const InstallationHost& host);

/// What tt-launch --host runs: the host's discovery servers first (fast-discovery-server -x PROFILE@FILE,
/// redundant), then the rig's processes, then the others; PROFILE_FILE is where the rendered profile is.
[[nodiscard]] Deployment host_deployment(const Installation& installation, const InstallationHost& host,
                                         const std::filesystem::path& profile_file);

/// What dds.env holds: the DDS environment tt-launch gives a host's children, for tools run by hand and for
/// systemd's tt-process@.service (TT_RIG_BACKEND included on every host; TT_MECHANISM_FILE when MECHANISM_FILE
/// is not empty).
[[nodiscard]] std::vector<std::pair<std::string, std::string>> host_environment(
    const Installation& installation, const std::filesystem::path& profile_file,
    const std::filesystem::path& mechanism_file);

/// Writes OUT_DIR (created if need be) for HOST: profile.xml, deployment.json (tt-launch's format, without the
/// servers; none for a host without processes), dds.env, mechanism.json, discovery-NAME.sh per server.
void render_host(const Installation& installation, const InstallationHost& host, const std::filesystem::path& out_dir);

}  // namespace tt::launch
