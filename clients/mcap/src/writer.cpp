#include <algorithm>
#include <limits>

#include "codec.hpp"
#include "tt/mcap/mcap.hpp"

namespace tt::mcap {

using detail::Out;

namespace {
void put_schema(Out& out, const Schema& s) {
  out.u16(s.id);
  out.str(s.name);
  out.str(s.encoding);
  out.str(s.data);  // bytes field: u32 length + bytes, like a string
}

void put_channel(Out& out, const Channel& c) {
  out.u16(c.id);
  out.u16(c.schema_id);
  out.str(c.topic);
  out.str(c.message_encoding);
  std::size_t at = out.begin_prefixed();
  for (const auto& [key, value] : c.metadata) {
    out.str(key);
    out.str(value);
  }
  out.end_prefixed(at);
}

/// A record (opcode, u64 length, body) appended to `buffer`.
void append_record(Bytes& buffer, Opcode op, ByteView body) {
  Out out{buffer};
  out.u8(static_cast<std::uint8_t>(op));
  out.u64(body.size());
  out.raw(body);
}
}  // namespace

Writer::Writer(const std::filesystem::path& path, WriterOptions options) : path_{path}, options_{std::move(options)} {
  if (options_.chunk_size == 0) throw std::invalid_argument("MCAP chunk size must be at least 1 byte");
  file_.open(path, std::ios::binary | std::ios::trunc);
  if (!file_) throw McapError("cannot create '" + path.string() + "'");
  write_bytes(ByteView{kMagic, sizeof kMagic});
  data_crc_ = crc32(ByteView{kMagic, sizeof kMagic});  // the data section CRC covers the file from its first byte
  Bytes body;
  Out out{body};
  out.str(options_.profile);
  out.str(options_.library);
  write_record(Opcode::header, body);
  file_.flush();
}

Writer::~Writer() {
  if (closed_) return;
  try {
    close();
  } catch (const std::exception&) {
    // The destructor has nobody to tell; callers who care call close() themselves.
  }
}

void Writer::write_bytes(ByteView bytes) {
  file_.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!file_) throw McapError("write to '" + path_.string() + "' failed (disk full?)");
  offset_ += bytes.size();
}

void Writer::write_record(Opcode op, ByteView body) {
  Bytes record;
  record.reserve(body.size() + 9);
  append_record(record, op, body);
  data_crc_ = crc32(record, data_crc_);
  write_bytes(record);
}

std::uint16_t Writer::add_schema(std::string name, std::string encoding, std::string data) {
  if (closed_) throw std::logic_error("MCAP writer is closed");
  if (schemas_.size() >= std::numeric_limits<std::uint16_t>::max()) throw std::length_error("too many schemas");
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), std::move(name), std::move(encoding), std::move(data)};
  Bytes body;
  Out out{body};
  put_schema(out, s);
  write_record(Opcode::schema, body);
  schemas_.push_back(std::move(s));
  ++statistics_.schema_count;
  return schemas_.back().id;
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, std::string topic, std::string message_encoding,
                                  Metadata metadata) {
  if (closed_) throw std::logic_error("MCAP writer is closed");
  if (schema_id > schemas_.size()) throw std::invalid_argument("unknown MCAP schema id " + std::to_string(schema_id));
  if (channels_.size() >= std::numeric_limits<std::uint16_t>::max()) throw std::length_error("too many channels");
  Channel c{static_cast<std::uint16_t>(channels_.size()), schema_id, std::move(topic), std::move(message_encoding),
            std::move(metadata)};
  Bytes body;
  Out out{body};
  put_channel(out, c);
  write_record(Opcode::channel, body);
  channels_.push_back(std::move(c));
  sequences_.push_back(0);
  ++statistics_.channel_count;
  statistics_.channel_message_counts[channels_.back().id] = 0;
  return channels_.back().id;
}

