#pragma once
// The gateway between DDS samples and WebSocket clients. DDS side: publish(), called on the DDS loop's thread,
// frames a sample for each subscribed client into that client's bounded SendQueue and asks the I/O thread to
// drain it; it never touches a socket. I/O side: sessions (the protocol), draining queues into sockets while
// their buffers are below a limit, dropping clients that stay behind, the HTTP page.

#include <chrono>
#include <deque>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <spdlog/logger.h>

#include "socket_server.hpp"
#include "tt/view/protocol.hpp"
#include "tt/view/send_queue.hpp"
#include "web_files.hpp"

namespace tt::view {

struct GatewayOptions {
  ServerInfo info;
  SessionOptions session;
  SocketOptions socket;
  std::size_t queue_frames{1024};          ///< per client (about 0.3 s of every topic of a 1 kHz loop)
  std::size_t queue_bytes{4 * 1024 * 1024};  ///< per client
  /// A client's queue is drained into its socket only while the socket holds less than this unsent.
  std::size_t socket_buffer_bytes{1024 * 1024};
  /// A client with a backlog for this long without a break is dropped.
  std::chrono::milliseconds stall_limit{10'000};
  /// Dropped frames are logged per client at most this often.
  std::chrono::milliseconds drop_report_period{5'000};
};

/// Publishes a client's request on DDS; returns an error for the client, or nullopt when it was sent.
using PublishHandler = std::function<std::optional<std::string>(const ClientPublish&)>;

class Gateway {
 public:
  /// Listens at once (std::runtime_error when it cannot).
  Gateway(std::vector<Source> sources, GatewayOptions options, WebFiles web, PublishHandler publish,
          std::shared_ptr<spdlog::logger> log);

  /// DDS thread: one sample of `source` as serialized CDR, received at `receive_time_ns` (ns since the epoch).
  /// `to_json` is called (at most once) when a client subscribes to the json channel.
  void publish(std::size_t source, std::uint64_t receive_time_ns, std::span<const std::uint8_t> cdr,
               const std::function<std::string()>& to_json);

  /// The I/O thread's loop, until stop().
  void run();
  /// Any thread.
  void stop() { socket_.stop(); }
  [[nodiscard]] std::uint16_t port() const { return socket_.port(); }
  [[nodiscard]] std::size_t channel_count() const noexcept { return channels_.size(); }

 private:
  struct Client {
    std::string remote;
    Session session;
    SendQueue queue;
    StallWatch stall;
    std::uint64_t sent{0};
    std::uint64_t dropped_reported{0};
    std::chrono::steady_clock::time_point last_drop_report{};
  };

  void on_open(ClientId id, const std::string& remote, const std::string& subprotocol);
  void on_message(ClientId id, const std::string& data, bool binary);
  void on_close(ClientId id);
  /// Moves what the client's socket has room for from its queue into the socket; drops a stalled client.
  void drain(ClientId id);
  void drain_all();
  void report_drops();
  void reply(ClientId id, const std::vector<std::string>& texts);
  /// Queues the latched samples of `channel` for a client that just subscribed to it (under mutex_).
  void replay_latched(Client& client, ChannelId channel);
  /// Asks the I/O thread to drain every queue, unless that is asked already (under mutex_): one wake-up of
  /// the I/O thread per batch of samples, whatever the number of clients.
  void post_drain();

  /// A sample of a latched source, kept for late subscribers.
  struct Latched {
    std::uint64_t receive_time_ns;
    std::vector<std::uint8_t> cdr;
    std::string json;
  };
  static constexpr std::size_t kLatchedDepth = 32;  // per source: the latest description, recent goal statuses

  std::vector<Source> sources_;
  std::vector<Channel> channels_;
  GatewayOptions options_;
  WebFiles web_;
  PublishHandler publish_;
  std::shared_ptr<spdlog::logger> log_;
  std::mutex mutex_;  // guards clients_: the DDS thread queues, the I/O thread drains and runs sessions
  std::map<ClientId, Client> clients_;
  std::vector<std::deque<Latched>> latched_;  // by source; empty for volatile sources
  bool drain_posted_{false};                   // a drain_all() is queued on the I/O thread
  SocketServer socket_;
};

}  // namespace tt::view
