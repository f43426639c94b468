// tt::mcap writer and reader, and the pure parts of tt-record/tt-replay (schemas, stamps, replay plan).
// Oracles: the CRC-32 check value of the standard, the spec's byte layout decoded by hand, the generated
// fastcdr serialisation, truncation at every length.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastdds/rtps/common/SerializedPayload.h>

#include "tt/replay/plan.hpp"
#include "sample_values.hpp"
#include "tt/mcap/mcap.hpp"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/record/schemas.hpp"
#include "tt/msgs/topics.hpp"
#include "tt/record/topics.hpp"

namespace {

namespace fs = std::filesystem;
using tt::mcap::Bytes;
using tt::mcap::Compression;

fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() / ("tt_mcap_test_" + std::to_string(::getpid()) + "_" + name);
}

Bytes read_file(const fs::path& path) {
  std::ifstream in{path, std::ios::binary};
  return {std::istreambuf_iterator<char>{in}, std::istreambuf_iterator<char>{}};
}

Bytes payload(std::size_t i) {
  Bytes b(17 + i % 50);
  for (std::size_t k = 0; k < b.size(); ++k) b[k] = static_cast<std::uint8_t>(i * 31 + k);
  return b;
}

// Writes `n` messages on two channels; returns the file.
Bytes write_recording(Compression compression, std::size_t n, std::uint64_t chunk_size, const std::string& name) {
  const fs::path path = temp_file(name);
  {
    tt::mcap::Writer w{path, {.profile = "", .library = "test", .compression = compression, .chunk_size = chunk_size}};
    auto s = w.add_schema("tt::A", "omgidl", "module tt { struct A { long x; }; };");
    auto c0 = w.add_channel(s, "a", "cdr", {{"reliability", "reliable"}});
    auto c1 = w.add_channel(s, "b", "cdr", {});
    for (std::size_t i = 0; i < n; ++i) {
      w.write(i % 3 == 0 ? c1 : c0, 1000 + i * 10, 500 + i, payload(i));
    }
    w.close();
  }
  Bytes bytes = read_file(path);
  fs::remove(path);
  return bytes;
}

TEST(Crc32, MatchesTheStandardCheckValue) {
  const char* text = "123456789";
  EXPECT_EQ(tt::mcap::crc32({reinterpret_cast<const std::uint8_t*>(text), 9}), 0xCBF43926U);
  // Chained over two parts equals one pass.
  EXPECT_EQ(tt::mcap::crc32({reinterpret_cast<const std::uint8_t*>(text + 4), 5},
                            tt::mcap::crc32({reinterpret_cast<const std::uint8_t*>(text), 4})),
            0xCBF43926U);
}

class McapRoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(McapRoundTrip, EveryMessageComesBackWithItsTimesAndSequence) {
  const std::size_t n = 2000;
  const Bytes file = write_recording(GetParam(), n, 4096, "roundtrip");
  const auto r = tt::mcap::Reader::parse(file);
  ASSERT_TRUE(r.intact()) << r.problems().front();
  ASSERT_TRUE(r.has_summary());
  ASSERT_EQ(r.messages().size(), n);
  EXPECT_GT(r.chunk_count(), 10U);  // 4 KiB chunks: the data spans many
  EXPECT_EQ(r.chunk_indexes().size(), r.chunk_count());
  ASSERT_TRUE(r.statistics());
  EXPECT_EQ(r.statistics()->message_count, n);
  EXPECT_EQ(r.statistics()->message_start_time, 1000U);
  EXPECT_EQ(r.statistics()->message_end_time, 1000U + (n - 1) * 10);
  std::uint32_t seq[2] = {0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    const auto& m = r.messages()[i];
    const std::uint16_t ch = i % 3 == 0 ? 1 : 0;
    EXPECT_EQ(m.channel_id, ch);
    EXPECT_EQ(m.sequence, ++seq[ch]);
    EXPECT_EQ(m.log_time, 1000 + i * 10);
    EXPECT_EQ(m.publish_time, 500 + i);
    EXPECT_EQ(m.data, payload(i));
  }
  EXPECT_EQ(r.channels().at(0).metadata.at("reliability"), "reliable");
  EXPECT_EQ(r.schemas().at(1).name, "tt::A");
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapRoundTrip,
                         ::testing::Values(Compression::none, Compression::zstd, Compression::lz4));

