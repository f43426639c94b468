// Writes the seed corpus of tt_mcap_reader_fuzz into DIR: small recordings of every shape tt::mcap writes
// (each compression, one and several chunks, a channel without schema, an empty file) and their truncated
// halves, so the fuzzer starts from valid structure and from the damage tt-record leaves after a crash.
// Larger recordings (tests/record/data/*.mcap) are added to the corpus by the ctest entry directly.
//
//   tt_mcap_fuzz_seeds DIR
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "tt/mcap/mcap.hpp"

namespace {

namespace fs = std::filesystem;

void write_recording(const fs::path& path, tt::mcap::Compression compression, std::uint64_t chunk_size,
                     int messages) {
  tt::mcap::Writer w{path, {.profile = "ros2", .library = "seed", .compression = compression,
                            .chunk_size = chunk_size}};
  const auto schema = w.add_schema("tt::Sample", "omgidl", "module tt { struct Sample { long long stamp_ns; }; };");
  const auto state = w.add_channel(schema, "tt/rig/state", "cdr", {{"reliability", "reliable"}});
  const auto raw = w.add_channel(0, "raw", "application/octet-stream", {});
  for (int i = 0; i < messages; ++i) {
    const std::uint8_t cdr[12] = {0, 1, 0, 0, static_cast<std::uint8_t>(i), 0, 0, 0, 0, 0, 0, 0};
    w.write(i % 3 == 2 ? raw : state, 1000U * static_cast<unsigned>(i), 1000U * static_cast<unsigned>(i), cdr);
  }
  w.close();
}

void write_half(const fs::path& from, const fs::path& to) {
  std::ifstream in{from, std::ios::binary};
  std::string bytes{std::istreambuf_iterator<char>{in}, std::istreambuf_iterator<char>{}};
  std::ofstream{to, std::ios::binary} << bytes.substr(0, bytes.size() / 2);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fputs("usage: tt_mcap_fuzz_seeds DIR\n", stderr);
    return 1;
  }
  try {
    const fs::path dir = argv[1];
    fs::create_directories(dir);
    using tt::mcap::Compression;
    const struct {
      const char* name;
      Compression compression;
      std::uint64_t chunk_size;
      int messages;
    } seeds[] = {{"empty.mcap", Compression::none, 1024, 0},
                 {"none.mcap", Compression::none, 1024, 6},
                 {"zstd.mcap", Compression::zstd, 1024, 6},
                 {"lz4.mcap", Compression::lz4, 1024, 6},
                 {"zstd_chunks.mcap", Compression::zstd, 64, 12},
                 {"lz4_chunks.mcap", Compression::lz4, 64, 12}};
    for (const auto& s : seeds) {
      write_recording(dir / s.name, s.compression, s.chunk_size, s.messages);
      write_half(dir / s.name, dir / (std::string{"half_"} + s.name));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tt_mcap_fuzz_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
