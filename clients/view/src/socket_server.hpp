#pragma once
// The socket side of tt-view: one TCP port that answers plain HTTP GETs and upgrades WebSocket connections
// (websocketpp over standalone asio, one I/O thread). This header uses nothing of ours and nothing newer than
// C++17: Debian 12's websocketpp 0.8.2 does not compile as C++20 (template-id constructors, CWG 2237), so
// socket_server.cpp is the one C++17 translation unit, in a target of its own.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace tt::view {

using ClientId = std::uint64_t;

struct HttpResponse {
  int status{404};
  std::string content_type{"text/plain; charset=utf-8"};
  std::string body;
};

/// Callbacks, all run on the I/O thread.
struct SocketEvents {
  std::function<void(ClientId, const std::string& remote, const std::string& subprotocol)> on_open;
  std::function<void(ClientId, const std::string& data, bool binary)> on_message;
  std::function<void(ClientId)> on_close;
  std::function<HttpResponse(const std::string& path)> on_http;
};

struct SocketOptions {
  std::string address{"127.0.0.1"};
  std::uint16_t port{8765};  ///< 0: any free port (port() tells which)
  /// WebSocket subprotocols accepted, in order of preference; a handshake offering none of them is refused.
  std::vector<std::string> subprotocols;
  /// Frames above this are not read: the connection is closed (1009). Below it, the caller sets its own limit.
  std::size_t max_frame_bytes{16 * 1024 * 1024};
  std::size_t max_clients{16};  ///< handshakes beyond this many open connections are refused (503)
};

class SocketServer {
 public:
  /// Binds and listens; throws std::runtime_error naming the address when it cannot.
  SocketServer(SocketOptions options, SocketEvents events);
  ~SocketServer();
  SocketServer(const SocketServer&) = delete;
  SocketServer& operator=(const SocketServer&) = delete;

  [[nodiscard]] std::uint16_t port() const;

  /// Runs the I/O thread's loop until stop().
  void run();
  /// Closes the listener and every connection, and makes run() return. Any thread.
  void stop();
  /// Runs `fn` on the I/O thread. Any thread; never blocks.
  void post(std::function<void()> fn);
  /// Runs `fn` every `period` on the I/O thread, from run() on.
  void every(std::chrono::milliseconds period, std::function<void()> fn);

  // I/O thread only:
  /// Hands a frame to the connection's send buffer; false when the client is gone.
  bool send(ClientId client, const std::string& data, bool binary);
  /// Bytes handed to send() and not yet written to the socket.
  [[nodiscard]] std::size_t buffered_bytes(ClientId client) const;
  /// Closes the connection with status 1008 and `reason`.
  void close(ClientId client, const std::string& reason);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tt::view
