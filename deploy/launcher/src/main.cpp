// tt-launch: runs the processes of a deployment file, or of one host of an installation file, together
// (deploy/README.md, deploy/multihost/README.md).

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <string>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "tt/launch/deployment.hpp"
#include "tt/launch/installation.hpp"
#include "supervisor.hpp"

namespace {

namespace fs = std::filesystem;

constexpr const char* kUsage = R"(usage: tt-launch [--dry-run] [--bin-dir DIR] DEPLOYMENT.json
       tt-launch [--dry-run] [--bin-dir DIR] --host NAME INSTALLATION.json
       tt-launch --render OUTDIR [--host NAME] INSTALLATION.json

Starts every process of the deployment (the rig's first), prefixes their output with their names, and stops
all of them on Ctrl-C, when one of them dies (naming it and its exit status), or when a task process ends.
Exit status: 0 after a clean stop or a successful task, non-zero on any failure; 2 for a bad file.

With an installation file (deploy/multihost/hosts.json) and --host NAME it runs that host's part: the
discovery servers the host carries first, then its processes, with the host's profile rendered into a
private runtime folder ($XDG_RUNTIME_DIR, else $TMPDIR or /tmp) that is removed on exit.

  --dry-run        validate the file and print what would run, start nothing (with --host: also the path of
                   the rendered profile, which is kept for inspection)
  --bin-dir DIR    where to find the executables (default: the folder of tt-launch)
  --host NAME      the host of the installation to run (or to render)
  --render OUTDIR  write OUTDIR/<host>/ for every host (or only --host NAME): profile.xml, deployment.json,
                   dds.env, mechanism.json, discovery-<name>.sh; prints each folder
)";

fs::path own_folder() {
  std::error_code ec;
  const auto self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::current_path() : self.parent_path();
}

/// A folder only this user can read (mkdtemp makes it 0700), removed when the launcher ends unless kept.
class RuntimeFolder {
 public:
  explicit RuntimeFolder(const std::string& stem) {
    fs::path base;
    const char* runtime = std::getenv("XDG_RUNTIME_DIR");
    std::error_code ec;
    if (runtime != nullptr && *runtime != '\0' && fs::is_directory(runtime, ec)) base = runtime;
    else base = fs::temp_directory_path();
    std::string pattern = (base / ("tt-launch-" + stem + "-XXXXXX")).string();
    if (::mkdtemp(pattern.data()) == nullptr)
      throw std::runtime_error("cannot make a runtime folder in " + base.string() + ": " + std::strerror(errno));
    path_ = pattern;
  }
  RuntimeFolder(const RuntimeFolder&) = delete;
  RuntimeFolder& operator=(const RuntimeFolder&) = delete;
  ~RuntimeFolder() {
    if (keep_) return;
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  [[nodiscard]] const fs::path& path() const { return path_; }
  void keep() { keep_ = true; }

 private:
  fs::path path_;
  bool keep_{false};
};

void print_processes(const tt::launch::Deployment& deployment) {
  for (const auto& p : deployment.processes) {
    std::string line = p.name + ": " + p.executable;
    for (const auto& a : p.args) line += " " + a;
    if (p.task) line += "  (task)";
    if (p.start_delay_s > 0.0) line += "  (after " + fmt::format("{:g}", p.start_delay_s) + " s)";
    std::printf("%s\n", line.c_str());
  }
}

void log_deployment(const tt::launch::Deployment& deployment) {
  spdlog::info("deployment '{}': profile {} ({}), domain {}, time base {}, {}", deployment.name, deployment.profile,
               deployment.profile_file.string(), deployment.domain_id, deployment.time_base,
               deployment.has_rig() ? "rig backend " + deployment.rig_backend : std::string("no rig on this host"));
}

std::string joined_host_names(const tt::launch::Installation& installation) {
  std::string names;
  for (const std::string& n : installation.host_names()) names += (names.empty() ? "" : ", ") + n;
  return names;
}

/// The IPv4 addresses of this machine's interfaces (empty if they cannot be listed).
std::set<std::string> local_ipv4_addresses() {
  std::set<std::string> addresses;
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) != 0) return addresses;
  for (const ifaddrs* a = list; a != nullptr; a = a->ifa_next) {
    if (a->ifa_addr == nullptr || a->ifa_addr->sa_family != AF_INET) continue;
    char text[INET_ADDRSTRLEN];
    const auto* in = reinterpret_cast<const sockaddr_in*>(a->ifa_addr);
    if (::inet_ntop(AF_INET, &in->sin_addr, text, sizeof text) != nullptr) addresses.insert(text);
  }
  ::freeifaddrs(list);
  return addresses;
}

