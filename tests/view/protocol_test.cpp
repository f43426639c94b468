// tt::view's protocol core without sockets or DDS: the channel table, the server's JSON messages, the binary
// frame against a hand-decoded expectation, every error path of a client's message, and the send queue.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tt/view/options.hpp"
#include "tt/view/protocol.hpp"
#include "tt/view/send_queue.hpp"

namespace tt::view {
namespace {

using nlohmann::json;

const std::vector<Source> kSources{
    {"tt/rig/state", "tt::RigState", "module tt { struct RigState { long long stamp_ns; }; };"},
    {"tt/rig/control", "tt::RigControl", "module tt { struct RigControl { long request; }; };"},
};

json only_status(const SessionOutput& out) {
  EXPECT_EQ(out.replies.size(), 1U);
  EXPECT_FALSE(out.publish);
  return out.replies.empty() ? json{} : json::parse(out.replies.front());
}

void expect_error(const SessionOutput& out, const std::string& fragment) {
  const json status = only_status(out);
  EXPECT_EQ(status["op"], "status");
  EXPECT_EQ(status["level"], 2);
  EXPECT_NE(status["message"].get<std::string>().find(fragment), std::string::npos) << status.dump();
}

class SessionTest : public ::testing::Test {
 protected:
  std::vector<Channel> channels_{make_channels(kSources)};
  Session read_only_{channels_, SessionOptions{}};
  Session control_{channels_, SessionOptions{.publishable_topics = {"tt/rig/control"}, .max_message_bytes = 200}};
};

TEST(Channels, EachSourceIsACdrChannelAndAJsonChannel) {
  const std::vector<Channel> channels = make_channels(kSources);
  ASSERT_EQ(channels.size(), 4U);
  EXPECT_EQ(channels[0].id, 1U);
  EXPECT_EQ(channels[0].topic, "tt/rig/state");
  EXPECT_EQ(channels[0].encoding, Encoding::cdr);
  EXPECT_EQ(channels[1].id, 2U);
  EXPECT_EQ(channels[1].topic, "json/tt/rig/state");
  EXPECT_EQ(channels[1].encoding, Encoding::json);
  EXPECT_EQ(channels[3].source, 1U);
  EXPECT_EQ(cdr_channel(1), channels[2].id);
  EXPECT_EQ(json_channel(1), channels[3].id);
}

TEST(Advertise, CdrChannelsCarryTheOmgIdlSchemaAndJsonChannelsNone) {
  const json a = json::parse(advertise_message(make_channels(kSources), kSources));
  EXPECT_EQ(a["op"], "advertise");
  ASSERT_EQ(a["channels"].size(), 4U);
  EXPECT_EQ(a["channels"][0], (json{{"id", 1}, {"topic", "tt/rig/state"}, {"encoding", "cdr"},
                                    {"schemaName", "tt::RigState"}, {"schema", kSources[0].schema},
                                    {"schemaEncoding", "omgidl"}}));
  EXPECT_EQ(a["channels"][1], (json{{"id", 2}, {"topic", "json/tt/rig/state"}, {"encoding", "json"},
                                    {"schemaName", "tt::RigState"}, {"schema", ""}}));
}

TEST(ServerInfo, ClientPublishOnlyWhenControlIsAllowed) {
  ServerInfo info;
  info.metadata = {{"dds_domain", "7"}};
  info.session_id = "s";
  const json off = json::parse(server_info_message(info));
  EXPECT_EQ(off["op"], "serverInfo");
  EXPECT_EQ(off["capabilities"], json::array());
  EXPECT_FALSE(off.contains("supportedEncodings"));
  EXPECT_EQ(off["metadata"]["dds_domain"], "7");
  EXPECT_EQ(off["sessionId"], "s");
  info.client_publish = true;
  const json on = json::parse(server_info_message(info));
  EXPECT_EQ(on["capabilities"], json::array({"clientPublish"}));
  EXPECT_EQ(on["supportedEncodings"], json::array({"json"}));
}

TEST(MessageData, FrameIsOpcodeSubscriptionTimeThenThePayloadAsItIs) {
  const std::vector<std::uint8_t> cdr{0x00, 0x01, 0x00, 0x00, 0xaa, 0xbb};
  const std::string frame = message_data_frame(0x01020304U, 0x1122334455667788ULL, cdr);
  const std::vector<std::uint8_t> expected{
      0x01,                                            // opcode: message data
      0x04, 0x03, 0x02, 0x01,                          // subscription id, u32 LE
      0x88, 0x77, 0x66, 0x55, 0x44, 0x33, 0x22, 0x11,  // receive time, u64 LE
      0x00, 0x01, 0x00, 0x00, 0xaa, 0xbb};             // CDR_LE encapsulation, then the data
  EXPECT_EQ(std::vector<std::uint8_t>(frame.begin(), frame.end()), expected);
  EXPECT_EQ(frame.size(), kMessageDataHeaderBytes + cdr.size());
}

TEST_F(SessionTest, SubscribeThenUnsubscribe) {
  const SessionOutput out =
      read_only_.on_text(R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":1},{"id":8,"channelId":2}]})");
  EXPECT_TRUE(out.replies.empty());
  EXPECT_EQ(out.subscribed, (std::vector<ChannelId>{1, 2}));
  EXPECT_EQ(read_only_.subscription_of(1), 7U);
  EXPECT_EQ(read_only_.subscription_of(2), 8U);
  EXPECT_FALSE(read_only_.subscription_of(3));
  EXPECT_TRUE(read_only_.on_text(R"({"op":"unsubscribe","subscriptionIds":[7]})").replies.empty());
  EXPECT_FALSE(read_only_.subscription_of(1));
  EXPECT_EQ(read_only_.subscription_count(), 1U);
}

TEST_F(SessionTest, BadJsonIsAnError) { expect_error(read_only_.on_text("{\"op\":"), "bad JSON"); }

TEST_F(SessionTest, AnErrorQuotingHalfAUtf8SequenceIsStillValidJson) {
  expect_error(read_only_.on_text("{\"op\": \xc3"), "bad JSON");  // only_status parses the reply
  EXPECT_TRUE(json::parse(status_message(StatusLevel::error, "\xff\xfe")).is_object());
}

TEST_F(SessionTest, AMessageWithoutAStringOpIsAnError) {
  expect_error(read_only_.on_text("[1,2]"), "string \"op\"");
  expect_error(read_only_.on_text(R"({"op":5})"), "string \"op\"");
  expect_error(read_only_.on_text(R"({"subscriptions":[]})"), "string \"op\"");
}

TEST_F(SessionTest, UnknownOpIsAnError) {
  expect_error(read_only_.on_text(R"({"op":"launchRocket"})"), "unknown or unsupported op 'launchRocket'");
  expect_error(read_only_.on_text(R"({"op":"getParameters","parameterNames":[]})"), "'getParameters'");
}

TEST_F(SessionTest, SubscribingToAnUnknownChannelIsAnErrorAndTheOthersStillSubscribe) {
  expect_error(read_only_.on_text(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":99},{"id":2,"channelId":1}]})"),
               "no channel 99");
  EXPECT_EQ(read_only_.subscription_of(1), 2U);
  EXPECT_FALSE(read_only_.subscription_of(99));
}

TEST_F(SessionTest, SubscriptionIdsAndChannelsAreUsedOnce) {
  (void)read_only_.on_text(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})");
  expect_error(read_only_.on_text(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":2}]})"),
               "subscription id 1 is already in use");
  expect_error(read_only_.on_text(R"({"op":"subscribe","subscriptions":[{"id":2,"channelId":1}]})"),
               "already subscribed to channel 1");
}

TEST_F(SessionTest, MalformedSubscriptionsAreErrors) {
  expect_error(read_only_.on_text(R"({"op":"subscribe"})"), "must be an array");
  expect_error(read_only_.on_text(R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})"), "u32");
  expect_error(read_only_.on_text(R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]})"), "u32");
  expect_error(read_only_.on_text(R"({"op":"subscribe","subscriptions":[{"id":"1","channelId":1}]})"), "u32");
  EXPECT_EQ(read_only_.subscription_count(), 0U);
}

