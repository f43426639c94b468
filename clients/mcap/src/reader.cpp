#include <algorithm>
#include <cstring>
#include <iterator>
#include <set>

#include "codec.hpp"
#include "tt/mcap/mcap.hpp"

namespace tt::mcap {

using detail::In;
using detail::Malformed;

namespace {
constexpr std::size_t kMagicSize = sizeof kMagic;
constexpr std::size_t kRecordPrefix = 1 + 8;          // opcode + length
constexpr std::size_t kFooterRecord = kRecordPrefix + 8 + 8 + 4;

bool has_magic(ByteView bytes) { return bytes.size() >= kMagicSize && std::memcmp(bytes.data(), kMagic, kMagicSize) == 0; }

std::string opcode_name(std::uint8_t op) {
  switch (static_cast<Opcode>(op)) {
    case Opcode::header: return "Header";
    case Opcode::footer: return "Footer";
    case Opcode::schema: return "Schema";
    case Opcode::channel: return "Channel";
    case Opcode::message: return "Message";
    case Opcode::chunk: return "Chunk";
    case Opcode::message_index: return "MessageIndex";
    case Opcode::chunk_index: return "ChunkIndex";
    case Opcode::attachment: return "Attachment";
    case Opcode::attachment_index: return "AttachmentIndex";
    case Opcode::statistics: return "Statistics";
    case Opcode::metadata: return "Metadata";
    case Opcode::metadata_index: return "MetadataIndex";
    case Opcode::summary_offset: return "SummaryOffset";
    case Opcode::data_end: return "DataEnd";
  }
  return "opcode 0x" + std::to_string(op);
}

Schema get_schema(In& in) {
  Schema s;
  s.id = in.u16();
  s.name = in.str();
  s.encoding = in.str();
  ByteView data = in.bytes32();
  s.data.assign(reinterpret_cast<const char*>(data.data()), data.size());
  return s;
}

Channel get_channel(In& in) {
  Channel c;
  c.id = in.u16();
  c.schema_id = in.u16();
  c.topic = in.str();
  c.message_encoding = in.str();
  In map{in.bytes32()};
  while (map.remaining() > 0) {
    std::string key = map.str();
    c.metadata[std::move(key)] = map.str();
  }
  return c;
}

Message get_message(In& in) {
  Message m;
  m.channel_id = in.u16();
  m.sequence = in.u32();
  m.log_time = in.u64();
  m.publish_time = in.u64();
  ByteView data = in.rest();
  m.data.assign(data.begin(), data.end());
  return m;
}

Statistics get_statistics(In& in) {
  Statistics s;
  s.message_count = in.u64();
  s.schema_count = in.u16();
  s.channel_count = in.u32();
  s.attachment_count = in.u32();
  s.metadata_count = in.u32();
  s.chunk_count = in.u32();
  s.message_start_time = in.u64();
  s.message_end_time = in.u64();
  In map{in.bytes32()};
  while (map.remaining() > 0) {
    std::uint16_t channel = map.u16();
    s.channel_message_counts[channel] = map.u64();
  }
  return s;
}

ChunkIndex get_chunk_index(In& in) {
  ChunkIndex c;
  c.message_start_time = in.u64();
  c.message_end_time = in.u64();
  c.chunk_start_offset = in.u64();
  c.chunk_length = in.u64();
  In map{in.bytes32()};
  while (map.remaining() > 0) {
    std::uint16_t channel = map.u16();
    c.message_index_offsets[channel] = map.u64();
  }
  c.message_index_length = in.u64();
  c.compression = in.str();
  c.compressed_size = in.u64();
  c.uncompressed_size = in.u64();
  return c;
}
}  // namespace

void Reader::problem(std::uint64_t offset, std::string text) {
  problems_.push_back("at byte " + std::to_string(offset) + ": " + std::move(text));
}

Reader Reader::open(const std::filesystem::path& path) {
  std::ifstream file{path, std::ios::binary};
  if (!file) throw McapError("cannot open '" + path.string() + "'");
  Bytes bytes{std::istreambuf_iterator<char>{file}, std::istreambuf_iterator<char>{}};
  if (file.bad()) throw McapError("cannot read '" + path.string() + "'");
  try {
    return parse(bytes);
  } catch (const McapError& e) {
    throw McapError("'" + path.string() + "': " + e.what());
  }
}

Reader Reader::parse(ByteView file) {
  if (!has_magic(file)) throw McapError("not an MCAP file (no MCAP magic at the start)");
  Reader r;
  r.read_summary(file);
  r.scan_data(file);
  return r;
}

void Reader::read_summary(ByteView file) {
  // The trailer: Footer record then the magic. Its absence is what a truncated recording looks like.
  if (file.size() < kMagicSize * 2 + kFooterRecord || !has_magic(file.last(kMagicSize))) {
    problem(file.size(), "no closing MCAP magic: the file is truncated (the recorder did not finish it)");
    return;
  }
  const std::size_t footer_at = file.size() - kMagicSize - kFooterRecord;
  In footer{file.subspan(footer_at, kFooterRecord)};
  if (footer.u8() != static_cast<std::uint8_t>(Opcode::footer) || footer.u64() != 20) {
    problem(footer_at, "no Footer record before the closing magic");
    return;
  }
  const std::uint64_t summary_start = footer.u64();
  const std::uint64_t summary_offset_start = footer.u64();
  const std::uint32_t summary_crc = footer.u32();
  if (summary_start == 0) {
    summary_start_ = footer_at;
    return;  // a valid file without a summary
  }
  if (summary_start > footer_at || (summary_offset_start != 0 && (summary_offset_start < summary_start ||
                                                                 summary_offset_start > footer_at))) {
    problem(footer_at, "Footer points outside the file (summary_start " + std::to_string(summary_start) + ")");
    return;
  }
  summary_start_ = summary_start;
  if (summary_crc != 0) {
    std::uint32_t crc = crc32(file.subspan(summary_start, footer_at + kFooterRecord - 4 - summary_start));
    if (crc != summary_crc) {
      problem(summary_start, "summary CRC mismatch: the summary section is damaged; ignoring it");
      return;
    }
  }
  const std::uint64_t summary_end = summary_offset_start != 0 ? summary_offset_start : footer_at;
  In in{file.subspan(summary_start, summary_end - summary_start)};
  try {
    while (in.remaining() > 0) {
      const std::uint8_t op = in.u8();
      In body{in.take(in.u64())};
      switch (static_cast<Opcode>(op)) {
        case Opcode::schema: {
          Schema s = get_schema(body);
          schemas_[s.id] = std::move(s);
          break;
        }
        case Opcode::channel: {
          Channel c = get_channel(body);
          channels_[c.id] = std::move(c);
          break;
        }
        case Opcode::statistics: statistics_ = get_statistics(body); break;
        case Opcode::chunk_index: chunk_indexes_.push_back(get_chunk_index(body)); break;
        default: break;  // attachment/metadata indexes: we have none to use
      }
    }
    has_summary_ = true;
  } catch (const Malformed& e) {
    problem(summary_start + in.position(), std::string{"malformed summary record: "} + e.what());
  }
}

void Reader::scan_chunk(ByteView body) {
  In in{body};
  in.u64();  // message_start_time
  in.u64();  // message_end_time
  const std::uint64_t uncompressed_size = in.u64();
  const std::uint32_t uncompressed_crc = in.u32();
  const std::string compression = in.str();
  ByteView records = in.take(in.u64());
  Bytes plain = detail::decompress(compression, records, uncompressed_size);
  if (uncompressed_crc != 0 && crc32(plain) != uncompressed_crc) {
    throw Malformed("chunk CRC mismatch: its messages are damaged and skipped");
  }
  // Parse into a local list first: a chunk is all or nothing.
  std::vector<Message> found;
  In rec{plain};
  while (rec.remaining() > 0) {
    const std::uint8_t op = rec.u8();
    In rb{rec.take(rec.u64())};
    switch (static_cast<Opcode>(op)) {
      case Opcode::schema: {
        Schema s = get_schema(rb);
        schemas_[s.id] = std::move(s);
        break;
      }
      case Opcode::channel: {
        Channel c = get_channel(rb);
        channels_[c.id] = std::move(c);
        break;
      }
      case Opcode::message: found.push_back(get_message(rb)); break;
      default: throw Malformed(opcode_name(op) + " record inside a chunk");
    }
  }
  messages_.insert(messages_.end(), std::make_move_iterator(found.begin()), std::make_move_iterator(found.end()));
  ++chunks_seen_;
}

void Reader::scan_data(ByteView file) {
  std::uint64_t at = kMagicSize;
  const std::uint64_t end = summary_start_ != 0 ? summary_start_ : file.size();
  std::uint32_t data_crc = crc32(file.first(kMagicSize));
  bool header_seen = false;
  bool data_end_seen = false;
  std::set<std::uint64_t> chunk_offsets;
  while (at < end) {
    if (end - at < kRecordPrefix) {
      problem(at, "truncated: " + std::to_string(end - at) + " stray bytes where a record should start");
      break;
    }
    In prefix{file.subspan(at, kRecordPrefix)};
    const std::uint8_t op = prefix.u8();
    const std::uint64_t length = prefix.u64();
    if (length > end - at - kRecordPrefix) {
      problem(at, "truncated: " + opcode_name(op) + " record of " + std::to_string(length) + " bytes, only " +
                      std::to_string(end - at - kRecordPrefix) + " left in the file");
      break;
    }
    ByteView record = file.subspan(at, kRecordPrefix + length);
    In body{record.subspan(kRecordPrefix)};
    if (!header_seen && op != static_cast<std::uint8_t>(Opcode::header)) {
      problem(at, "first record is " + opcode_name(op) + ", not Header");
    }
    try {
      switch (static_cast<Opcode>(op)) {
        case Opcode::header:
          header_.profile = body.str();
          header_.library = body.str();
          header_seen = true;
          break;
        case Opcode::schema: {
          Schema s = get_schema(body);
          if (s.id == 0) throw Malformed("Schema with id 0 (reserved for 'no schema')");
          schemas_[s.id] = std::move(s);
          break;
        }
        case Opcode::channel: {
          Channel c = get_channel(body);
          channels_[c.id] = std::move(c);
          break;
        }
        case Opcode::message: messages_.push_back(get_message(body)); break;
        case Opcode::metadata: {
          std::string name = body.str();
          Metadata map_of;
          In map{body.bytes32()};
          while (map.remaining() > 0) {
            std::string key = map.str();
            map_of[std::move(key)] = map.str();
          }
          metadata_.emplace_back(std::move(name), std::move(map_of));
          break;
        }
        case Opcode::chunk:
          chunk_offsets.insert(at);
          scan_chunk(record.subspan(kRecordPrefix));
          break;
        case Opcode::data_end: {
          const std::uint32_t stored = body.u32();
          if (stored != 0 && stored != data_crc) problem(at, "data section CRC mismatch: the file is damaged");
          data_end_seen = true;
          break;
        }
        case Opcode::footer: problem(at, "Footer inside the data section"); break;
        default: break;  // message indexes, attachments: nothing we replay
      }
    } catch (const Malformed& e) {
      problem(at, "malformed " + opcode_name(op) + " record: " + e.what());
    }
    if (data_end_seen) break;
    data_crc = crc32(record, data_crc);
    at += record.size();
  }
  if (!header_seen) problem(kMagicSize, "no Header record");
  if (!data_end_seen && problems_.empty()) problem(at, "no DataEnd record: the data section is incomplete");

  // Cross-check the summary against what the data section holds.
  for (const ChunkIndex& ci : chunk_indexes_) {
    if (!chunk_offsets.contains(ci.chunk_start_offset)) {
      problem(ci.chunk_start_offset, "chunk index points at no intact chunk");
    }
  }
  for (const Message& m : messages_) {
    if (!channels_.contains(m.channel_id)) {
      problem(0, "message on channel " + std::to_string(m.channel_id) + ", which no Channel record defines");
      break;
    }
  }
  for (const auto& [id, c] : channels_) {
    if (c.schema_id != 0 && !schemas_.contains(c.schema_id)) {
      problem(0, "channel '" + c.topic + "' names schema " + std::to_string(c.schema_id) +
                     ", which no Schema record defines");
    }
  }
  if (statistics_ && statistics_->message_count != messages_.size()) {
    problem(summary_start_, "statistics count " + std::to_string(statistics_->message_count) + " messages, the data "
                                "section holds " + std::to_string(messages_.size()) + " intact ones");
  }
}

}  // namespace tt::mcap