void Writer::write(std::uint16_t channel_id, std::uint64_t log_time, std::uint64_t publish_time, ByteView data) {
  if (closed_) throw std::logic_error("MCAP writer is closed");
  if (channel_id >= channels_.size()) throw std::invalid_argument("unknown MCAP channel id " + std::to_string(channel_id));
  const std::uint32_t sequence = ++sequences_[channel_id];

  if (chunk_records_.empty()) {
    chunk_start_time_ = log_time;
    chunk_end_time_ = log_time;
  }
  chunk_start_time_ = std::min(chunk_start_time_, log_time);
  chunk_end_time_ = std::max(chunk_end_time_, log_time);
  chunk_message_index_[channel_id].emplace_back(log_time, chunk_records_.size());

  Out out{chunk_records_};
  out.u8(static_cast<std::uint8_t>(Opcode::message));
  out.u64(2 + 4 + 8 + 8 + data.size());
  out.u16(channel_id);
  out.u32(sequence);
  out.u64(log_time);
  out.u64(publish_time);
  out.raw(data);

  if (statistics_.message_count == 0) {
    statistics_.message_start_time = log_time;
    statistics_.message_end_time = log_time;
  }
  statistics_.message_start_time = std::min(statistics_.message_start_time, log_time);
  statistics_.message_end_time = std::max(statistics_.message_end_time, log_time);
  ++statistics_.message_count;
  ++statistics_.channel_message_counts[channel_id];

  if (chunk_records_.size() >= options_.chunk_size) write_chunk();
}

void Writer::write_chunk() {
  if (chunk_records_.empty()) return;
  ChunkIndex index;
  index.message_start_time = chunk_start_time_;
  index.message_end_time = chunk_end_time_;
  index.chunk_start_offset = offset_;
  index.compression = std::string{record_name(options_.compression)};
  index.uncompressed_size = chunk_records_.size();

  Bytes compressed = detail::compress(options_.compression, chunk_records_, options_.zstd_level);
  index.compressed_size = compressed.size();
  Bytes body;
  body.reserve(compressed.size() + 64);
  Out out{body};
  out.u64(chunk_start_time_);
  out.u64(chunk_end_time_);
  out.u64(chunk_records_.size());
  out.u32(crc32(chunk_records_));
  out.str(index.compression);
  out.u64(compressed.size());
  out.raw(compressed);
  write_record(Opcode::chunk, body);
  index.chunk_length = offset_ - index.chunk_start_offset;

  // One Message Index per channel of the chunk, right after it (offsets into the uncompressed records).
  const std::uint64_t index_start = offset_;
  for (const auto& [channel, entries] : chunk_message_index_) {
    index.message_index_offsets[channel] = offset_;
    Bytes mi;
    Out mo{mi};
    mo.u16(channel);
    std::size_t at = mo.begin_prefixed();
    for (const auto& [time, record_offset] : entries) {
      mo.u64(time);
      mo.u64(record_offset);
    }
    mo.end_prefixed(at);
    write_record(Opcode::message_index, mi);
  }
  index.message_index_length = offset_ - index_start;
  file_.flush();  // a completed chunk is on disk before the next one starts: a crash loses the open chunk only
  if (!file_) throw McapError("write to '" + path_.string() + "' failed");

  chunk_indexes_.push_back(std::move(index));
  ++statistics_.chunk_count;
  chunk_records_.clear();
  chunk_message_index_.clear();
}

void Writer::flush() {
  if (closed_) return;
  write_chunk();
  file_.flush();
}

void Writer::write_metadata(const std::string& name, const Metadata& metadata) {
  if (closed_) throw McapError("'" + path_.string() + "' is closed: no metadata can be added");
  write_chunk();  // a Metadata record stands between chunks, never inside one
  Bytes body;
  Out out{body};
  out.str(name);
  std::size_t at = out.begin_prefixed();
  for (const auto& [key, value] : metadata) {
    out.str(key);
    out.str(value);
  }
  out.end_prefixed(at);
  const std::uint64_t start = offset_;
  write_record(Opcode::metadata, body);
  metadata_indexes_.push_back({start, offset_ - start, name});
  ++statistics_.metadata_count;
  file_.flush();
  if (!file_) throw McapError("write to '" + path_.string() + "' failed");
}