TEST_F(SessionTest, UnsubscribingWhatIsNotSubscribedIsAnError) {
  expect_error(read_only_.on_text(R"({"op":"unsubscribe","subscriptionIds":[3]})"), "no subscription 3");
  expect_error(read_only_.on_text(R"({"op":"unsubscribe"})"), "must be an array");
}

TEST_F(SessionTest, OversizeMessagesAreRefusedUnread) {
  const std::string huge = R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}],"pad":")" +
                           std::string(300, 'x') + "\"}";
  expect_error(control_.on_text(huge), "over the limit of 200 bytes");
  EXPECT_FALSE(control_.subscription_of(1));
  expect_error(control_.on_binary(std::vector<std::uint8_t>(201, 0x01)), "over the limit of 200 bytes");
}

TEST_F(SessionTest, AdvertiseIsRefusedWhenControlIsOff) {
  expect_error(read_only_.on_text(R"({"op":"advertise","channels":[{"id":1,"topic":"tt/rig/control","encoding":"json","schemaName":"tt::RigControl"}]})"),
               "without --allow-control");
  expect_error(read_only_.on_binary(std::vector<std::uint8_t>{0x01, 1, 0, 0, 0, '{', '}'}), "did not advertise");
}

TEST_F(SessionTest, ClientPublishOnAnAdvertisedControlTopic) {
  EXPECT_TRUE(control_.on_text(R"({"op":"advertise","channels":[{"id":5,"topic":"tt/rig/control","encoding":"json","schemaName":"tt::RigControl"}]})")
                  .replies.empty());
  const std::string body = R"({"request":"estop"})";
  std::vector<std::uint8_t> frame{0x01, 5, 0, 0, 0};
  frame.insert(frame.end(), body.begin(), body.end());
  const SessionOutput out = control_.on_binary(frame);
  EXPECT_TRUE(out.replies.empty());
  ASSERT_TRUE(out.publish);
  EXPECT_EQ(out.publish->topic, "tt/rig/control");
  EXPECT_EQ(out.publish->payload, body);
  EXPECT_TRUE(control_.on_text(R"({"op":"unadvertise","channelIds":[5]})").replies.empty());
  expect_error(control_.on_binary(frame), "did not advertise");
}

