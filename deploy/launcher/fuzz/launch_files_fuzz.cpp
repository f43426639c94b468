// libFuzzer target of tt-launch's file parsers (deploy/launcher/include/tt/launch): the input is written as a
// file beside links to the project's deploy/profiles and deploy/mechanism (so that the relative paths of the
// real files resolve), then read as an installation (is_installation_file, load_installation and the profile
// of every host, render_profile) or as a deployment (load_deployment). Any text gives std::invalid_argument
// naming the file (the documented error) or a result; any other exception, a crash, a hang, an out-of-bounds
// read (ASan) or undefined behaviour (UBSan) is a finding. Built by tests/fuzz (a clang sub-build).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "tt/launch/deployment.hpp"
#include "tt/launch/installation.hpp"

namespace fs = std::filesystem;

namespace {

[[noreturn]] void broken(const std::string& what) {
  std::fprintf(stderr, "launch_files_fuzz: %s\n", what.c_str());
  std::abort();
}

// A private folder: <tmp>/profiles, <tmp>/mechanism (links into the source tree) and <tmp>/input/.
struct Workspace {
  fs::path root;
  fs::path file;
  Workspace() {
    std::string pattern = (fs::temp_directory_path() / "tt-launch-fuzz-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) broken("mkdtemp failed");
    root = pattern;
    fs::create_directory_symlink(fs::path(TT_SOURCE_DIR) / "deploy/profiles", root / "profiles");
    fs::create_directory_symlink(fs::path(TT_SOURCE_DIR) / "deploy/mechanism", root / "mechanism");
    fs::create_directory(root / "input");
    file = root / "input/file.json";
  }
  ~Workspace() {
    std::error_code ignored;
    fs::remove_all(root, ignored);
  }
};

const Workspace& workspace() {
  static const Workspace w;
  return w;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const fs::path& file = workspace().file;
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!out) broken("cannot write " + file.string());
  }
  try {
    if (tt::launch::is_installation_file(file)) {
      const tt::launch::Installation inst = tt::launch::load_installation(file);
      for (const std::string& name : inst.host_names()) {
        const std::string profile = tt::launch::render_profile(inst, inst.host(name));
        if (profile.empty()) broken("an empty profile rendered for host " + name);
      }
    } else {
      const tt::launch::Deployment d = tt::launch::load_deployment(file);
      if (!fs::exists(d.profile_file)) broken("a deployment whose profile_file does not exist");
    }
  } catch (const std::invalid_argument&) {
    // the documented refusal
  }
  return 0;
}
