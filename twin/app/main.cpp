// tt-twin: the dynamic twin. Modes:
//   tt-twin --offline SCENARIO.json [--out FILE]   run a scenario without DDS, JSON lines to stdout or FILE
//   tt-twin [options]                               the twin as a rig process over DDS (built with TT_WITH_DDS)
// The DDS mode (twin_node.cpp) defines TT_TWIN_HAS_DDS_NODE and run_twin_node(), which main() calls when
// --offline is not given; `tt-twin --help` documents both modes.

#include <cstring>
#include <iostream>
#include <string>
#include <vector>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include "offline_run.hpp"
#ifdef TT_TWIN_HAS_DDS_NODE
#include "twin_node.hpp"
#endif

namespace {

constexpr const char* usage =
    "usage: tt-twin --offline SCENARIO.json [--out FILE]   (offline mode, no DDS)\n"
    "  --offline FILE  run the scenario (format: twin/dynamics/README.md) without DDS, as fast as possible,\n"
    "                  writing one JSON line per output sample\n"
    "  --out FILE      write the samples to FILE instead of stdout\n"
#ifndef TT_TWIN_HAS_DDS_NODE
    "(this build has no DDS: the rig process mode, tt-twin [options] without --offline, is not available)\n"
#endif
    ;

}  // namespace

int main(int argc, char** argv) {
  // Logs go to stderr: stdout carries the data.
  spdlog::set_default_logger(spdlog::stderr_color_mt("tt-twin"));
  const std::vector<std::string> args(argv + 1, argv + argc);
  bool offline = false;
  tt::twin_app::OfflineOptions options;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      std::cout << usage;
#ifdef TT_TWIN_HAS_DDS_NODE
      std::cout << '\n';
      return tt::twin_app::run_twin_node(argc, argv);  // prints the DDS mode's options and returns 0
#else
      return 0;
#endif
    }
    if (a == "--offline" || a == "--out") {
      if (i + 1 >= args.size()) {
        std::cerr << "tt-twin: " << a << " needs a file name\n" << usage;
        return 2;
      }
      if (a == "--offline") {
        offline = true;
        options.scenario = args[++i];
      } else {
        options.out = args[++i];
      }
      continue;
    }
    if (!offline) break;  // the remaining arguments belong to another mode
    std::cerr << "tt-twin: unknown argument '" << a << "'\n" << usage;
    return 2;
  }
  if (offline) return tt::twin_app::run_offline(options);
#ifdef TT_TWIN_HAS_DDS_NODE
  return tt::twin_app::run_twin_node(argc, argv);
#else
  std::cerr << "tt-twin: built without DDS; only --offline is available\n" << usage;
  return 2;
#endif
}
