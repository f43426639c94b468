// tt-record and tt-replay between real processes (label dds/replay), checked against an independent reader
// (Foxglove's Node libraries) and against the samples this test published. Domains 50..56 and 187.
#include <gtest/gtest.h>

#include <cstdlib>

#include <filesystem>
#include <fstream>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <sstream>
#include <thread>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "process.hpp"
#include "sample_values.hpp"
#include "tt/dds/endpoint.hpp"
#include "tt/dds/participant.hpp"
#include "tt/mcap/mcap.hpp"
#include "tt/msgs/ActuatorCommandPubSubTypes.h"
#include "tt/msgs/AlarmPubSubTypes.h"
#include "tt/msgs/GoalPubSubTypes.h"
#include "tt/msgs/GoalStatusPubSubTypes.h"
#include "tt/msgs/HealthPubSubTypes.h"
#include "tt/msgs/IkStatusPubSubTypes.h"
#include "tt/msgs/RigControlPubSubTypes.h"
#include "tt/msgs/RigDescriptionPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/SetpointPubSubTypes.h"
#include "tt/msgs/TwinTruthPubSubTypes.h"
#include "tt/msgs/topics.hpp"
#include "tt/record/topics.hpp"
#include "work_dir.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using json = nlohmann::json;

// Every topic with its type, RigDescription first.
using AllTypes = std::tuple<tt::RigDescriptionPubSubType, tt::GoalPubSubType, tt::GoalStatusPubSubType,
                            tt::SetpointPubSubType, tt::ActuatorCommandPubSubType, tt::IkStatusPubSubType,
                            tt::RigStatePubSubType, tt::RigControlPubSubType, tt::TwinTruthPubSubType,
                            tt::HealthPubSubType, tt::AlarmPubSubType>;
constexpr std::size_t kTypes = std::tuple_size_v<AllTypes>;
constexpr std::size_t kPerTopic = 3;

template <class F> void for_each_type(F&& f) {
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (f(std::integral_constant<std::size_t, I>{}, static_cast<std::tuple_element_t<I, AllTypes>*>(nullptr)), ...);
  }(std::make_index_sequence<kTypes>{});
}

std::string topic_of(std::size_t i) { return std::string{tt::record::topic_types()[i].topic}; }

// A tuple of endpoints (Writer or Reader), one per topic of AllTypes.
template <template <class> class Endpoint> auto make_all(tt::dds::Participant& participant) {
  return [&]<std::size_t... I>(std::index_sequence<I...>) {
    return std::make_tuple(std::make_unique<Endpoint<std::tuple_element_t<I, AllTypes>>>(participant, topic_of(I))...);
  }(std::make_index_sequence<kTypes>{});
}

// A sample as JSON for the Node reader: 64-bit integers as decimal strings (JS numbers would round them).
template <class T> json to_json(const T& value) {
  using tt::test::is_std_array;
  using tt::test::is_std_vector;
  using tt::test::is_struct;
  if constexpr (is_struct<T>::value) {
    json o = json::object();
    tt::test::for_each_field(static_cast<const T*>(nullptr),
                             [&](const char* member, auto accessor) { o[member] = to_json(accessor(value)); });
    return o;
  } else if constexpr (is_std_array<T>::value || is_std_vector<T>::value) {
    json a = json::array();
    for (const auto& e : value) a.push_back(to_json(e));
    return a;
  } else if constexpr (std::is_enum_v<T>) {
    return static_cast<std::uint32_t>(value);
  } else if constexpr (std::is_integral_v<T> && sizeof(T) == 8) {
    return std::to_string(value);
  } else {
    return value;
  }
}

fs::path work_dir() {
  static const fs::path dir = tt::test::make_work_dir("tt_record_test_");
  return dir;
}
::testing::Environment* const kCleanup =
    ::testing::AddGlobalTestEnvironment(new tt::test::RemoveWorkDirOnSuccess{work_dir()});

tt::dds::DdsOptions dds(int domain) {
  tt::dds::DdsOptions o;
  o.profile_file = TT_LOCAL_PROFILE;
  o.domain_id = domain;
  return o;
}

