// tt-view: the rig live over one port, in the Foxglove WebSocket protocol and in a page of its own.
// DDS in (TopicTaps, on the node's loop thread), protocol core (tt::view::Session, SendQueue), sockets out
// (Gateway and SocketServer, on one I/O thread).

#include <cstdio>
#include <optional>
#include <thread>

#include "control_writers.hpp"
#include "gateway.hpp"
#include "topic_taps.hpp"
#include "tt/dds/clock.hpp"
#include "tt/dds/node.hpp"
#include "tt/view/options.hpp"
#include "web_files.hpp"

namespace {

tt::view::GatewayOptions gateway_options(const tt::view::ViewOptions& options, const tt::dds::DdsOptions& dds,
                                         const tt::view::ControlWriters* control) {
  tt::view::GatewayOptions g;
  g.info.client_publish = control != nullptr;
  g.info.session_id = std::to_string(tt::dds::wall_now_ns());
  g.info.metadata = {{"dds_domain", std::to_string(dds.domain_id)}, {"topic_prefix", options.topic_prefix}};
  if (control != nullptr) g.session.publishable_topics = control->topics();
  g.socket.address = options.address;
  g.socket.port = options.port;
  g.socket.subprotocols = {std::string{tt::view::kSubprotocol}, std::string{tt::view::kSdkSubprotocol}};
  g.socket.max_clients = options.max_clients;
  return g;
}

}  // namespace

int main(int argc, char** argv) {
  return tt::dds::run_main("tt-view", argc, argv, [](tt::dds::MainContext& ctx) {
    for (const std::string& a : ctx.args) {
      if (a == "--help" || a == "-h") {
        std::fputs(std::string{tt::view::view_usage()}.c_str(), stdout);
        std::fputs(std::string{tt::dds::dds_options_help()}.c_str(), stdout);
        return 0;
      }
    }
    const tt::view::ViewOptions options = tt::view::parse_view_options(ctx.args);
    tt::dds::Node node{{.name = "tt-view", .dds = ctx.dds}};
    std::optional<tt::view::ControlWriters> control;
    if (options.allow_control) control.emplace(node.participant());

    const std::vector<tt::view::TappedTopic> topics = tt::view::tapped_topics(options.topic_prefix);
    tt::view::Gateway gateway{
        tt::view::sources_of(node.participant(), topics), gateway_options(options, ctx.dds, control ? &*control : nullptr),
        tt::view::WebFiles{options.web_dir.empty() ? std::filesystem::path{TT_VIEW_WEB_DIR} : options.web_dir},
        [&control](const tt::view::ClientPublish& request) -> std::optional<std::string> {
          if (!control) return "control is off (tt-view was started without --allow-control)";
          return control->publish(request);
        },
        ctx.log};
    tt::view::TopicTaps taps{node, ctx.dds, topics, gateway};

    std::thread io{[&] {
      try {
        gateway.run();
      } catch (const std::exception& e) {
        ctx.log->critical("the I/O thread failed: {}", e.what());
        node.stop();
      }
    }};
    ctx.log->info("serving http://{}:{}/ and ws://{}:{} ({}): {} channels on domain {}, control {}", options.address,
                  gateway.port(), options.address, gateway.port(), tt::view::kSubprotocol, gateway.channel_count(),
                  ctx.dds.domain_id, control ? "allowed" : "off");
    node.run();
    gateway.stop();
    io.join();
    return 0;
  });
}
