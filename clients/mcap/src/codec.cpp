#include "codec.hpp"

#include <array>
#include <memory>

#include <lz4frame.h>
#include <zstd.h>

namespace tt::mcap {

Compression parse_compression(std::string_view name) {
  if (name == "none" || name.empty()) return Compression::none;
  if (name == "zstd") return Compression::zstd;
  if (name == "lz4") return Compression::lz4;
  throw std::invalid_argument("unknown compression '" + std::string{name} + "' (expected zstd, lz4 or none)");
}

std::string_view record_name(Compression compression) {
  switch (compression) {
    case Compression::zstd: return "zstd";
    case Compression::lz4: return "lz4";
    case Compression::none: break;
  }
  return "";
}

namespace {
constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}
constexpr auto kCrcTable = make_crc_table();
}  // namespace

std::uint32_t crc32(ByteView data, std::uint32_t previous) {
  std::uint32_t c = previous ^ 0xFFFFFFFFU;
  for (std::uint8_t b : data) c = kCrcTable[(c ^ b) & 0xFFU] ^ (c >> 8);
  return c ^ 0xFFFFFFFFU;
}

namespace detail {

Bytes compress(Compression compression, ByteView in, int zstd_level) {
  switch (compression) {
    case Compression::none: return {in.begin(), in.end()};
    case Compression::zstd: {
      Bytes out(ZSTD_compressBound(in.size()));
      std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), zstd_level);
      if (ZSTD_isError(n) != 0U) throw McapError(std::string{"zstd compression failed: "} + ZSTD_getErrorName(n));
      out.resize(n);
      return out;
    }
    case Compression::lz4: {
      LZ4F_preferences_t prefs{};
      prefs.frameInfo.contentSize = in.size();  // lets a reader size its buffer
      Bytes out(LZ4F_compressFrameBound(in.size(), &prefs));
      std::size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), &prefs);
      if (LZ4F_isError(n) != 0U) throw McapError(std::string{"lz4 compression failed: "} + LZ4F_getErrorName(n));
      out.resize(n);
      return out;
    }
  }
  throw std::logic_error("unreachable compression");
}

Bytes decompress(std::string_view compression, ByteView in, std::uint64_t uncompressed_size) {
  // A damaged length must not make us allocate without bound; our writer's chunks are ~1 MiB.
  if (uncompressed_size > kMaxChunkBytes) {
    throw Malformed("chunk of " + std::to_string(uncompressed_size) + " uncompressed bytes, more than the " +
                    std::to_string(kMaxChunkBytes) + " this reader accepts");
  }
  if (compression.empty()) {
    if (in.size() != uncompressed_size) throw Malformed("uncompressed chunk size does not match its records");
    return {in.begin(), in.end()};
  }
  Bytes out(static_cast<std::size_t>(uncompressed_size));
  if (compression == "zstd") {
    std::size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
    if (ZSTD_isError(n) != 0U) throw Malformed(std::string{"zstd: "} + ZSTD_getErrorName(n));
    if (n != out.size()) throw Malformed("zstd: chunk decompressed to " + std::to_string(n) + " bytes, expected " +
                                         std::to_string(out.size()));
    return out;
  }
  if (compression == "lz4") {
    LZ4F_dctx* raw_ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&raw_ctx, LZ4F_VERSION)) != 0U) {
      throw Malformed("lz4: cannot create a decompression context");
    }
    std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> ctx{raw_ctx, LZ4F_freeDecompressionContext};
    std::size_t produced = 0;
    std::size_t consumed = 0;
    while (consumed < in.size()) {
      std::size_t dst = out.size() - produced;
      std::size_t src = in.size() - consumed;
      std::size_t hint = LZ4F_decompress(ctx.get(), out.data() + produced, &dst, in.data() + consumed, &src, nullptr);
      if (LZ4F_isError(hint) != 0U) throw Malformed(std::string{"lz4: "} + LZ4F_getErrorName(hint));
      produced += dst;
      consumed += src;
      if (hint == 0) break;  // frame complete
      if (dst == 0 && src == 0) throw Malformed("lz4: frame longer than the stated uncompressed size");
    }
    if (produced != out.size()) {
      throw Malformed("lz4: chunk decompressed to " + std::to_string(produced) + " bytes, expected " +
                      std::to_string(out.size()));
    }
    return out;
  }
  throw Malformed("unknown chunk compression '" + std::string{compression} + "'");
}

}  // namespace detail
}  // namespace tt::mcap
