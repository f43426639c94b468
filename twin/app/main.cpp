// tt-twin: the dynamic twin. Modes:
//   tt-twin --offline SCENARIO.json [--out FILE]   run a scenario without DDS, JSON lines to stdout or FILE
// The DDS twin process (twin_node.cpp, built with TT_WITH_DDS) slots in beside it: it defines
// TT_TWIN_HAS_DDS_NODE and run_twin_node(), which main() calls when --offline is not given.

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
    "usage: tt-twin --offline SCENARIO.json [--out FILE]\n"
    "  --offline FILE  run the scenario (format: twin/dynamics/README.md) without DDS, as fast as possible,\n"
    "                  writing one JSON line per output sample\n"
    "  --out FILE      write the samples to FILE instead of stdout\n"
#ifdef TT_TWIN_HAS_DDS_NODE
    "without --offline: the DDS twin process (tt-twin --help-dds for its options)\n"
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
      return 0;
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