std::vector<std::string> dds_args(int domain) {
  return {"--profile-file", TT_LOCAL_PROFILE, "--domain", std::to_string(domain)};
}

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// What the fixture published: per topic, the samples (as written, header filled) and their CDR bytes.
struct Published {
  json expected = json::object();
  std::vector<std::vector<tt::mcap::Bytes>> cdr = std::vector<std::vector<tt::mcap::Bytes>>(kTypes);
  std::tuple<std::vector<tt::RigDescription>, std::vector<tt::Goal>, std::vector<tt::GoalStatus>,
             std::vector<tt::Setpoint>, std::vector<tt::ActuatorCommand>, std::vector<tt::IkStatus>,
             std::vector<tt::RigState>, std::vector<tt::RigControl>, std::vector<tt::TwinTruth>,
             std::vector<tt::Health>, std::vector<tt::Alarm>>
      samples;
};

class Recording : public ::testing::Test {
 protected:
  // One recording for the suite: a fake publisher of every type into tt-record (domain 50). The description
  // first, then a pause, then kPerTopic samples of every other topic, so a --start of 0.3 s lies in between.
  static void SetUpTestSuite() {
    if (!file_.empty()) return;  // BadFile, derived, shares it
    file_ = work_dir() / "every_type.mcap";
    tt::test::Process recorder{with({TT_RECORD_EXE, "--out", file_.string(), "--chunk-size", "2048"}, dds_args(50)),
                               work_dir() / "recorder.log"};
    tt::dds::Participant participant{dds(50), "tt-record-test-publisher"};
    auto writers = make_all<tt::dds::Writer>(participant);
    bool matched = true;
    std::apply([&](auto&... w) { ((matched = w->wait_for_readers(1, 15s) && matched), ...); }, writers);
    ASSERT_TRUE(matched) << "tt-record did not match every topic:\n" << recorder.output();

    published_.expected["topics"] = json::object();
    published_.expected["first_topic"] = topic_of(0);
    for_each_type([&](auto index, auto* type) {
      using PubSub = std::remove_pointer_t<decltype(type)>;
      using T = typename PubSub::type;
      constexpr std::size_t I = decltype(index)::value;
      if (I == 1) std::this_thread::sleep_for(600ms);  // the gap the --start test uses
      auto& writer = *std::get<I>(writers);
      json list = json::array();
      const std::size_t count = I == 0 ? 1 : kPerTopic;
      for (std::size_t k = 0; k < count; ++k) {
        T sample = tt::test::make_sample<T>(I * 10 + k);
        // Stamps fall as k rises: a sim-time replay must put them back in order.
        sample.header().stamp_ns(static_cast<std::int64_t>(1'000'000 * (I + 1) + 100 - k));
        ASSERT_TRUE(writer.write(sample));  // fills header.seq and writer_id
        PubSub pubsub;
        eprosima::fastrtps::rtps::SerializedPayload_t payload{pubsub.getSerializedSizeProvider(&sample)()};
        ASSERT_TRUE(pubsub.serialize(&sample, &payload));
        published_.cdr[I].emplace_back(payload.data, payload.data + payload.length);
        std::get<I>(published_.samples).push_back(sample);
        list.push_back(to_json(sample));
        std::this_thread::sleep_for(5ms);
      }
      published_.expected["topics"][topic_of(I)] = list;
      // Fast DDS 2.9's wait_for_acknowledgments does not return on a writer with a lifespan (tt/ik/command)
      // once the samples expired; the recorder has taken them long before the SIGINT below either way.
      if (topic_of(I) != tt::topics::kActuatorCommand) {
        EXPECT_TRUE(writer.wait_for_acknowledgments(10s)) << topic_of(I);
      }
    });
    std::this_thread::sleep_for(300ms);
    recorder.signal(SIGINT);
    auto code = recorder.wait(15s);
    ASSERT_TRUE(code) << "tt-record did not stop on SIGINT";
    ASSERT_EQ(*code, 0) << recorder.output();
    std::ofstream{work_dir() / "expected.json"} << published_.expected.dump(1);
  }

