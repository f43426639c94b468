#pragma once
// The Foxglove WebSocket protocol (https://github.com/foxglove/ws-protocol/blob/main/docs/spec.md) as tt-view
// speaks it, without sockets or DDS: the channel table, the server's JSON messages, the binary message-data
// frame, and a Session per client that turns what the client sends into replies and publish requests.
//
// Channels: each DDS topic is advertised twice, as `TOPIC` (encoding "cdr", schemaEncoding "omgidl", the
// self-contained IDL of its type: what our MCAP files carry, so Foxglove decodes both alike) and as
// `json/TOPIC` (encoding "json", tt::msgjson's mapping, schemaless) for clients without a CDR decoder. The two
// get different topic names because Foxglove merges channels of one topic name.

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace tt::view {

using ChannelId = std::uint32_t;       ///< server channel, advertised by tt-view
using SubscriptionId = std::uint32_t;  ///< chosen by the client in `subscribe`
using ClientChannelId = std::uint32_t; ///< chosen by the client in its own `advertise` (clientPublish)

inline constexpr std::string_view kSubprotocol = "foxglove.websocket.v1";
inline constexpr std::string_view kSdkSubprotocol = "foxglove.sdk.v1";  ///< the Foxglove SDK's name, same protocol
inline constexpr std::string_view kJsonTopicPrefix = "json/";

/// A DDS topic tt-view reads.
struct Source {
  std::string topic;        ///< DDS topic name, with any shadow prefix: "tt/rig/state", "shadow/tt/rig/state"
  std::string schema_name;  ///< DDS type name: "tt::RigState"
  std::string schema;       ///< self-contained OMG IDL of the type (tt::record::self_contained_idl)
  /// Transient-local in DDS (tt/rig/description, tt/plan/goal_status): a client that subscribes late gets the
  /// latest samples at once, as a late DDS reader would.
  bool latched{false};
};

enum class Encoding { cdr, json };

struct Channel {
  ChannelId id{};
  std::string topic;  ///< as advertised: the DDS topic, or json/ + the DDS topic
  Encoding encoding{Encoding::cdr};
  std::size_t source{};  ///< index into the sources the table was made from
};

/// The channels of `sources`: source i is channel cdr_channel(i) and json_channel(i).
[[nodiscard]] std::vector<Channel> make_channels(std::span<const Source> sources);
[[nodiscard]] constexpr ChannelId cdr_channel(std::size_t source) noexcept { return static_cast<ChannelId>(2 * source + 1); }
[[nodiscard]] constexpr ChannelId json_channel(std::size_t source) noexcept { return cdr_channel(source) + 1; }

/// Status levels of the `status` op.
enum class StatusLevel : int { info = 0, warning = 1, error = 2 };

/// {"op":"status","level":L,"message":M}
[[nodiscard]] std::string status_message(StatusLevel level, std::string_view message);

struct ServerInfo {
  std::string name{"tt-view"};
  bool client_publish{false};  ///< --allow-control: clients may advertise and publish (json) on control topics
  std::map<std::string, std::string> metadata;
  std::string session_id;
};
/// {"op":"serverInfo",...}: capabilities ["clientPublish"] and supportedEncodings ["json"] with client_publish.
[[nodiscard]] std::string server_info_message(const ServerInfo& info);

/// {"op":"advertise","channels":[...]}: every channel with its encoding, schema name, schema and encoding.
[[nodiscard]] std::string advertise_message(std::span<const Channel> channels, std::span<const Source> sources);

/// The binary message-data frame: opcode 0x01, subscription id (u32 LE), receive time (u64 LE, ns since the
/// epoch), then the payload as it is (for cdr: the DDS serialized payload, encapsulation header included).
[[nodiscard]] std::string message_data_frame(SubscriptionId subscription, std::uint64_t receive_time_ns,
                                             std::span<const std::uint8_t> payload);
inline constexpr std::size_t kMessageDataHeaderBytes = 1 + 4 + 8;

/// A message a client asked to publish (clientPublish): the payload, in the encoding it advertised (json).
struct ClientPublish {
  std::string topic;    ///< the DDS topic, as the client advertised it
  std::string payload;  ///< one JSON object, tt::msgjson's mapping of the topic's type
};

struct SessionOptions {
  /// Topics a client may publish on; empty: clientPublish is off and any client advertise is refused.
  std::set<std::string, std::less<>> publishable_topics;
  /// A text or binary message longer than this is refused with an error status (and otherwise ignored).
  std::size_t max_message_bytes{64 * 1024};
};

/// What the client's message leads to: text frames back to it (statuses), the channels it subscribed to now,
/// and at most one publish.
struct SessionOutput {
  std::vector<std::string> replies;
  std::vector<ChannelId> subscribed;
  std::optional<ClientPublish> publish;
};

/// One client's protocol state: its subscriptions and its advertised channels. Every malformed or refused
/// message is answered with an error status naming what was wrong; nothing a client sends throws.
class Session {
 public:
  Session(std::span<const Channel> channels, SessionOptions options);

  SessionOutput on_text(std::string_view text);
  SessionOutput on_binary(std::span<const std::uint8_t> data);

  /// The client's subscription to `channel`, if it has one (a client subscribes to a channel at most once).
  [[nodiscard]] std::optional<SubscriptionId> subscription_of(ChannelId channel) const;
  [[nodiscard]] std::size_t subscription_count() const noexcept { return subscriptions_.size(); }

 private:
  void subscribe(const nlohmann::json& message, SessionOutput& out);
  void unsubscribe(const nlohmann::json& message, SessionOutput& out);
  void advertise(const nlohmann::json& message, SessionOutput& out);
  void unadvertise(const nlohmann::json& message, SessionOutput& out);
  [[nodiscard]] const Channel* find_channel(ChannelId id) const;

  std::span<const Channel> channels_;
  SessionOptions options_;
  std::map<SubscriptionId, ChannelId> subscriptions_;
  std::map<ChannelId, SubscriptionId> by_channel_;
  std::map<ClientChannelId, std::string> client_channels_;  // id -> DDS topic
};

}  // namespace tt::view