/// A host whose addresses this machine does not have gets a whitelist that matches no interface here: its
/// participants would open no socket and discover nothing. Most likely the wrong --host; said, not refused,
/// since a dry run on another machine is legitimate.
void warn_if_not_this_host(const tt::launch::InstallationHost& host) {
  const std::set<std::string> local = local_ipv4_addresses();
  if (local.empty()) return;
  std::string missing;
  for (const std::string& a : host.addresses)
    if (local.count(a) == 0) missing += (missing.empty() ? "" : ", ") + a;
  if (!missing.empty())
    spdlog::warn("host '{}': not an address of this machine: {} (wrong --host?); the profile whitelists only the "
                 "host's addresses, so its participants would not reach the network", host.name, missing);
}

int render(const fs::path& file, const std::optional<std::string>& host, const fs::path& out_dir) {
  const tt::launch::Installation installation = tt::launch::load_installation(file);
  for (const auto& h : installation.hosts) {
    if (host && h.name != *host) continue;
    tt::launch::render_host(installation, h, out_dir / h.name);
    std::printf("%s\n", (out_dir / h.name).c_str());
  }
  if (host) (void)installation.host(*host);  // names the hosts when there is no such one
  return 0;
}

int run_host(const fs::path& file, const std::string& host_name, bool dry_run,
             const tt::launch::SupervisorOptions& options) {
  const tt::launch::Installation installation = tt::launch::load_installation(file);
  const tt::launch::InstallationHost& host = installation.host(host_name);
  if (host.processes.empty() && installation.servers_on(host).empty())
    throw std::invalid_argument(file.string() + ": hosts: host \"" + host.name +
                                "\" carries neither processes nor a discovery server: nothing to run");
  warn_if_not_this_host(host);
  RuntimeFolder folder(installation.name + "-" + host.name);
  const fs::path profile = folder.path() / "profile.xml";
  {
    std::ofstream out(profile);
    out << tt::launch::render_profile(installation, host);
    if (!out) throw std::runtime_error("cannot write " + profile.string());
  }
  const tt::launch::Deployment deployment = tt::launch::host_deployment(installation, host, profile);
  spdlog::info("installation '{}', host '{}' ({} discovery server(s) here): rendered profile {}", installation.name,
               host.name, installation.servers_on(host).size(), profile.string());
  log_deployment(deployment);
  if (dry_run) {
    folder.keep();
    spdlog::info("dry run: the rendered profile is kept for inspection in {}; remove it when done",
                 folder.path().string());
    std::printf("profile file: %s\n", profile.c_str());
    print_processes(deployment);
    return 0;
  }
  return tt::launch::run_deployment(deployment, options);
}

}  // namespace

int main(int argc, char** argv) {
  auto logger = spdlog::stderr_color_mt("tt-launch");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%H:%M:%S.%e] [tt-launch] [%^%l%$] %v");

  bool dry_run = false;
  tt::launch::SupervisorOptions options{own_folder()};
  std::optional<std::string> host;
  std::optional<fs::path> render_dir;
  std::string file;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (arg == "--dry-run") {
      dry_run = true;
    } else if (arg == "--bin-dir" && i + 1 < argc) {
      options.bin_dir = argv[++i];
    } else if (arg == "--host" && i + 1 < argc && argv[i + 1][0] != '\0') {
      host = argv[++i];
    } else if (arg == "--render" && i + 1 < argc && argv[i + 1][0] != '\0') {
      render_dir = argv[++i];
    } else if (!arg.empty() && arg[0] != '-' && file.empty()) {
      file = arg;
    } else {
      spdlog::error("unexpected argument '{}'\n{}", arg, kUsage);
      return 2;
    }
  }
  if (file.empty()) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  try {
    const bool installation = tt::launch::is_installation_file(file);
    if (render_dir || host) {
      if (!installation) {
        spdlog::error("{}: {} needs an installation file (one with \"hosts\"), not a deployment", file,
                      render_dir ? "--render" : "--host");
        return 2;
      }
      if (render_dir) {
        if (dry_run) {
          spdlog::error("--render and --dry-run do not go together (--render starts nothing anyway)");
          return 2;
        }
        return render(file, host, *render_dir);
      }
      return run_host(file, *host, dry_run, options);
    }
    if (installation) {
      // Which host this is cannot be guessed safely: two hosts may share an address in a test, and a wrong
      // guess would start another host's processes (a second rig) on this one.
      const tt::launch::Installation parsed = tt::launch::load_installation(file);
      spdlog::error("{} is an installation; name the host to run with --host NAME (hosts: {})", file,
                    joined_host_names(parsed));
      return 2;
    }
    const tt::launch::Deployment deployment = tt::launch::load_deployment(file);
    log_deployment(deployment);
    if (dry_run) {
      print_processes(deployment);
      return 0;
    }
    return tt::launch::run_deployment(deployment, options);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
}
