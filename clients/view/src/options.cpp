#include "tt/view/options.hpp"

#include <charconv>
#include <stdexcept>

#include "tt/cli/args.hpp"

namespace tt::view {

namespace {
constexpr std::string_view kUsage = R"(usage: tt-view [--listen ADDR:PORT] [--topic-prefix P] [--allow-control] [--web-dir DIR]
               [--max-clients N] [DDS options]

Serves the rig live on one port: the Foxglove WebSocket protocol (foxglove.websocket.v1, or foxglove.sdk.v1)
with every tt/ topic as a cdr channel (omgidl schema, the DDS payload as it came off the wire) and as a json
channel (json/TOPIC), and, over plain HTTP GET, a page of its own that draws the mechanism and plots it
(open http://ADDR:PORT/ in a browser; in Foxglove or Lichtblick open the connection ws://ADDR:PORT).
options:
  --listen ADDR:PORT   where to listen (default 127.0.0.1:8765; [::1]:PORT for IPv6)
  --topic-prefix P     also serve P/tt/... (a shadow-mode twin's topics), beside tt/...
  --allow-control      clients may publish tt/rig/control (enable, disable, e-stop, reset) and tt/plan/goal
                       (JSON, as ttctl sends them); without it such requests are refused with an error
  --web-dir DIR        serve the page from DIR (default: the page of this build)
  --max-clients N      WebSocket connections at once (default 16); more are refused with HTTP 503
)";
}  // namespace

void parse_listen(std::string_view text, ViewOptions& out) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string_view::npos || colon == 0 || colon + 1 == text.size()) {
    throw std::invalid_argument("--listen: '" + std::string{text} + "' is not ADDR:PORT");
  }
  std::string_view address = text.substr(0, colon);
  if (address.front() == '[') {
    if (address.back() != ']') throw std::invalid_argument("--listen: '" + std::string{text} + "': unclosed [");
    address = address.substr(1, address.size() - 2);
  }
  const std::string_view port = text.substr(colon + 1);
  unsigned value = 0;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (ec != std::errc{} || end != port.data() + port.size() || value > 65535) {
    throw std::invalid_argument("--listen: port '" + std::string{port} + "' is not in 0..65535");
  }
  out.address = std::string{address};
  out.port = static_cast<std::uint16_t>(value);
}

ViewOptions parse_view_options(std::vector<std::string> args) {
  tt::cli::Args cli{std::move(args)};
  ViewOptions options;
  if (auto listen = cli.value("--listen")) parse_listen(*listen, options);
  options.topic_prefix = cli.string("--topic-prefix", "");
  options.allow_control = cli.flag("--allow-control");
  options.web_dir = cli.string("--web-dir", "");
  const double clients = cli.positive("--max-clients", 16.0);
  if (clients != static_cast<double>(static_cast<std::size_t>(clients)) || clients > 1024) {
    throw std::invalid_argument("--max-clients: must be a whole number in 1..1024");
  }
  options.max_clients = static_cast<std::size_t>(clients);
  cli.finish();
  return options;
}

std::string_view view_usage() { return kUsage; }

}  // namespace tt::view
