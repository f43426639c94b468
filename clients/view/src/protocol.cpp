#include "tt/view/protocol.hpp"

#include <limits>
#include <utility>

#include <nlohmann/json.hpp>

namespace tt::view {

namespace {

using nlohmann::json;

// Opcodes of binary frames.
constexpr std::uint8_t kServerMessageData = 0x01;
constexpr std::uint8_t kClientMessageData = 0x01;

void put_le(std::string& out, std::uint64_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xffU));
}

std::uint32_t get_u32_le(std::span<const std::uint8_t> data) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(data[static_cast<std::size_t>(i)]) << (8 * i);
  return v;
}

void error(SessionOutput& out, const std::string& message) {
  out.replies.push_back(status_message(StatusLevel::error, message));
}

/// `value` as a u32 id, or nullopt (the caller says what was wrong).
std::optional<std::uint32_t> as_u32(const json& value) {
  if (!value.is_number_integer()) return std::nullopt;
  const auto v = value.get<std::int64_t>();
  if (v < 0 || v > std::numeric_limits<std::uint32_t>::max()) return std::nullopt;
  return static_cast<std::uint32_t>(v);
}

/// `field` of `object` as a u32 id, or nullopt.
std::optional<std::uint32_t> id_field(const json& object, const char* field) {
  if (!object.is_object()) return std::nullopt;
  const auto it = object.find(field);
  return it == object.end() ? std::nullopt : as_u32(*it);
}

/// `field` of `object` as an array, or nullptr.
const json* array_field(const json& object, const char* field) {
  const auto it = object.find(field);
  return it != object.end() && it->is_array() ? &*it : nullptr;
}

std::string size_refusal(std::size_t size, std::size_t limit) {
  return "message of " + std::to_string(size) + " bytes is over the limit of " + std::to_string(limit) +
         " bytes; ignored";
}

}  // namespace

std::vector<Channel> make_channels(std::span<const Source> sources) {
  std::vector<Channel> channels;
  for (std::size_t i = 0; i < sources.size(); ++i) {
    channels.push_back({cdr_channel(i), sources[i].topic, Encoding::cdr, i});
    channels.push_back({json_channel(i), std::string{kJsonTopicPrefix} + sources[i].topic, Encoding::json, i});
  }
  return channels;
}

std::string status_message(StatusLevel level, std::string_view message) {
  // The message may quote what a client sent (a parse error's "last read" can end inside a UTF-8 sequence):
  // replace what is not UTF-8 rather than throw.
  return json{{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}}.dump(
      -1, ' ', false, json::error_handler_t::replace);
}

std::string server_info_message(const ServerInfo& info) {
  json j{{"op", "serverInfo"},
         {"name", info.name},
         {"capabilities", json::array()},
         {"metadata", info.metadata},
         {"sessionId", info.session_id}};
  if (info.client_publish) {
    j["capabilities"].push_back("clientPublish");
    j["supportedEncodings"] = json::array({"json"});
  }
  return j.dump();
}

std::string advertise_message(std::span<const Channel> channels, std::span<const Source> sources) {
  json list = json::array();
  for (const Channel& c : channels) {
    const Source& s = sources[c.source];
    if (c.encoding == Encoding::cdr) {
      list.push_back({{"id", c.id}, {"topic", c.topic}, {"encoding", "cdr"}, {"schemaName", s.schema_name},
                      {"schema", s.schema}, {"schemaEncoding", "omgidl"}});
    } else {
      // Schemaless JSON: the spec allows an empty schema for the json encoding.
      list.push_back({{"id", c.id}, {"topic", c.topic}, {"encoding", "json"}, {"schemaName", s.schema_name},
                      {"schema", ""}});
    }
  }
  return json{{"op", "advertise"}, {"channels", std::move(list)}}.dump();
}

std::string message_data_frame(SubscriptionId subscription, std::uint64_t receive_time_ns,
                               std::span<const std::uint8_t> payload) {
  std::string frame;
  frame.reserve(kMessageDataHeaderBytes + payload.size());
  frame.push_back(static_cast<char>(kServerMessageData));
  put_le(frame, subscription, 4);
  put_le(frame, receive_time_ns, 8);
  frame.append(reinterpret_cast<const char*>(payload.data()), payload.size());
  return frame;
}

Session::Session(std::span<const Channel> channels, SessionOptions options)
    : channels_{channels}, options_{std::move(options)} {}

const Channel* Session::find_channel(ChannelId id) const {
  for (const Channel& c : channels_) {
    if (c.id == id) return &c;
  }
  return nullptr;
}

std::optional<SubscriptionId> Session::subscription_of(ChannelId channel) const {
  const auto it = by_channel_.find(channel);
  if (it == by_channel_.end()) return std::nullopt;
  return it->second;
}

SessionOutput Session::on_text(std::string_view text) {
  SessionOutput out;
  if (text.size() > options_.max_message_bytes) {
    error(out, size_refusal(text.size(), options_.max_message_bytes));
    return out;
  }
  json message;
  try {
    message = json::parse(text);
  } catch (const json::parse_error& e) {
    error(out, std::string{"bad JSON: "} + e.what());
    return out;
  }
  const auto op = message.is_object() ? message.find("op") : message.end();
  if (!message.is_object() || op == message.end() || !op->is_string()) {
    error(out, "a client message must be a JSON object with a string \"op\"");
    return out;
  }
  const std::string& name = op->get_ref<const std::string&>();
  if (name == "subscribe") {
    subscribe(message, out);
  } else if (name == "unsubscribe") {
    unsubscribe(message, out);
  } else if (name == "advertise") {
    advertise(message, out);
  } else if (name == "unadvertise") {
    unadvertise(message, out);
  } else {
    error(out, "unknown or unsupported op '" + name + "' (tt-view: subscribe, unsubscribe, advertise, unadvertise)");
  }
  return out;
}