// The layout read by hand from the spec: magic, Header record, footer before the closing magic, and each
// chunk index's message index offsets pointing at Message Index records whose offsets point at Message records.
TEST(McapLayout, FooterAndIndexesPointWhereTheSpecSays) {
  const Bytes f = write_recording(Compression::none, 100, 1000, "layout");
  ASSERT_EQ(std::memcmp(f.data(), tt::mcap::kMagic, 8), 0);
  ASSERT_EQ(std::memcmp(f.data() + f.size() - 8, tt::mcap::kMagic, 8), 0);
  EXPECT_EQ(f[8], 0x01);  // Header
  auto u64 = [&](std::size_t at) {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= std::uint64_t{f[at + static_cast<std::size_t>(i)]} << (8 * i);
    return v;
  };
  const std::size_t footer = f.size() - 8 - 29;
  ASSERT_EQ(f[footer], 0x02);
  const std::uint64_t summary_start = u64(footer + 9);
  EXPECT_EQ(f[summary_start - 13], 0x0F);  // DataEnd (opcode, u64 length 4, u32 crc) right before the summary
  const auto r = tt::mcap::Reader::parse(f);
  ASSERT_TRUE(r.intact());
  for (const auto& ci : r.chunk_indexes()) {
    EXPECT_EQ(f[ci.chunk_start_offset], 0x06);
    // Uncompressed chunk: records start after times (16), size (8), crc (4), compression "" (4), length (8).
    const std::size_t records = ci.chunk_start_offset + 9 + 16 + 8 + 4 + 4 + 8;
    for (const auto& [channel, offset] : ci.message_index_offsets) {
      ASSERT_EQ(f[offset], 0x07);
      EXPECT_EQ(f[offset + 9] | (f[offset + 10] << 8), channel);
      const std::uint32_t bytes = f[offset + 11] | (f[offset + 12] << 8) | (f[offset + 13] << 16) | (f[offset + 14] << 24);
      ASSERT_EQ(bytes % 16, 0U);
      for (std::size_t e = 0; e < bytes / 16; ++e) {
        const std::uint64_t time = u64(offset + 15 + e * 16);
        const std::uint64_t rec = u64(offset + 15 + e * 16 + 8);
        ASSERT_EQ(f[records + rec], 0x05);                             // a Message record
        EXPECT_EQ(f[records + rec + 9] | (f[records + rec + 10] << 8), channel);
        EXPECT_EQ(u64(records + rec + 9 + 2 + 4), time);                // its log time
      }
    }
  }
}

TEST(McapReader, EveryTruncationIsReportedAndKeepsWhatIsIntact) {
  const Bytes f = write_recording(Compression::zstd, 300, 2048, "truncate");
  const auto whole = tt::mcap::Reader::parse(f);
  ASSERT_TRUE(whole.intact());
  std::size_t previous = 0;
  for (std::size_t len = 8; len < f.size(); len += 7) {
    const auto r = tt::mcap::Reader::parse({f.data(), len});
    EXPECT_FALSE(r.intact()) << "length " << len;
    // What survives is a prefix of the whole, and grows with the length.
    ASSERT_LE(r.messages().size(), whole.messages().size());
    for (std::size_t i = 0; i < r.messages().size(); ++i) ASSERT_EQ(r.messages()[i].data, whole.messages()[i].data);
    EXPECT_GE(r.messages().size(), previous);
    previous = r.messages().size();
  }
  const auto half = tt::mcap::Reader::parse({f.data(), f.size() / 2});
  EXPECT_GT(half.messages().size(), 50U);
  EXPECT_NE(half.problems().front().find("truncated"), std::string::npos) << half.problems().front();
}

TEST(McapReader, AFlippedByteInAChunkIsACrcProblemAndOnlyThatChunkIsLost) {
  Bytes f = write_recording(Compression::none, 300, 2048, "crc");
  const auto whole = tt::mcap::Reader::parse(f);
  const auto& ci = whole.chunk_indexes().at(2);
  f[ci.chunk_start_offset + ci.chunk_length - 3] ^= 0x40;  // a payload byte of its last message
  const auto r = tt::mcap::Reader::parse(f);
  ASSERT_FALSE(r.intact());
  bool crc = false;
  for (const auto& p : r.problems()) crc = crc || p.find("CRC") != std::string::npos;
  EXPECT_TRUE(crc);
  EXPECT_EQ(r.chunk_count(), whole.chunk_count() - 1);
  EXPECT_LT(r.messages().size(), whole.messages().size());
}