TEST_F(SessionTest, AdvertiseChecksTopicEncodingAndIds) {
  expect_error(control_.on_text(R"({"op":"advertise","channels":[{"id":1,"topic":"tt/ik/command","encoding":"json"}]})"),
               "only on tt/rig/control");
  expect_error(control_.on_text(R"({"op":"advertise","channels":[{"id":1,"topic":"tt/rig/control","encoding":"cdr"}]})"),
               "json only");
  expect_error(control_.on_text(R"({"op":"advertise","channels":[{"topic":"tt/rig/control"}]})"), "needs a u32");
  (void)control_.on_text(R"({"op":"advertise","channels":[{"id":1,"topic":"tt/rig/control","encoding":"json"}]})");
  expect_error(control_.on_text(R"({"op":"advertise","channels":[{"id":1,"topic":"tt/rig/control","encoding":"json"}]})"),
               "already advertised");
  expect_error(control_.on_text(R"({"op":"unadvertise","channelIds":[9]})"), "no client channel 9");
}

TEST_F(SessionTest, MalformedBinaryMessagesAreErrors) {
  expect_error(read_only_.on_binary({}), "empty binary message");
  expect_error(read_only_.on_binary(std::vector<std::uint8_t>{0x02, 0, 0, 0, 0}), "unsupported binary opcode 2");
  expect_error(read_only_.on_binary(std::vector<std::uint8_t>{0x01, 0, 0}), "shorter than its 5-byte header");
}

QueuedFrame frame(ChannelId channel, char tag, std::size_t size = 10) { return {channel, std::string(size, tag)}; }

