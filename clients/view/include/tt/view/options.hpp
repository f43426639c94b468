#pragma once
// tt-view's command line (after the DDS options are taken out).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace tt::view {

struct ViewOptions {
  std::string address{"127.0.0.1"};  ///< --listen ADDR:PORT
  std::uint16_t port{8765};
  std::string topic_prefix;  ///< --topic-prefix P: P/tt/... too (a shadow twin), beside tt/...
  bool allow_control{false};  ///< --allow-control: clients may publish RigControl and Goal
  std::filesystem::path web_dir;  ///< --web-dir DIR; empty: the page of this build
  std::size_t max_clients{16};    ///< --max-clients N
};

/// "ADDR:PORT" (ADDR an IPv4 address, or [IPv6]) -> address and port; std::invalid_argument otherwise.
void parse_listen(std::string_view text, ViewOptions& out);

/// Parses `args` (tt::cli conventions; unknown options refused). std::invalid_argument on a bad value.
[[nodiscard]] ViewOptions parse_view_options(std::vector<std::string> args);

/// The --help text.
[[nodiscard]] std::string_view view_usage();

}  // namespace tt::view