TEST(McapReader, ADamagedSummaryIsIgnoredAndTheDataStillRead) {
  Bytes f = write_recording(Compression::lz4, 100, 1024, "summary");
  f[f.size() - 8 - 29 - 5] ^= 0x01;  // inside the summary offsets
  const auto r = tt::mcap::Reader::parse(f);
  EXPECT_FALSE(r.intact());
  EXPECT_FALSE(r.has_summary());
  EXPECT_EQ(r.messages().size(), 100U);
}

TEST(McapReader, NotMcapIsAnErrorNamingIt) {
  const std::string text = "module tt { struct A { long x; }; };";
  try {
    (void)tt::mcap::Reader::parse({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()});
    FAIL() << "no exception";
  } catch (const tt::mcap::McapError& e) {
    EXPECT_NE(std::string{e.what()}.find("not an MCAP file"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)tt::mcap::Reader::open(temp_file("does_not_exist")), tt::mcap::McapError);
}

TEST(McapReader, RandomBytesAfterTheMagicNeverCrash) {
  std::mt19937 rng{7};
  for (int round = 0; round < 500; ++round) {
    Bytes f{tt::mcap::kMagic, tt::mcap::kMagic + 8};
    const std::size_t n = rng() % 400;
    for (std::size_t i = 0; i < n; ++i) f.push_back(static_cast<std::uint8_t>(rng()));
    const auto r = tt::mcap::Reader::parse(f);
    EXPECT_FALSE(r.intact());
  }
}

TEST(McapWriter, RejectsUnknownIdsAndZeroChunkSize) {
  const fs::path path = temp_file("ids");
  tt::mcap::WriterOptions zero;
  zero.chunk_size = 0;
  EXPECT_THROW(tt::mcap::Writer(path, zero), std::invalid_argument);
  tt::mcap::Writer w{path, {}};
  EXPECT_THROW((void)w.add_channel(3, "x", "cdr", {}), std::invalid_argument);
  EXPECT_THROW(w.write(0, 0, 0, {}), std::invalid_argument);
  w.close();
  fs::remove(path);
  EXPECT_THROW((void)tt::mcap::parse_compression("gzip"), std::invalid_argument);
}

TEST(Schemas, IncludesAreInlinedOnceAndGuardsRemoved) {
  const std::map<std::string, std::string, std::less<>> files{
      {"H.idl", "#ifndef H\n#define H\nmodule tt { struct H { long a; }; };\n#endif\n"},
      {"A.idl", "#include \"H.idl\"\nmodule tt { struct A { H h; }; };\n"},
      {"B.idl", "#include \"H.idl\"\n#include \"A.idl\"\nmodule tt { struct B { A a; H h; }; };\n"},
      {"C.idl", "#include \"D.idl\"\n"},
      {"D.idl", "#include \"C.idl\"\n"},
      {"P.idl", "#pragma once\n"}};
  const std::string b = tt::record::resolve_idl("B.idl", files);
  EXPECT_EQ(b.find('#'), std::string::npos) << b;
  const auto h = b.find("struct H");
  ASSERT_NE(h, std::string::npos);
  EXPECT_EQ(b.find("struct H", h + 1), std::string::npos) << "H inlined twice";
  EXPECT_LT(h, b.find("struct A"));
  EXPECT_LT(b.find("struct A"), b.find("struct B"));
  EXPECT_THROW((void)tt::record::resolve_idl("C.idl", files), std::invalid_argument);
  EXPECT_THROW((void)tt::record::resolve_idl("P.idl", files), std::invalid_argument);
  EXPECT_THROW((void)tt::record::resolve_idl("X.idl", files), std::invalid_argument);
}

TEST(Schemas, EveryTopicTypeHasOneSelfContainedText) {
  for (const auto& t : tt::record::topic_types()) {
    const std::string idl = tt::record::self_contained_idl(t.idl_file);
    EXPECT_EQ(idl.find("#"), std::string::npos) << t.idl_file;
    EXPECT_NE(idl.find("struct MessageHeader"), std::string::npos) << t.idl_file;
    const std::string leaf{t.type_name.substr(4)};  // "tt::RigState" -> "RigState"
    EXPECT_NE(idl.find("struct " + leaf + " {"), std::string::npos) << t.idl_file;
  }
}

TEST(Topics, SelectionKeepsTheRecorderOrderAndRejectsUnknownNames) {
  auto all = tt::record::select_topics({});
  ASSERT_EQ(all.size(), std::size(tt::topics::kAll));
  EXPECT_EQ(all.front()->topic, "tt/rig/description");
  auto two = tt::record::select_topics({"tt/rig/state", "tt/rig/description"});
  ASSERT_EQ(two.size(), 2U);
  EXPECT_EQ(two[0]->topic, "tt/rig/description");
  EXPECT_THROW((void)tt::record::select_topics({"tt/rig/stat"}), std::invalid_argument);
  EXPECT_EQ(tt::record::split_list("a,,b,"), (std::vector<std::string>{"a", "b"}));
}

TEST(CdrStamp, ReadsTheHeaderStampTheGeneratedCodeWrote) {
  tt::RigStatePubSubType type;
  for (std::int64_t stamp : {std::int64_t{0}, std::int64_t{1}, std::int64_t{-5}, std::int64_t{1'700'000'000'123'456'789}}) {
    auto s = tt::test::make_sample<tt::RigState>(3);
    s.header().stamp_ns(stamp);
    eprosima::fastrtps::rtps::SerializedPayload_t payload{type.m_typeSize};
    ASSERT_TRUE(type.serialize(&s, &payload));
    auto got = tt::record::cdr_stamp_ns({payload.data, payload.length});
    ASSERT_TRUE(got);
    EXPECT_EQ(*got, stamp);
  }
  const std::uint8_t short_bytes[6] = {0, 1, 0, 0, 1, 2};
  EXPECT_FALSE(tt::record::cdr_stamp_ns(short_bytes));
  const std::uint8_t xcdr2[16] = {0, 0x07, 0, 0};
  EXPECT_FALSE(tt::record::cdr_stamp_ns(xcdr2));
}

TEST(ReplayPlan, StartOffsetKeepsTheLatestTransientLocalSamplePerInstance) {
  std::vector<tt::mcap::Message> msgs(8);
  // output 0: transient local (keyed by data[0]); output 1: volatile.
  const std::int64_t times[8] = {0, 10, 20, 30, 40, 50, 60, 70};
  const std::size_t outs[8] = {0, 1, 0, 0, 1, 0, 1, 1};
  const std::uint8_t keys[8] = {1, 0, 2, 1, 0, 1, 0, 0};
  std::vector<tt::replay::Item> items;
  for (std::size_t i = 0; i < 8; ++i) {
    msgs[i].data = {keys[i], static_cast<std::uint8_t>(i)};
    items.push_back({&msgs[i], outs[i], times[i]});
  }
  std::reverse(items.begin(), items.end());  // any order in
  const auto plan = tt::replay::make_plan(
      items, {.start_ns = 35, .duration_ns = 30}, [](std::size_t o) { return o == 0; },
      [](const tt::replay::Item& it) { return std::string(1, static_cast<char>(it.message->data[0])); });
  EXPECT_EQ(plan.window_begin_ns, 35);
  // Before 35 on output 0: key 1 at 0 and 30 (latest: 30), key 2 at 20. Output 1 (volatile): nothing.
  ASSERT_EQ(plan.preload.size(), 2U);
  EXPECT_EQ(plan.preload[0].time_ns, 20);
  EXPECT_EQ(plan.preload[1].time_ns, 30);
  // Window [35, 65): 40, 50, 60.
  ASSERT_EQ(plan.timeline.size(), 3U);
  EXPECT_EQ(plan.timeline[0].time_ns, 40);
  EXPECT_EQ(plan.timeline[2].time_ns, 60);
  const auto all = tt::replay::make_plan(items, {}, [](std::size_t) { return true; },
                                         [](const tt::replay::Item&) { return std::string{}; });
  EXPECT_TRUE(all.preload.empty());
  EXPECT_EQ(all.timeline.size(), 8U);
}

}  // namespace
