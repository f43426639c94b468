// tt-launch FILE: runs the processes of a deployment file together (deploy/README.md).

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <string>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "tt/launch/deployment.hpp"
#include "supervisor.hpp"

namespace {

constexpr const char* kUsage = R"(usage: tt-launch [--dry-run] [--bin-dir DIR] DEPLOYMENT.json

Starts every process of the deployment (the rig's first), prefixes their output with their names, and stops
all of them on Ctrl-C, when one of them dies (naming it and its exit status), or when a task process ends.
Exit status: 0 after a clean stop or a successful task, non-zero on any failure.

  --dry-run      validate the file and print what would run, start nothing
  --bin-dir DIR  where to find the executables (default: the folder of tt-launch)
)";

std::filesystem::path own_folder() {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::current_path() : self.parent_path();
}

}  // namespace

int main(int argc, char** argv) {
  auto logger = spdlog::stderr_color_mt("tt-launch");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%H:%M:%S.%e] [tt-launch] [%^%l%$] %v");

  bool dry_run = false;
  tt::launch::SupervisorOptions options{own_folder()};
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
    const tt::launch::Deployment deployment = tt::launch::load_deployment(file);
    spdlog::info("deployment '{}': profile {} ({}), domain {}, time base {}, {}", deployment.name,
                 deployment.profile, deployment.profile_file.string(), deployment.domain_id, deployment.time_base,
                 deployment.has_rig() ? "rig backend " + deployment.rig_backend : std::string("no rig on this host"));
    if (dry_run) {
      for (const auto& p : deployment.processes) {
        std::string line = p.name + ": " + p.executable;
        for (const auto& a : p.args) line += " " + a;
        std::printf("%s%s\n", line.c_str(), p.task ? "  (task)" : "");
      }
      return 0;
    }
    return tt::launch::run_deployment(deployment, options);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
}
