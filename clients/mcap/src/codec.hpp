#pragma once
// Little-endian field encoding of MCAP records, and the chunk compressors. Private to tt::mcap.

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>

#include "tt/mcap/mcap.hpp"

namespace tt::mcap::detail {

/// Appends MCAP fields to a byte buffer.
class Out {
 public:
  explicit Out(Bytes& buffer) : buffer_{buffer} {}
  void u8(std::uint8_t v) { buffer_.push_back(v); }
  void u16(std::uint16_t v) { le(v, 2); }
  void u32(std::uint32_t v) { le(v, 4); }
  void u64(std::uint64_t v) { le(v, 8); }
  void raw(ByteView bytes) { buffer_.insert(buffer_.end(), bytes.begin(), bytes.end()); }
  void str(std::string_view s) {
    u32(checked_u32(s.size()));
    buffer_.insert(buffer_.end(), s.begin(), s.end());
  }
  void bytes32(ByteView bytes) {
    u32(checked_u32(bytes.size()));
    raw(bytes);
  }
  /// A map<string,string> or array prefixed with its byte length: call begin, write the entries, then end.
  std::size_t begin_prefixed() {
    std::size_t at = buffer_.size();
    u32(0);
    return at;
  }
  void end_prefixed(std::size_t at) {
    std::uint32_t length = checked_u32(buffer_.size() - at - 4);
    for (int i = 0; i < 4; ++i) buffer_[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(length >> (8 * i));
  }

  static std::uint32_t checked_u32(std::size_t n) {
    if (n > 0xFFFFFFFFU) throw std::length_error("MCAP field longer than 4 GiB");
    return static_cast<std::uint32_t>(n);
  }

 private:
  void le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) buffer_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  Bytes& buffer_;
};

/// A malformed or short field inside a record; the reader turns it into a problem.
class Malformed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads MCAP fields from a byte range; every read is bounds-checked (throws Malformed).
class In {
 public:
  explicit In(ByteView bytes) : bytes_{bytes} {}
  std::uint8_t u8() { return static_cast<std::uint8_t>(le(1)); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(le(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(le(4)); }
  std::uint64_t u64() { return le(8); }
  ByteView take(std::uint64_t n) {
    if (n > remaining()) {
      throw Malformed("field of " + std::to_string(n) + " bytes, only " + std::to_string(remaining()) + " left");
    }
    ByteView out = bytes_.subspan(at_, static_cast<std::size_t>(n));
    at_ += static_cast<std::size_t>(n);
    return out;
  }
  std::string str() {
    ByteView b = take(u32());
    return {reinterpret_cast<const char*>(b.data()), b.size()};
  }
  ByteView bytes32() { return take(u32()); }
  ByteView rest() { return take(remaining()); }
  [[nodiscard]] std::uint64_t remaining() const noexcept { return bytes_.size() - at_; }
  [[nodiscard]] std::size_t position() const noexcept { return at_; }

 private:
  std::uint64_t le(int n) {
    ByteView b = take(static_cast<std::uint64_t>(n));
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= std::uint64_t{b[static_cast<std::size_t>(i)]} << (8 * i);
    return v;
  }
  ByteView bytes_;
  std::size_t at_{0};
};

/// Compresses `in` as a Chunk's records; Compression::none copies.
[[nodiscard]] Bytes compress(Compression compression, ByteView in, int zstd_level);
/// Largest uncompressed chunk the reader accepts (a damaged size field must not exhaust memory).
inline constexpr std::uint64_t kMaxChunkBytes = std::uint64_t{256} << 20;
/// Decompresses a chunk's records to exactly `uncompressed_size` bytes; throws Malformed on any failure or
/// an unknown compression name.
[[nodiscard]] Bytes decompress(std::string_view compression, ByteView in, std::uint64_t uncompressed_size);

}  // namespace tt::mcap::detail