TEST(SendQueue, AFullQueueDropsTheOldestFrameOfTheSameChannel) {
  SendQueue q{3, 1000};
  q.push(frame(1, 'a'));  // a slow channel's one frame
  q.push(frame(2, 'b'));
  q.push(frame(2, 'c'));
  q.push(frame(2, 'd'));  // over 3 frames: the oldest of channel 2 ('b') goes, channel 1 keeps its place
  EXPECT_EQ(q.size(), 3U);
  EXPECT_EQ(q.dropped(), 1U);
  EXPECT_EQ(q.pop()->bytes.front(), 'a');
  EXPECT_EQ(q.pop()->bytes.front(), 'c');
  EXPECT_EQ(q.pop()->bytes.front(), 'd');
  EXPECT_FALSE(q.pop());
  EXPECT_EQ(q.bytes(), 0U);
}

TEST(SendQueue, ANewChannelWithNoFrameQueuedDisplacesTheOldestOfAll) {
  SendQueue q{2, 1000};
  q.push(frame(1, 'a'));
  q.push(frame(2, 'b'));
  q.push(frame(3, 'c'));
  EXPECT_EQ(q.dropped(), 1U);
  EXPECT_EQ(q.pop()->bytes.front(), 'b');
  EXPECT_EQ(q.pop()->bytes.front(), 'c');
}

TEST(SendQueue, TheByteBoundHoldsToo) {
  SendQueue q{100, 25};
  q.push(frame(1, 'a'));
  q.push(frame(1, 'b'));
  q.push(frame(1, 'c'));  // 30 bytes > 25
  EXPECT_EQ(q.size(), 2U);
  EXPECT_EQ(q.bytes(), 20U);
  q.push(frame(1, 'd', 40));  // a frame larger than the bound is dropped, and only it
  EXPECT_EQ(q.size(), 2U);
  EXPECT_EQ(q.dropped(), 2U);
}

TEST(StallWatch, DropsAClientOnlyAfterAnUnbrokenBacklog) {
  using namespace std::chrono_literals;
  StallWatch watch{1s};
  const auto t0 = std::chrono::steady_clock::time_point{};
  EXPECT_FALSE(watch.update(t0, true));
  EXPECT_FALSE(watch.update(t0 + 900ms, true));
  EXPECT_FALSE(watch.update(t0 + 950ms, false));  // caught up: the clock starts again
  EXPECT_FALSE(watch.update(t0 + 1500ms, true));
  EXPECT_FALSE(watch.update(t0 + 2400ms, true));
  EXPECT_TRUE(watch.update(t0 + 2600ms, true));
}

TEST(Options, ListenTakesAnAddressAndAPort) {
  ViewOptions o;
  parse_listen("127.0.0.1:9000", o);
  EXPECT_EQ(o.address, "127.0.0.1");
  EXPECT_EQ(o.port, 9000);
  parse_listen("[::1]:0", o);
  EXPECT_EQ(o.address, "::1");
  EXPECT_EQ(o.port, 0);
  EXPECT_THROW(parse_listen("127.0.0.1", o), std::invalid_argument);
  EXPECT_THROW(parse_listen("127.0.0.1:70000", o), std::invalid_argument);
  EXPECT_THROW(parse_listen("127.0.0.1:80x", o), std::invalid_argument);
  EXPECT_THROW(parse_listen(":80", o), std::invalid_argument);
}

TEST(Options, DefaultsAndRefusals) {
  const ViewOptions d = parse_view_options({});
  EXPECT_EQ(d.address, "127.0.0.1");
  EXPECT_EQ(d.port, 8765);
  EXPECT_FALSE(d.allow_control);
  const ViewOptions c = parse_view_options({"--allow-control", "--topic-prefix", "shadow", "--max-clients", "3"});
  EXPECT_TRUE(c.allow_control);
  EXPECT_EQ(c.topic_prefix, "shadow");
  EXPECT_EQ(c.max_clients, 3U);
  EXPECT_THROW((void)parse_view_options({"--max-clients", "2.5"}), std::invalid_argument);
  EXPECT_THROW((void)parse_view_options({"--bogus"}), std::invalid_argument);
}

}  // namespace
}  // namespace tt::view