void Session::subscribe(const json& message, SessionOutput& out) {
  const json* list = array_field(message, "subscriptions");
  if (list == nullptr) {
    error(out, "subscribe: \"subscriptions\" must be an array of {\"id\", \"channelId\"}");
    return;
  }
  for (const json& item : *list) {
    const auto id = id_field(item, "id");
    const auto channel_id = id_field(item, "channelId");
    if (!id || !channel_id) {
      error(out, "subscribe: each subscription needs a u32 \"id\" and \"channelId\": " + item.dump());
      continue;
    }
    if (find_channel(*channel_id) == nullptr) {
      error(out, "subscribe: no channel " + std::to_string(*channel_id));
    } else if (subscriptions_.contains(*id)) {
      error(out, "subscribe: subscription id " + std::to_string(*id) + " is already in use");
    } else if (by_channel_.contains(*channel_id)) {
      error(out, "subscribe: already subscribed to channel " + std::to_string(*channel_id));
    } else {
      subscriptions_[*id] = *channel_id;
      by_channel_[*channel_id] = *id;
      out.subscribed.push_back(*channel_id);
    }
  }
}

void Session::unsubscribe(const json& message, SessionOutput& out) {
  const json* list = array_field(message, "subscriptionIds");
  if (list == nullptr) {
    error(out, "unsubscribe: \"subscriptionIds\" must be an array of u32");
    return;
  }
  for (const json& item : *list) {
    const auto id = as_u32(item);
    const auto it = id ? subscriptions_.find(*id) : subscriptions_.end();
    if (it == subscriptions_.end()) {
      error(out, "unsubscribe: no subscription " + item.dump());
      continue;
    }
    by_channel_.erase(it->second);
    subscriptions_.erase(it);
  }
}

void Session::advertise(const json& message, SessionOutput& out) {
  if (options_.publishable_topics.empty()) {
    error(out, "advertise: control is off (tt-view was started without --allow-control)");
    return;
  }
  const json* list = array_field(message, "channels");
  if (list == nullptr) {
    error(out, "advertise: \"channels\" must be an array");
    return;
  }
  for (const json& item : *list) {
    const auto id = id_field(item, "id");
    const auto topic = item.is_object() ? item.find("topic") : item.end();
    const auto encoding = item.is_object() ? item.find("encoding") : item.end();
    if (!id || topic == item.end() || !topic->is_string() || encoding == item.end() || !encoding->is_string()) {
      error(out, "advertise: each channel needs a u32 \"id\", a \"topic\" and an \"encoding\": " + item.dump());
    } else if (!options_.publishable_topics.contains(topic->get<std::string>())) {
      std::string allowed;
      for (const std::string& t : options_.publishable_topics) allowed += (allowed.empty() ? "" : ", ") + t;
      error(out, "advertise: clients may publish only on " + allowed + ", not " + topic->get<std::string>());
    } else if (*encoding != "json") {
      error(out, "advertise: encoding " + encoding->dump() + " is not supported (json only)");
    } else if (client_channels_.contains(*id)) {
      error(out, "advertise: client channel " + std::to_string(*id) + " is already advertised");
    } else {
      client_channels_[*id] = topic->get<std::string>();
    }
  }
}

void Session::unadvertise(const json& message, SessionOutput& out) {
  const json* list = array_field(message, "channelIds");
  if (list == nullptr) {
    error(out, "unadvertise: \"channelIds\" must be an array of u32");
    return;
  }
  for (const json& item : *list) {
    const auto id = as_u32(item);
    if (!id || client_channels_.erase(*id) == 0) {
      error(out, "unadvertise: no client channel " + item.dump());
    }
  }
}

SessionOutput Session::on_binary(std::span<const std::uint8_t> data) {
  SessionOutput out;
  if (data.size() > options_.max_message_bytes) {
    error(out, size_refusal(data.size(), options_.max_message_bytes));
    return out;
  }
  if (data.empty() || data[0] != kClientMessageData) {
    error(out, data.empty() ? std::string{"empty binary message"}
                            : "unsupported binary opcode " + std::to_string(data[0]) + " (tt-view: 1, message data)");
    return out;
  }
  if (data.size() < 5) {
    error(out, "client message data of " + std::to_string(data.size()) + " bytes: shorter than its 5-byte header");
    return out;
  }
  const ClientChannelId channel = get_u32_le(data.subspan(1, 4));
  const auto it = client_channels_.find(channel);
  if (it == client_channels_.end()) {
    error(out, "client message data on channel " + std::to_string(channel) + ", which the client did not advertise");
    return out;
  }
  const auto payload = data.subspan(5);
  out.publish = ClientPublish{it->second, std::string{reinterpret_cast<const char*>(payload.data()), payload.size()}};
  return out;
}

}  // namespace tt::view
