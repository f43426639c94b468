#pragma once
// `tt-twin --offline`: run a scenario file without DDS, as fast as possible, writing JSON lines.

#include <filesystem>
#include <optional>

namespace tt::twin_app {

struct OfflineOptions {
  std::filesystem::path scenario{};              ///< scenario file (twin/dynamics/README.md)
  std::optional<std::filesystem::path> out{};    ///< output file; stdout when empty
};

/// Exit status: 0 done, 1 the integration failed (what was computed before is written), 2 the scenario or
/// the output file is unusable (the message names what is wrong).
[[nodiscard]] int run_offline(const OfflineOptions& options);

}  // namespace tt::twin_app
