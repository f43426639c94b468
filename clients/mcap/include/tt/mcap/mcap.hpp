#pragma once
// tt::mcap: a small writer and reader of MCAP files (https://mcap.dev/spec, format version 0), without DDS.
//
// What the writer produces, so Foxglove and the mcap CLI open it without our code:
//   magic, Header, then the data section: Schema and Channel records (outside chunks, written as soon as they
//   are added, so a truncated file still names every channel before its first chunk), Chunks (zstd, lz4 or
//   uncompressed) each followed by its Message Index records, DataEnd with the data-section CRC; then the
//   summary section (Schemas, Channels, Statistics, Chunk Indexes), the Summary Offsets, the Footer with the
//   summary CRC, and the magic again. A chunk is written out when it reaches the chunk size, so a crash loses
//   at most the open chunk.
//
// What the reader does: checks both magics, reads the footer and the summary when they are there (summary CRC
// checked), and scans the data section record by record (chunk CRCs and the data-section CRC checked). A
// truncated or damaged file gives everything intact before the damage plus a list of problems; it never throws
// for damage, only for a file it cannot open or that is not MCAP at all.
//
//   tt::mcap::Writer w{"run.mcap", {.profile = "", .compression = tt::mcap::Compression::zstd}};
//   auto s = w.add_schema("tt::RigState", "omgidl", idl_text);
//   auto c = w.add_channel(s, "tt/rig/state", "cdr", {{"reliability", "reliable"}});
//   w.write(c, log_time_ns, publish_time_ns, cdr_bytes);
//   w.close();
//
//   auto r = tt::mcap::Reader::open("run.mcap");
//   for (const auto& m : r.messages()) ...;   if (!r.intact()) for (auto& p : r.problems()) ...;

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace tt::mcap {

/// A file that cannot be opened, read or written, or that is not MCAP at all.
class McapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using Bytes = std::vector<std::uint8_t>;
using ByteView = std::span<const std::uint8_t>;

/// The 8-byte magic that opens and closes every MCAP file.
inline constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

/// Record opcodes of the specification.
enum class Opcode : std::uint8_t {
  header = 0x01,
  footer = 0x02,
  schema = 0x03,
  channel = 0x04,
  message = 0x05,
  chunk = 0x06,
  message_index = 0x07,
  chunk_index = 0x08,
  attachment = 0x09,
  attachment_index = 0x0A,
  statistics = 0x0B,
  metadata = 0x0C,
  metadata_index = 0x0D,
  summary_offset = 0x0E,
  data_end = 0x0F,
};

/// Chunk compression. The names are the specification's: "zstd", "lz4" (LZ4 frame format), "" (none).
enum class Compression { none, zstd, lz4 };
/// "none", "zstd", "lz4" (as on a command line); throws std::invalid_argument for anything else.
[[nodiscard]] Compression parse_compression(std::string_view name);
/// The name as stored in a Chunk record: "", "zstd", "lz4".
[[nodiscard]] std::string_view record_name(Compression compression);

/// CRC-32 (ISO-HDLC, the zlib polynomial) as the specification uses; chain with `crc32(part, previous)`.
[[nodiscard]] std::uint32_t crc32(ByteView data, std::uint32_t previous = 0);

using Metadata = std::map<std::string, std::string>;

struct Header {
  std::string profile;  ///< "" for a custom profile (ours: DDS samples, no ros2 profile)
  std::string library;  ///< who wrote the file
};

struct Schema {
  std::uint16_t id{};    ///< > 0
  std::string name;      ///< fully qualified type name, e.g. "tt::RigState"
  std::string encoding;  ///< "omgidl"
  std::string data;      ///< the schema text
};

struct Channel {
  std::uint16_t id{};
  std::uint16_t schema_id{};     ///< 0: no schema
  std::string topic;             ///< "tt/rig/state"
  std::string message_encoding;  ///< "cdr"
  Metadata metadata;             ///< ours: the topic's QoS
};

struct Message {
  std::uint16_t channel_id{};
  std::uint32_t sequence{};      ///< per channel, from 1
  std::uint64_t log_time{};      ///< ns: when the recorder received it
  std::uint64_t publish_time{};  ///< ns: when the writer wrote it (DDS source timestamp)
  Bytes data;                    ///< the serialized message (for cdr: with its 4-byte encapsulation header)
};

struct Statistics {
  std::uint64_t message_count{};
  std::uint16_t schema_count{};
  std::uint32_t channel_count{};
  std::uint32_t attachment_count{};
  std::uint32_t metadata_count{};
  std::uint32_t chunk_count{};
  std::uint64_t message_start_time{};
  std::uint64_t message_end_time{};
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

struct ChunkIndex {
  std::uint64_t message_start_time{};
  std::uint64_t message_end_time{};
  std::uint64_t chunk_start_offset{};  ///< file offset of the Chunk record's opcode
  std::uint64_t chunk_length{};        ///< bytes of the Chunk record, opcode and length included
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;  ///< channel -> file offset of its Message Index
  std::uint64_t message_index_length{};  ///< bytes of all Message Index records after the chunk
  std::string compression;
  std::uint64_t compressed_size{};
  std::uint64_t uncompressed_size{};
};

struct WriterOptions {
  std::string profile;                         ///< Header.profile
  std::string library{"tt-twin tt::mcap"};     ///< Header.library
  Compression compression{Compression::zstd};
  std::uint64_t chunk_size{1024 * 1024};       ///< uncompressed bytes after which a chunk is written out; >= 1
  int zstd_level{3};                           ///< zstd's default: ~100 MB/s per core, ratio ~4 on our samples
};

/// Writes one MCAP file. Not thread-safe: one thread adds and writes (tt-record's loop thread).
class Writer {
 public:
  /// Creates (truncates) `path` and writes the magic and the Header. Throws McapError when it cannot, or
  /// std::invalid_argument for chunk_size 0.
  Writer(const std::filesystem::path& path, WriterOptions options);
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  /// Closes the file if close() was not called; an I/O error there is swallowed (nothing left to tell).
  ~Writer();

  /// Adds a schema; returns its id (1, 2, ...). The Schema record is written at once.
  std::uint16_t add_schema(std::string name, std::string encoding, std::string data);
  /// Adds a channel over a schema returned by add_schema (or 0); returns its id (0, 1, ...). Throws
  /// std::invalid_argument for an unknown schema id.
  std::uint16_t add_channel(std::uint16_t schema_id, std::string topic, std::string message_encoding,
                            Metadata metadata);
  /// Appends a message to the open chunk (sequence numbers per channel from 1), writing the chunk out when it
  /// is full. Throws std::invalid_argument for an unknown channel, McapError on an I/O error.
  void write(std::uint16_t channel_id, std::uint64_t log_time, std::uint64_t publish_time, ByteView data);
  /// Writes the open chunk out now (e.g. before a long pause), so a crash cannot lose it.
  void flush();
  /// Writes a Metadata record named `name` (after the open chunk) and indexes it in the summary. Throws
  /// McapError once closed or on an I/O error.
  void write_metadata(const std::string& name, const Metadata& metadata);
  /// Writes the open chunk, DataEnd, the summary, the footer and the closing magic. Idempotent.
  void close();

  [[nodiscard]] std::uint64_t message_count() const noexcept { return statistics_.message_count; }
  /// Bytes in the file so far (the open chunk not included).
  [[nodiscard]] std::uint64_t bytes_written() const noexcept { return offset_; }
  [[nodiscard]] bool closed() const noexcept { return closed_; }
  /// Uncompressed bytes of the open chunk: what a crash now would lose (0 after flush()).
  [[nodiscard]] std::uint64_t open_chunk_bytes() const noexcept { return chunk_records_.size(); }

 private:
  void write_bytes(ByteView bytes);
  void write_record(Opcode op, ByteView body);
  void write_chunk();

  std::ofstream file_;
  std::filesystem::path path_;
  WriterOptions options_;
  std::uint64_t offset_{0};       // bytes written to the file
  std::uint32_t data_crc_{0};     // running CRC of the data section, from the first magic byte
  bool closed_{false};
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<std::uint32_t> sequences_;  // last sequence per channel
  Statistics statistics_;
  std::vector<ChunkIndex> chunk_indexes_;
  struct MetadataIndex {
    std::uint64_t offset;
    std::uint64_t length;
    std::string name;
  };
  std::vector<MetadataIndex> metadata_indexes_;
  // The open chunk: its records, and per channel the (log_time, offset in records) of its messages.
  Bytes chunk_records_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_message_index_;
  std::uint64_t chunk_start_time_{0};
  std::uint64_t chunk_end_time_{0};
};

/// A parsed MCAP file. Reads the whole file into memory (our recordings are megabytes, not gigabytes).
class Reader {
 public:
  /// Reads and parses `path`. Throws McapError when it cannot be read or does not start with the MCAP magic;
  /// any later damage (truncation, bad CRC, malformed record) is reported in problems() instead.
  [[nodiscard]] static Reader open(const std::filesystem::path& path);
  /// The same from bytes in memory (tests, the fuzz target). Throws McapError for a missing magic.
  [[nodiscard]] static Reader parse(ByteView file);

  [[nodiscard]] const Header& header() const noexcept { return header_; }
  /// Schemas and channels by id, from the data section and the summary.
  [[nodiscard]] const std::map<std::uint16_t, Schema>& schemas() const noexcept { return schemas_; }
  [[nodiscard]] const std::map<std::uint16_t, Channel>& channels() const noexcept { return channels_; }
  /// Every intact message, in file order.
  [[nodiscard]] const std::vector<Message>& messages() const noexcept { return messages_; }
  /// Every intact Metadata record of the data section, in file order: (name, key -> value).
  [[nodiscard]] const std::vector<std::pair<std::string, Metadata>>& metadata() const noexcept { return metadata_; }
  /// The summary's statistics and chunk indexes, when the file has an intact summary.
  [[nodiscard]] const std::optional<Statistics>& statistics() const noexcept { return statistics_; }
  [[nodiscard]] const std::vector<ChunkIndex>& chunk_indexes() const noexcept { return chunk_indexes_; }
  [[nodiscard]] bool has_summary() const noexcept { return has_summary_; }
  /// Number of chunks found in the data section.
  [[nodiscard]] std::size_t chunk_count() const noexcept { return chunks_seen_; }
  /// What is wrong with the file, each with its byte offset; empty for an intact file.
  [[nodiscard]] const std::vector<std::string>& problems() const noexcept { return problems_; }
  [[nodiscard]] bool intact() const noexcept { return problems_.empty(); }

 private:
  Reader() = default;
  void read_summary(ByteView file);
  void scan_data(ByteView file);
  void scan_chunk(ByteView body);
  void problem(std::uint64_t offset, std::string text);

  Header header_;
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  std::vector<Message> messages_;
  std::vector<std::pair<std::string, Metadata>> metadata_;
  std::optional<Statistics> statistics_;
  std::vector<ChunkIndex> chunk_indexes_;
  bool has_summary_{false};
  std::size_t chunks_seen_{0};
  std::uint64_t summary_start_{0};  // 0: unknown; else where the data section ends at the latest
  std::vector<std::string> problems_;
};

}  // namespace tt::mcap