  static std::pair<int, std::string> node_check(const fs::path& file, bool with_expected = true) {
    std::vector<std::string> args{TT_NODE, std::string{TT_RECORD_JS_DIR} + "/check_mcap.js", file.string()};
    if (with_expected) args.push_back((work_dir() / "expected.json").string());
    return tt::test::run(args, work_dir() / "node.log");
  }
  /// The independent reader is a second implementation, not an extra: without node the check fails, naming what
  /// is missing, unless TT_ALLOW_SKIP=1 (a developer's machine), where it is a skip that ctest reports as one.
  static bool node_allowed_missing() {
    const char* allow = std::getenv("TT_ALLOW_SKIP");
    return allow != nullptr && std::string{allow} == "1";
  }
  static void require_node() {
    if (std::string{TT_NODE}.empty()) {
      if (node_allowed_missing()) GTEST_SKIP() << "node is not installed: the independent-reader check is skipped";
      FAIL() << "node is not installed (deploy/setup.sh installs it): the independent reader cannot run; "
                "TT_ALLOW_SKIP=1 makes this a skip";
    }
    ASSERT_TRUE(fs::exists(std::string{TT_RECORD_JS_DIR} + "/node_modules/@mcap/core"))
        << "the reader's npm packages are missing: run deploy/setup.sh (npm ci in tests/record/js)";
  }

  // Replays `file` with `args` into typed readers of every topic (domain `domain`); returns the exit code and
  // output, and fills what each topic received.
  struct Received {
    std::tuple<std::vector<tt::RigDescription>, std::vector<tt::Goal>, std::vector<tt::GoalStatus>,
               std::vector<tt::Setpoint>, std::vector<tt::ActuatorCommand>, std::vector<tt::IkStatus>,
               std::vector<tt::RigState>, std::vector<tt::RigControl>, std::vector<tt::TwinTruth>,
               std::vector<tt::Health>, std::vector<tt::Alarm>>
        samples;
    int code{-1};
    std::string output;
  };
  static Received replay(const fs::path& file, int domain, std::vector<std::string> extra) {
    Received got;
    tt::dds::Participant participant{dds(domain), "tt-replay-test-subscriber"};
    auto readers = make_all<tt::dds::Reader>(participant);
    auto args = with({TT_REPLAY_EXE, file.string(), "--wait-readers", "10"}, dds_args(domain));
    std::tie(got.code, got.output) = tt::test::run(with(args, extra), work_dir() / "replay.log");
    // The replay waited for acknowledgments before exiting: everything is in the readers' queues.
    std::this_thread::sleep_for(100ms);
    for_each_type([&](auto index, auto*) {
      constexpr std::size_t I = decltype(index)::value;
      std::get<I>(readers)->take_all([&](const auto& s, const auto&) { std::get<I>(got.samples).push_back(s); });
    });
    return got;
  }

  static inline fs::path file_;
  static inline Published published_;
};

TEST_F(Recording, TheIndependentReaderDecodesEveryPublishedValue) {
  require_node();
  auto [code, out] = node_check(file_);
  EXPECT_EQ(code, 0) << out;
  // The description once, kPerTopic samples of every other topic.
  const std::string messages = "\"messages\":" + std::to_string(1 + (kTypes - 1) * kPerTopic);
  EXPECT_NE(out.find(messages), std::string::npos) << out;
}