void Writer::close() {
  if (closed_) return;
  closed_ = true;  // whatever happens below, never twice
  write_chunk();

  Bytes data_end;
  Out(data_end).u32(data_crc_);
  write_record(Opcode::data_end, data_end);

  // Summary: groups of records, each group remembered for its Summary Offset.
  struct Group {
    Opcode op;
    std::uint64_t start;
    std::uint64_t length;
  };
  std::vector<Group> groups;
  Bytes summary;
  const std::uint64_t summary_start = offset_;
  auto group = [&](Opcode op, auto&& emit) {
    std::uint64_t start = summary_start + summary.size();
    emit();
    std::uint64_t length = summary_start + summary.size() - start;
    if (length > 0) groups.push_back({op, start, length});
  };
  group(Opcode::schema, [&] {
    for (const auto& s : schemas_) {
      Bytes body;
      Out out{body};
      put_schema(out, s);
      append_record(summary, Opcode::schema, body);
    }
  });
  group(Opcode::channel, [&] {
    for (const auto& c : channels_) {
      Bytes body;
      Out out{body};
      put_channel(out, c);
      append_record(summary, Opcode::channel, body);
    }
  });
  group(Opcode::statistics, [&] {
    Bytes body;
    Out out{body};
    const Statistics& st = statistics_;
    out.u64(st.message_count);
    out.u16(st.schema_count);
    out.u32(st.channel_count);
    out.u32(st.attachment_count);
    out.u32(st.metadata_count);
    out.u32(st.chunk_count);
    out.u64(st.message_start_time);
    out.u64(st.message_end_time);
    std::size_t at = out.begin_prefixed();
    for (const auto& [channel, count] : st.channel_message_counts) {
      out.u16(channel);
      out.u64(count);
    }
    out.end_prefixed(at);
    append_record(summary, Opcode::statistics, body);
  });
  group(Opcode::chunk_index, [&] {
    for (const auto& ci : chunk_indexes_) {
      Bytes body;
      Out out{body};
      out.u64(ci.message_start_time);
      out.u64(ci.message_end_time);
      out.u64(ci.chunk_start_offset);
      out.u64(ci.chunk_length);
      std::size_t at = out.begin_prefixed();
      for (const auto& [channel, offset] : ci.message_index_offsets) {
        out.u16(channel);
        out.u64(offset);
      }
      out.end_prefixed(at);
      out.u64(ci.message_index_length);
      out.str(ci.compression);
      out.u64(ci.compressed_size);
      out.u64(ci.uncompressed_size);
      append_record(summary, Opcode::chunk_index, body);
    }
  });
  group(Opcode::metadata_index, [&] {
    for (const auto& mi : metadata_indexes_) {
      Bytes body;
      Out out{body};
      out.u64(mi.offset);
      out.u64(mi.length);
      out.str(mi.name);
      append_record(summary, Opcode::metadata_index, body);
    }
  });
  const std::uint64_t summary_offset_start = summary_start + summary.size();
  for (const Group& g : groups) {
    Bytes body;
    Out out{body};
    out.u8(static_cast<std::uint8_t>(g.op));
    out.u64(g.start);
    out.u64(g.length);
    append_record(summary, Opcode::summary_offset, body);
  }

  // Footer: the summary CRC covers the summary and summary-offset sections and the footer up to its CRC field.
  Bytes footer;
  Out fo{footer};
  fo.u8(static_cast<std::uint8_t>(Opcode::footer));
  fo.u64(8 + 8 + 4);
  fo.u64(summary_start);
  fo.u64(summary_offset_start);
  std::uint32_t summary_crc = crc32(footer, crc32(summary));
  fo.u32(summary_crc);

  write_bytes(summary);
  write_bytes(footer);
  write_bytes(ByteView{kMagic, sizeof kMagic});
  file_.flush();
  file_.close();
  if (file_.fail()) throw McapError("closing '" + path_.string() + "' failed");
}

}  // namespace tt::mcap
