#include "gateway.hpp"

#include <utility>

namespace tt::view {

namespace {
// Queues of clients that got no new sample are drained, and drops reported, at this period.
constexpr auto kHousekeepingPeriod = std::chrono::milliseconds{100};

std::span<const std::uint8_t> bytes_of(const std::string& text) {
  return {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()};
}
}  // namespace

Gateway::Gateway(std::vector<Source> sources, GatewayOptions options, WebFiles web, PublishHandler publish,
                 std::shared_ptr<spdlog::logger> log)
    : sources_{std::move(sources)},
      channels_{make_channels(sources_)},
      options_{std::move(options)},
      web_{std::move(web)},
      publish_{std::move(publish)},
      log_{std::move(log)},
      latched_(sources_.size()),
      socket_{options_.socket,
              SocketEvents{[this](ClientId id, const std::string& remote, const std::string& subprotocol) {
                             on_open(id, remote, subprotocol);
                           },
                           [this](ClientId id, const std::string& data, bool binary) { on_message(id, data, binary); },
                           [this](ClientId id) { on_close(id); },
                           [this](const std::string& path) { return web_.get(path); }}} {
  socket_.every(kHousekeepingPeriod, [this] {
    report_drops();
    drain_all();
  });
}

void Gateway::run() { socket_.run(); }

void Gateway::publish(std::size_t source, std::uint64_t receive_time_ns, std::span<const std::uint8_t> cdr,
                      const std::function<std::string()>& to_json) {
  std::optional<std::string> json;  // decoded at most once per sample, and only when someone wants it
  std::lock_guard lock{mutex_};
  if (sources_[source].latched) {
    json = to_json();
    std::deque<Latched>& kept = latched_[source];
    kept.push_back({receive_time_ns, {cdr.begin(), cdr.end()}, *json});
    if (kept.size() > kLatchedDepth) kept.pop_front();
  }
  for (auto& [id, client] : clients_) {
    bool queued = false;
    if (const auto sub = client.session.subscription_of(cdr_channel(source))) {
      client.queue.push({cdr_channel(source), message_data_frame(*sub, receive_time_ns, cdr)});
      queued = true;
    }
    if (const auto sub = client.session.subscription_of(json_channel(source))) {
      if (!json) json = to_json();
      client.queue.push({json_channel(source), message_data_frame(*sub, receive_time_ns, bytes_of(*json))});
      queued = true;
    }
    if (queued) post_drain();
  }
}

void Gateway::post_drain() {
  if (drain_posted_) return;
  drain_posted_ = true;
  socket_.post([this] { drain_all(); });
}

void Gateway::replay_latched(Client& client, ChannelId channel) {
  const Channel& c = channels_[channel - 1];  // ids are 1, 2, ... in table order (make_channels)
  const SubscriptionId sub = *client.session.subscription_of(channel);
  for (const Latched& l : latched_[c.source]) {
    const auto payload = c.encoding == Encoding::cdr ? std::span<const std::uint8_t>{l.cdr} : bytes_of(l.json);
    client.queue.push({channel, message_data_frame(sub, l.receive_time_ns, payload)});
  }
  if (!latched_[c.source].empty()) post_drain();
}

void Gateway::drain(ClientId id) {
  std::vector<QueuedFrame> batch;
  {
    std::lock_guard lock{mutex_};
    const auto it = clients_.find(id);
    if (it == clients_.end()) return;
    Client& client = it->second;
    const std::size_t buffered = socket_.buffered_bytes(id);
    std::size_t room = buffered < options_.socket_buffer_bytes ? options_.socket_buffer_bytes - buffered : 0;
    while (!client.queue.empty() && room > 0) {
      QueuedFrame frame = *client.queue.pop();
      room -= std::min(room, frame.bytes.size());
      batch.push_back(std::move(frame));
    }
    client.sent += batch.size();
    if (client.stall.update(std::chrono::steady_clock::now(), !client.queue.empty())) {
      log_->warn("client {} ({}) dropped: it kept a backlog for {} s even down-sampled ({} frames sent, {} dropped)",
                 id, client.remote, std::chrono::duration<double>(options_.stall_limit).count(), client.sent,
                 client.queue.dropped());
      // Forgotten at once: its close frame waits behind what it does not read, and the socket closes when the
      // closing handshake times out; meanwhile nothing more is queued or logged for it.
      clients_.erase(it);
      socket_.close(id, "tt-view: too slow a reader");
      return;
    }
  }
  // Outside the lock: the DDS thread never waits for a socket call.
  for (const QueuedFrame& frame : batch) socket_.send(id, frame.bytes, true);
}

void Gateway::drain_all() {
  std::vector<ClientId> ids;
  {
    std::lock_guard lock{mutex_};
    drain_posted_ = false;
    for (const auto& [id, client] : clients_) ids.push_back(id);
  }
  for (const ClientId id : ids) drain(id);
}

void Gateway::report_drops() {
  std::lock_guard lock{mutex_};
  const auto now = std::chrono::steady_clock::now();
  for (auto& [id, client] : clients_) {
    const std::uint64_t dropped = client.queue.dropped();
    if (dropped == client.dropped_reported || now - client.last_drop_report < options_.drop_report_period) continue;
    log_->warn("client {} ({}) is slow: {} frames dropped since the last report (down-sampled, newest kept per "
               "channel)",
               id, client.remote, dropped - client.dropped_reported);
    client.dropped_reported = dropped;
    client.last_drop_report = now;
  }
}

void Gateway::on_open(ClientId id, const std::string& remote, const std::string& subprotocol) {
  std::size_t count = 0;
  {
    std::lock_guard lock{mutex_};
    clients_.try_emplace(id, Client{remote, Session{channels_, options_.session},
                                    SendQueue{options_.queue_frames, options_.queue_bytes},
                                    StallWatch{options_.stall_limit}});
    count = clients_.size();
  }
  log_->info("client {} connected from {} ({}); {} connected", id, remote, subprotocol, count);
  reply(id, {server_info_message(options_.info), advertise_message(channels_, sources_)});
}

void Gateway::on_message(ClientId id, const std::string& data, bool binary) {
  SessionOutput out;
  {
    std::lock_guard lock{mutex_};
    const auto it = clients_.find(id);
    if (it == clients_.end()) return;
    Session& session = it->second.session;
    out = binary ? session.on_binary(bytes_of(data)) : session.on_text(data);
    for (const ChannelId channel : out.subscribed) replay_latched(it->second, channel);
  }
  if (out.publish) {
    if (const std::optional<std::string> refused = publish_(*out.publish)) {
      out.replies.push_back(status_message(StatusLevel::error, *refused));
    } else {
      log_->info("client {} published on {}: {}", id, out.publish->topic, out.publish->payload);
      out.replies.push_back(status_message(StatusLevel::info, "sent on " + out.publish->topic));
    }
  }
  for (const std::string& r : out.replies) log_->debug("client {}: {}", id, r);
  reply(id, out.replies);
}

void Gateway::on_close(ClientId id) {
  std::lock_guard lock{mutex_};
  const auto it = clients_.find(id);
  if (it == clients_.end()) return;
  log_->info("client {} ({}) disconnected: {} frames sent, {} dropped; {} connected", id, it->second.remote,
             it->second.sent, it->second.queue.dropped(), clients_.size() - 1);
  clients_.erase(it);
}

void Gateway::reply(ClientId id, const std::vector<std::string>& texts) {
  for (const std::string& t : texts) socket_.send(id, t, false);
}

}  // namespace tt::view