TEST_F(Recording, MessagesAreTheBytesThatTravelledDescriptionFirst) {
  const auto r = tt::mcap::Reader::open(file_);
  ASSERT_TRUE(r.intact()) << r.problems().front();
  ASSERT_EQ(r.messages().size(), 1 + (kTypes - 1) * kPerTopic);
  EXPECT_EQ(r.channels().at(r.messages().front().channel_id).topic, "tt/rig/description");
  EXPECT_GT(r.chunk_count(), 1U);  // 2 KiB chunks
  std::vector<std::size_t> seen(kTypes, 0);
  std::uint64_t previous_log = 0;
  for (const auto& m : r.messages()) {
    const std::string& topic = r.channels().at(m.channel_id).topic;
    std::size_t i = 0;
    while (topic_of(i) != topic) ++i;
    ASSERT_LT(seen[i], published_.cdr[i].size()) << topic;
    // On the wire the payload is padded to a multiple of 4 bytes (RTPS); the recording keeps those bytes.
    const auto& sent = published_.cdr[i][seen[i]];
    ASSERT_EQ(m.data.size(), (sent.size() + 3) / 4 * 4) << topic << " #" << seen[i];
    EXPECT_TRUE(std::equal(sent.begin(), sent.end(), m.data.begin())) << topic << " #" << seen[i];
    EXPECT_TRUE(std::all_of(m.data.begin() + static_cast<std::ptrdiff_t>(sent.size()), m.data.end(),
                            [](std::uint8_t b) { return b == 0; }));
    ++seen[i];
    EXPECT_GE(m.log_time, previous_log);
    previous_log = m.log_time;
    // publish time: the writer's source timestamp, shortly before reception.
    EXPECT_LE(m.publish_time, m.log_time + 1'000'000U);
    EXPECT_GT(m.publish_time + 5'000'000'000U, m.log_time);
  }
  const auto& state = r.channels().at(6);
  EXPECT_EQ(state.topic, "tt/rig/state");
  EXPECT_EQ(state.message_encoding, "cdr");
  EXPECT_EQ(state.metadata.at("reliability"), "reliable");
  EXPECT_EQ(r.channels().at(0).metadata.at("durability"), "transient_local");
  EXPECT_EQ(r.channels().at(8).metadata.at("reliability"), "best_effort");  // tt/twin/truth
  EXPECT_EQ(r.schemas().at(state.schema_id).name, "tt::RigState");
  EXPECT_EQ(r.schemas().at(state.schema_id).encoding, "omgidl");
}

TEST_F(Recording, ReplayPublishesEverySampleAsRecorded) {
  auto got = replay(file_, 51, {"--rate", "4"});
  ASSERT_EQ(got.code, 0) << got.output;
  for_each_type([&](auto index, auto*) {
    constexpr std::size_t I = decltype(index)::value;
    const auto& sent = std::get<I>(published_.samples);
    // A keyed topic (tt/plan/goal_status) is taken instance by instance: compare in writer order (seq).
    auto received = std::get<I>(got.samples);
    std::sort(received.begin(), received.end(),
              [](const auto& a, const auto& b) { return a.header().seq() < b.header().seq(); });
    ASSERT_EQ(received.size(), sent.size()) << topic_of(I);
    for (std::size_t k = 0; k < sent.size(); ++k) {
      auto d = tt::test::differences(sent[k], received[k]);
      EXPECT_TRUE(d.empty()) << topic_of(I) << " #" << k << ": " << d.front();
    }
  });
}

TEST_F(Recording, ReplayFromAnOffsetRedeliversTheDescriptionOnly) {
  auto got = replay(file_, 52, {"--start", "0.3"});
  ASSERT_EQ(got.code, 0) << got.output;
  ASSERT_EQ(std::get<0>(got.samples).size(), 1U) << "the transient-local description before the offset";
  EXPECT_TRUE(tt::test::differences(std::get<0>(published_.samples)[0], std::get<0>(got.samples)[0]).empty());
  EXPECT_EQ(std::get<6>(got.samples).size(), kPerTopic);
  // --duration cuts the end: the window [0.3 s, 0.7 s) holds the goals (written 0.6 s after the description's
  // acknowledgment, 5 ms apart: measured at 0.61-0.63 s at load 8, so a window ending at 0.62 s lost one) and
  // not tt/health, the last topic (after 8 topics of 3 samples 5 ms apart, each acknowledged: >= 0.76 s).
  auto cut = replay(file_, 53, {"--start", "0.3", "--duration", "0.4"});
  ASSERT_EQ(cut.code, 0) << cut.output;
  EXPECT_EQ(std::get<1>(cut.samples).size(), kPerTopic);       // tt/plan/goal right after the pause
  EXPECT_LT(std::get<9>(cut.samples).size(), kPerTopic);       // tt/health, last, left out
}

TEST_F(Recording, SimTimeReplayIsInStampOrder) {
  auto got = replay(file_, 54, {"--sim-time"});
  ASSERT_EQ(got.code, 0) << got.output;
  const auto& states = std::get<6>(got.samples);
  ASSERT_EQ(states.size(), kPerTopic);
  // Published with falling stamps; replayed by stamp: rising.
  for (std::size_t k = 1; k < states.size(); ++k) {
    EXPECT_LT(states[k - 1].header().stamp_ns(), states[k].header().stamp_ns());
  }
}

// Bad files: each one gives a clear message and a non-zero exit from both tt-replay and the Node reader.
class BadFile : public Recording {
 protected:
  static fs::path make(const std::string& name, const std::function<void(tt::mcap::Bytes&)>& damage) {
    std::ifstream in{file_, std::ios::binary};
    tt::mcap::Bytes bytes{std::istreambuf_iterator<char>{in}, std::istreambuf_iterator<char>{}};
    damage(bytes);
    fs::path p = work_dir() / name;
    std::ofstream{p, std::ios::binary}.write(reinterpret_cast<const char*>(bytes.data()),
                                             static_cast<std::streamsize>(bytes.size()));
    return p;
  }
};

TEST_F(BadFile, TruncatedIsReportedAndTheIntactPartReplayed) {
  const auto r = tt::mcap::Reader::open(file_);
  const std::uint64_t cut = r.chunk_indexes().at(1).chunk_start_offset + r.chunk_indexes().at(1).chunk_length + 20;
  fs::path p = make("truncated.mcap", [&](auto& b) { b.resize(cut); });
  auto got = replay(p, 55, {"--rate", "8"});
  EXPECT_EQ(got.code, 2) << got.output;
  EXPECT_NE(got.output.find("truncated"), std::string::npos) << got.output;
  EXPECT_EQ(std::get<0>(got.samples).size(), 1U) << "the description is in the intact part";
  if (!std::string{TT_NODE}.empty()) {
    auto [code, out] = node_check(p, false);
    EXPECT_EQ(code, 2) << out;
  } else if (!node_allowed_missing()) {
    ADD_FAILURE() << "node is not installed: the independent reader's verdict on the truncated file is missing";
  }
}

TEST_F(BadFile, BadCrcNotMcapAndUnknownSchemaGiveAClearMessage) {
  const auto r = tt::mcap::Reader::open(file_);
  const auto& chunk = r.chunk_indexes().at(0);
  // The chunk's stored uncompressed_crc (after opcode, length and three u64 fields) is damaged: a flipped bit
  // inside the zstd data can land where the decompressed bytes do not change (then only the data section CRC,
  // which the Node reader does not check, sees it), so which reader notices would depend on the recording.
  fs::path crc = make("bad_crc.mcap", [&](auto& b) { b[chunk.chunk_start_offset + 1 + 8 + 3 * 8] ^= 0x10; });
  auto [crc_code, crc_out] = tt::test::run(with({TT_REPLAY_EXE, crc.string(), "--wait-readers", "0"}, dds_args(55)),
                                           work_dir() / "bad.log");
  EXPECT_EQ(crc_code, 2) << crc_out;
  EXPECT_NE(crc_out.find("CRC"), std::string::npos) << crc_out;

  fs::path text = work_dir() / "not_mcap.mcap";
  std::ofstream{text} << "this is not a recording\n";
  auto [text_code, text_out] = tt::test::run(with({TT_REPLAY_EXE, text.string()}, dds_args(55)), work_dir() / "bad.log");
  EXPECT_EQ(text_code, 1) << text_out;
  EXPECT_NE(text_out.find("not an MCAP file"), std::string::npos) << text_out;

  fs::path unknown = work_dir() / "unknown_schema.mcap";
  {
    tt::mcap::Writer w{unknown, {}};
    auto s = w.add_schema("acme::Widget", "omgidl", "module acme { struct Widget { long x; }; };");
    auto c = w.add_channel(s, "acme/widget", "cdr", {});
    const std::uint8_t cdr[8] = {0, 1, 0, 0, 7, 0, 0, 0};
    w.write(c, 1, 1, cdr);
    w.close();
  }
  auto [u_code, u_out] = tt::test::run(with({TT_REPLAY_EXE, unknown.string(), "--wait-readers", "0"}, dds_args(55)),
                                       work_dir() / "bad.log");
  EXPECT_EQ(u_code, 2) << u_out;
  EXPECT_NE(u_out.find("unknown schema 'acme::Widget'"), std::string::npos) << u_out;

  auto [missing_code, missing_out] =
      tt::test::run(with({TT_REPLAY_EXE, (work_dir() / "nope.mcap").string()}, dds_args(55)), work_dir() / "bad.log");
  EXPECT_EQ(missing_code, 1) << missing_out;
  EXPECT_NE(missing_out.find("cannot open"), std::string::npos) << missing_out;

  if (!std::string{TT_NODE}.empty()) {
    EXPECT_EQ(node_check(crc, false).first, 2);
    EXPECT_EQ(node_check(text, false).first, 2);
  } else if (!node_allowed_missing()) {
    ADD_FAILURE() << "node is not installed: the independent reader's verdict on the bad files is missing";
  }
}

// A recorder killed without warning (SIGKILL: no handler, no summary, no footer) loses at most its last
// --chunk-duration (+ one 0.1 s tick): the intact part of the file holds, value for value and in order, every
// message published until then. The stream (200 RigStates/s, ~70 kB/s) never fills a 1 MiB chunk in the run,
// so without the time bound nothing at all would be on disk.
TEST(RecordCrash, SigkillLosesAtMostTheLastChunkDuration) {
  using SteadyClock = std::chrono::steady_clock;
  constexpr double kChunkDuration = 0.5;
  const fs::path file = work_dir() / "killed.mcap";
  tt::test::Process recorder{with({TT_RECORD_EXE, "--out", file.string(), "--topics", std::string{tt::topics::kRigState},
                                   "--chunk-duration", std::to_string(kChunkDuration), "--description-wait", "0"},
                                  dds_args(56)),
                             work_dir() / "killed.log"};
  tt::dds::Participant participant{dds(56), "tt-record-crash-publisher"};
  tt::dds::Writer<tt::RigStatePubSubType> writer{participant, std::string{tt::topics::kRigState}};
  ASSERT_TRUE(writer.wait_for_readers(1, 15s)) << recorder.output();

  std::vector<tt::RigState> sent;
  std::vector<SteadyClock::time_point> sent_at;
  const auto start = SteadyClock::now();
  for (std::uint64_t k = 0; SteadyClock::now() - start < 3s; ++k) {
    tt::RigState sample = tt::test::make_sample<tt::RigState>(k);
    sample.header().stamp_ns(static_cast<std::int64_t>(k));
    ASSERT_TRUE(writer.write(sample));  // fills header.seq and writer_id
    sent.push_back(sample);
    sent_at.push_back(SteadyClock::now());
    std::this_thread::sleep_for(5ms);
  }
  const auto killed_at = SteadyClock::now();
  recorder.signal(SIGKILL);
  ASSERT_TRUE(recorder.wait(5s));

  const auto r = tt::mcap::Reader::open(file);
  EXPECT_FALSE(r.intact()) << "a killed recorder wrote no footer, so the file must read as damaged";
  std::vector<const tt::mcap::Message*> recovered;
  for (const auto& m : r.messages())
    if (r.channels().at(m.channel_id).topic == tt::topics::kRigState) recovered.push_back(&m);
  ASSERT_LE(recovered.size(), sent.size());
  for (std::size_t i = 0; i < recovered.size(); ++i) {
    // Compared as values: CDR's alignment padding is not initialised by the serializer, so the bytes of two
    // serializations of one sample may differ there.
    tt::mcap::Bytes cdr = recovered[i]->data;
    eprosima::fastrtps::rtps::SerializedPayload_t payload;
    payload.data = cdr.data();
    payload.length = static_cast<std::uint32_t>(cdr.size());
    payload.max_size = payload.length;
    tt::RigState got;
    const bool decoded = tt::RigStatePubSubType{}.deserialize(&payload, &got);
    payload.data = nullptr;  // not the payload's to free
    ASSERT_TRUE(decoded) << "message " << i;
    ASSERT_EQ(got, sent[i]) << "message " << i << " is not the one published";
  }
  // Published before this instant, the message must be on disk: the time bound, one tick of the recorder's
  // 0.1 s timer, and 0.15 s for delivery and scheduling on a loaded machine.
  const auto must_have = killed_at - std::chrono::duration<double>(kChunkDuration + 0.1 + 0.15);
  const auto due = static_cast<std::size_t>(
      std::count_if(sent_at.begin(), sent_at.end(), [&](SteadyClock::time_point t) { return t < must_have; }));
  ASSERT_GT(due, 0u) << "nothing was published early enough to be due on disk";
  EXPECT_GE(recovered.size(), due) << "of " << sent.size() << " published\n" << recorder.output();
  EXPECT_GT(due, 0U) << "the stream ran 3 s: over 2 s of it was due";
  std::printf("SIGKILL after %zu messages: %zu recovered (%.2f s of the stream lost)\n", sent.size(),
              recovered.size(), static_cast<double>(sent.size() - recovered.size()) * 3.0 / static_cast<double>(sent.size()));
}

TEST(RecordCli, BadOptionsAreRefusedWithAMessage) {
  const fs::path log = work_dir() / "cli.log";
  auto [c1, o1] = tt::test::run({TT_RECORD_EXE, "--compression", "gzip", "--domain", "55"}, log);
  EXPECT_EQ(c1, 1);
  EXPECT_NE(o1.find("unknown compression"), std::string::npos) << o1;
  auto [c2, o2] = tt::test::run({TT_RECORD_EXE, "--topics", "tt/rig/stat", "--domain", "55"}, log);
  EXPECT_EQ(c2, 1);
  EXPECT_NE(o2.find("unknown topic 'tt/rig/stat'"), std::string::npos) << o2;
  auto [c3, o3] = tt::test::run({TT_REPLAY_EXE, "--rate", "0"}, log);
  EXPECT_EQ(c3, 1);
  EXPECT_NE(o3.find("no recording given"), std::string::npos) << o3;
}

}  // namespace

