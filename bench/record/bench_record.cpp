// MCAP writing and reading of RigState-sized samples (the largest periodic topic, 288 bytes on the wire):
// messages per second through tt::mcap's writer per compression, and the file's bytes per message.
// The DDS side (what tt-record sustains end to end, replay timing error): bench_record_dds.cpp.
#include <benchmark/benchmark.h>

#include <filesystem>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "sample_values.hpp"
#include "tt/mcap/mcap.hpp"
#include "tt/msgs/RigStatePubSubTypes.h"

namespace {

tt::mcap::Bytes rig_state_cdr(std::uint64_t salt) {
  tt::RigStatePubSubType type;
  auto s = tt::test::make_sample<tt::RigState>(salt);
  eprosima::fastrtps::rtps::SerializedPayload_t payload{type.m_typeSize};
  type.serialize(&s, &payload);
  tt::mcap::Bytes b(payload.data, payload.data + payload.length);
  b.resize((b.size() + 3) / 4 * 4, 0);  // as on the wire
  return b;
}

void BM_WriteRigState(benchmark::State& state) {
  const auto compression = static_cast<tt::mcap::Compression>(state.range(0));
  const auto path = std::filesystem::temp_directory_path() / "bench_record.mcap";
  std::vector<tt::mcap::Bytes> samples;
  for (std::uint64_t i = 0; i < 64; ++i) samples.push_back(rig_state_cdr(i));
  std::uint64_t messages = 0;
  double bytes_per_message = 0;
  for (auto _ : state) {
    tt::mcap::Writer w{path, {.profile = "", .library = "bench", .compression = compression, .chunk_size = 1 << 20}};
    auto c = w.add_channel(w.add_schema("tt::RigState", "omgidl", "..."), "tt/rig/state", "cdr", {});
    const std::uint64_t n = 20000;
    for (std::uint64_t i = 0; i < n; ++i) w.write(c, 1'000'000 * i, 1'000'000 * i, samples[i % samples.size()]);
    w.close();
    messages += n;
    bytes_per_message = static_cast<double>(std::filesystem::file_size(path)) / static_cast<double>(n);
  }
  state.counters["msg/s"] = benchmark::Counter(static_cast<double>(messages), benchmark::Counter::kIsRate);
  state.counters["bytes/msg"] = bytes_per_message;
  std::filesystem::remove(path);
}
BENCHMARK(BM_WriteRigState)->Arg(0)->Arg(1)->Arg(2)->ArgName("none0_zstd1_lz4_2")->Unit(benchmark::kMillisecond);

void BM_ReadRigState(benchmark::State& state) {
  const auto path = std::filesystem::temp_directory_path() / "bench_record_read.mcap";
  {
    tt::mcap::Writer w{path, {}};
    auto c = w.add_channel(w.add_schema("tt::RigState", "omgidl", "..."), "tt/rig/state", "cdr", {});
    for (std::uint64_t i = 0; i < 20000; ++i) w.write(c, i, i, rig_state_cdr(i % 64));
  }
  std::uint64_t messages = 0;
  for (auto _ : state) {
    auto r = tt::mcap::Reader::open(path);
    messages += r.messages().size();
    benchmark::DoNotOptimize(r.messages().data());
  }
  state.counters["msg/s"] = benchmark::Counter(static_cast<double>(messages), benchmark::Counter::kIsRate);
  std::filesystem::remove(path);
}
BENCHMARK(BM_ReadRigState)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
