#include "socket_server.hpp"

#include <map>
#include <stdexcept>

#include <spdlog/spdlog.h>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

namespace tt::view {

namespace {
using Server = websocketpp::server<websocketpp::config::asio>;
using Handle = websocketpp::connection_hdl;
// After stop() closed the connections, the I/O loop ends this much later even if a peer never answers the
// closing handshake.
constexpr auto kCloseGrace = std::chrono::milliseconds{300};
}  // namespace

struct SocketServer::Impl {
  SocketOptions options;
  SocketEvents events;
  Server server;
  std::map<ClientId, Handle> handles;
  std::map<Handle, ClientId, std::owner_less<Handle>> ids;
  ClientId next_id{1};
  std::vector<std::unique_ptr<asio::steady_timer>> timers;

  Impl(SocketOptions o, SocketEvents e) : options{std::move(o)}, events{std::move(e)} {}

  Server::connection_ptr connection(ClientId client) {
    const auto it = handles.find(client);
    if (it == handles.end()) return nullptr;
    websocketpp::lib::error_code ec;
    Server::connection_ptr con = server.get_con_from_hdl(it->second, ec);
    return ec ? nullptr : con;
  }

  // The handshake: a free slot and one of our subprotocols, or a refusal the client can read.
  bool validate(Handle hdl) {
    Server::connection_ptr con = server.get_con_from_hdl(hdl);
    if (handles.size() >= options.max_clients) {
      spdlog::warn("refusing WebSocket client {}: {} clients connected (the limit)", con->get_remote_endpoint(),
                   handles.size());
      con->set_status(websocketpp::http::status_code::service_unavailable);
      return false;
    }
    const std::vector<std::string>& offered = con->get_requested_subprotocols();
    for (const std::string& ours : options.subprotocols) {
      for (const std::string& theirs : offered) {
        if (theirs == ours) {
          con->select_subprotocol(ours);
          return true;
        }
      }
    }
    spdlog::warn("refusing WebSocket client {}: it offers none of the subprotocols we speak",
                 con->get_remote_endpoint());
    con->set_status(websocketpp::http::status_code::bad_request);
    return false;
  }

  void open(Handle hdl) {
    Server::connection_ptr con = server.get_con_from_hdl(hdl);
    const ClientId id = next_id++;
    handles[id] = hdl;
    ids[hdl] = id;
    events.on_open(id, con->get_remote_endpoint(), con->get_subprotocol());
  }

  void closed(Handle hdl) {
    const auto it = ids.find(hdl);
    if (it == ids.end()) return;
    const ClientId id = it->second;
    ids.erase(it);
    handles.erase(id);
    events.on_close(id);
  }

  void http(Handle hdl) {
    Server::connection_ptr con = server.get_con_from_hdl(hdl);
    std::string path = con->get_resource();
    path = path.substr(0, path.find('?'));
    const HttpResponse response = events.on_http(path);
    con->set_status(static_cast<websocketpp::http::status_code::value>(response.status));
    con->append_header("Content-Type", response.content_type);
    con->append_header("Cache-Control", "no-store");
    con->set_body(response.body);
  }

  void start_timer(asio::steady_timer& timer, std::chrono::milliseconds period, const std::function<void()>& fn) {
    timer.expires_after(period);
    timer.async_wait([this, &timer, period, fn](const asio::error_code& ec) {
      if (ec) return;  // cancelled by stop()
      fn();
      start_timer(timer, period, fn);
    });
  }

  void shut_down() {
    websocketpp::lib::error_code ec;
    server.stop_listening(ec);
    for (auto& timer : timers) timer->cancel();
    for (const auto& [id, hdl] : handles) server.close(hdl, websocketpp::close::status::going_away, "tt-view stops", ec);
    auto grace = std::make_shared<asio::steady_timer>(server.get_io_service(), kCloseGrace);
    grace->async_wait([this, grace](const asio::error_code&) { server.stop(); });
  }
};

SocketServer::SocketServer(SocketOptions options, SocketEvents events)
    : impl_{std::make_unique<Impl>(std::move(options), std::move(events))} {
  Server& s = impl_->server;
  // websocketpp's own log is off: what matters is logged by us, on the process's logger.
  s.clear_access_channels(websocketpp::log::alevel::all);
  s.clear_error_channels(websocketpp::log::elevel::all);
  s.init_asio();
  s.set_reuse_addr(true);
  s.set_max_message_size(impl_->options.max_frame_bytes);
  s.set_max_http_body_size(64 * 1024);
  s.set_validate_handler([this](Handle h) { return impl_->validate(h); });
  s.set_open_handler([this](Handle h) { impl_->open(h); });
  s.set_close_handler([this](Handle h) { impl_->closed(h); });
  s.set_http_handler([this](Handle h) { impl_->http(h); });
  s.set_message_handler([this](Handle h, Server::message_ptr message) {
    const auto it = impl_->ids.find(h);
    if (it == impl_->ids.end()) return;
    impl_->events.on_message(it->second, message->get_payload(),
                             message->get_opcode() == websocketpp::frame::opcode::binary);
  });

  asio::error_code aec;
  const asio::ip::address address = asio::ip::make_address(impl_->options.address, aec);
  if (aec) throw std::runtime_error("--listen: '" + impl_->options.address + "' is not an IP address");
  websocketpp::lib::error_code ec;
  s.listen(asio::ip::tcp::endpoint{address, impl_->options.port}, ec);
  if (!ec) s.start_accept(ec);
  if (ec) {
    throw std::runtime_error("cannot listen on " + impl_->options.address + ":" +
                             std::to_string(impl_->options.port) + ": " + ec.message());
  }
}

SocketServer::~SocketServer() = default;

std::uint16_t SocketServer::port() const {
  websocketpp::lib::asio::error_code ec;
  return impl_->server.get_local_endpoint(ec).port();
}

void SocketServer::run() { impl_->server.run(); }

void SocketServer::stop() { post([this] { impl_->shut_down(); }); }

void SocketServer::post(std::function<void()> fn) { asio::post(impl_->server.get_io_service(), std::move(fn)); }

void SocketServer::every(std::chrono::milliseconds period, std::function<void()> fn) {
  impl_->timers.push_back(std::make_unique<asio::steady_timer>(impl_->server.get_io_service()));
  impl_->start_timer(*impl_->timers.back(), period, fn);
}

bool SocketServer::send(ClientId client, const std::string& data, bool binary) {
  const Server::connection_ptr con = impl_->connection(client);
  if (!con) return false;
  const websocketpp::lib::error_code ec =
      con->send(data, binary ? websocketpp::frame::opcode::binary : websocketpp::frame::opcode::text);
  return !ec;
}

std::size_t SocketServer::buffered_bytes(ClientId client) const {
  const Server::connection_ptr con = impl_->connection(client);
  return con ? con->get_buffered_amount() : 0;
}

void SocketServer::close(ClientId client, const std::string& reason) {
  const auto it = impl_->handles.find(client);
  if (it == impl_->handles.end()) return;
  websocketpp::lib::error_code ec;
  impl_->server.close(it->second, websocketpp::close::status::policy_violation, reason, ec);
}

}  // namespace tt::view