namespace {

template <class PubSubType> typename PubSubType::type decode(const tt::mcap::Bytes& bytes) {
  tt::mcap::Bytes cdr = bytes;
  eprosima::fastrtps::rtps::SerializedPayload_t payload;
  payload.data = cdr.data();
  payload.length = static_cast<std::uint32_t>(cdr.size());
  payload.max_size = payload.length;
  typename PubSubType::type out;
  const bool decoded = PubSubType{}.deserialize(&payload, &out);
  payload.data = nullptr;  // not the payload's to free
  if (!decoded) throw std::runtime_error("undecodable sample in the recording");
  return out;
}

// A recorder that cannot keep up loses, and says how much. tt-record is stopped (SIGSTOP) while a best-effort
// keep-last-1 stream (tt/twin/truth's QoS) is published far faster than anything takes it, then resumed: the
// samples of the stall are dropped by the transport or overwritten in the reader's history. The oracle is the
// publisher: what it sent minus what the file holds must equal the recorder's "missed" count exactly, in its
// printed table and in the file's "tt-record loss" metadata; and, counted independently, the gaps in the
// header.seq numbers in the file (our writer numbers them, not RTPS). Before the stall and after it samples go
// 10 ms apart, so that the first and the last sample are recorded: a loss before the first or after the last
// sample taken from a writer is invisible to any reader (the test checks that this is not the case here).
// Domain 187.
TEST(RecordLoss, AStalledRecorderCountsWhatItMissedExactly) {
  constexpr int kDomain = 187;
  constexpr std::uint64_t kBurst = 20'000;
  const fs::path file = work_dir() / "lossy.mcap";
  tt::test::Process recorder{with({TT_RECORD_EXE, "--out", file.string(), "--topics", std::string{tt::topics::kTwinTruth},
                                   "--description-wait", "0"},
                                  dds_args(kDomain)),
                             work_dir() / "lossy.log"};
  tt::dds::Participant participant{dds(kDomain), "tt-record-loss-publisher"};
  tt::dds::Writer<tt::TwinTruthPubSubType> writer{participant, std::string{tt::topics::kTwinTruth}};
  ASSERT_TRUE(writer.wait_for_readers(1, 15s)) << recorder.output();
  std::this_thread::sleep_for(300ms);  // the reader matched the writer both ways before the first sample
  auto slowly = [&](int n) {
    for (int k = 0; k < n; ++k) {
      tt::TwinTruth sample = tt::test::make_sample<tt::TwinTruth>(static_cast<std::uint64_t>(k));
      ASSERT_TRUE(writer.write(sample));
      std::this_thread::sleep_for(10ms);
    }
  };
  slowly(20);
  std::this_thread::sleep_for(300ms);
  recorder.signal(SIGSTOP);
  tt::TwinTruth burst = tt::test::make_sample<tt::TwinTruth>(0);
  for (std::uint64_t k = 0; k < kBurst; ++k) (void)writer.write(burst);
  recorder.signal(SIGCONT);
  std::this_thread::sleep_for(500ms);
  slowly(20);
  std::this_thread::sleep_for(500ms);
  const std::uint64_t sent = writer.last_seq();
  recorder.signal(SIGINT);
  const auto code = recorder.wait(15s);
  ASSERT_TRUE(code) << "tt-record did not stop on SIGINT";
  ASSERT_EQ(*code, 0) << recorder.output();

  const auto r = tt::mcap::Reader::open(file);
  ASSERT_TRUE(r.intact()) << r.problems().front();
  std::vector<std::uint64_t> seqs;
  for (const auto& m : r.messages()) {
    if (r.channels().at(m.channel_id).topic == tt::topics::kTwinTruth)
      seqs.push_back(decode<tt::TwinTruthPubSubType>(m.data).header().seq());
  }
  ASSERT_FALSE(seqs.empty()) << recorder.output();
  ASSERT_TRUE(std::is_sorted(seqs.begin(), seqs.end())) << "recorded out of order";
  ASSERT_EQ(seqs.front(), 1u) << "the first sample was lost: the count cannot see that loss";
  ASSERT_EQ(seqs.back(), sent) << "the last sample was lost: the count cannot see that loss\n" << recorder.output();
  const std::uint64_t recorded = seqs.size();
  const std::uint64_t header_gaps = seqs.back() - seqs.front() + 1 - recorded;

  std::map<std::string, std::string> loss;
  for (const auto& [name, values] : r.metadata())
    if (name == "tt-record loss") loss = values;
  const std::string topic{tt::topics::kTwinTruth};
  ASSERT_TRUE(loss.contains(topic + ".missed")) << "no 'tt-record loss' metadata in the file";
  const std::uint64_t missed = std::stoull(loss.at(topic + ".missed"));
  EXPECT_EQ(std::stoull(loss.at(topic + ".recorded")), recorded);
  EXPECT_EQ(loss.at(topic + ".writers"), "1");
  EXPECT_GT(missed, 0u) << "the stalled recorder lost nothing: the test did not make it lose";
  EXPECT_EQ(sent - recorded, missed) << "sent " << sent << ", recorded " << recorded;
  EXPECT_EQ(header_gaps, missed);

  // The printed table: "tt/twin/truth  recorded  missed  sample_lost  sample_rejected  writers".
  const std::string out = recorder.output();
  const auto row = out.find(topic + " ");
  ASSERT_NE(row, std::string::npos) << "no per-topic loss line printed on stop:\n" << out;
  std::istringstream line{out.substr(row + topic.size(), out.find('\n', row) - row - topic.size())};
  std::uint64_t printed_recorded = 0, printed_missed = 0, sample_lost = 0, sample_rejected = 0;
  line >> printed_recorded >> printed_missed >> sample_lost >> sample_rejected;
  EXPECT_EQ(printed_recorded, recorded) << out;
  EXPECT_EQ(printed_missed, missed) << out;
  std::printf("sent %llu, recorded %llu, missed %llu (header.seq gaps %llu); DDS sample_lost %llu, sample_rejected %llu\n",
              static_cast<unsigned long long>(sent), static_cast<unsigned long long>(recorded),
              static_cast<unsigned long long>(missed), static_cast<unsigned long long>(header_gaps),
              static_cast<unsigned long long>(sample_lost), static_cast<unsigned long long>(sample_rejected));
}

}  // namespace
