// tt-record and tt-replay end to end over DDS (the local profile, domains 120 and 121), with RigState samples
// (the largest periodic topic):
//  - BM_RecordRigState/rate: a publisher at `rate` samples per second for 1 s into tt-record (a process, as
//    deployed); counts what the file holds. lost = published - recorded; bytes/msg = file size / recorded
//    (zstd or none, default chunks). The highest rate with lost = 0 is what tt-record sustains here.
//  - BM_ReplayTiming: the 500 Hz recording replayed by tt-replay at rate 1 into a reader; the error of each
//    sample's reception time (SampleInfo.reception_timestamp, relative to the first) against its recorded
//    log time (relative to the first): p50, p99 and max of |error|.
// Needs tt-record and tt-replay built beside it. Never run by ctest.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "process.hpp"
#include "sample_values.hpp"
#include "tt/dds/endpoint.hpp"
#include "tt/dds/participant.hpp"
#include "tt/mcap/mcap.hpp"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/topics.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

constexpr int kRecordDomain = 120;
constexpr int kReplayDomain = 121;
const std::string kTopic{tt::topics::kRigState};

fs::path work_dir() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("bench_record_dds_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

fs::path recording_at(std::int64_t rate) { return work_dir() / ("rig_state_" + std::to_string(rate) + ".mcap"); }

tt::dds::DdsOptions dds(int domain) {
  tt::dds::DdsOptions o;
  o.profile_file = TT_LOCAL_PROFILE;
  o.domain_id = domain;
  return o;
}

std::size_t state_messages(const tt::mcap::Reader& r) {
  return static_cast<std::size_t>(std::count_if(r.messages().begin(), r.messages().end(), [&](const auto& m) {
    return r.channels().at(m.channel_id).topic == kTopic;
  }));
}

void BM_RecordRigState(benchmark::State& state) {
  const std::int64_t rate = state.range(0);
  const bool compressed = state.range(1) != 0;
  const fs::path file = compressed ? recording_at(rate) : work_dir() / "uncompressed.mcap";
  std::uint64_t published = 0;
  std::size_t recorded = 0;
  double achieved_rate = 0;
  for (auto _ : state) {
    tt::test::Process recorder{{TT_RECORD_EXE, "--out", file.string(), "--topics", kTopic,
                                "--description-wait", "0", "--compression", compressed ? "zstd" : "none", "--profile-file", TT_LOCAL_PROFILE, "--domain",
                                std::to_string(kRecordDomain)},
                               work_dir() / "recorder.log"};
    tt::dds::Participant participant{dds(kRecordDomain), "bench-record-publisher"};
    tt::dds::Writer<tt::RigStatePubSubType> writer{participant, kTopic};
    if (!writer.wait_for_readers(1, 15s)) {
      state.SkipWithError("tt-record did not match tt/rig/state");
      return;
    }
    std::this_thread::sleep_for(200ms);  // the recorder's loop running before the first sample
    // 256 distinct samples (tt::test's field-by-field values), cycled: the zstd figure depends on content (it
    // finds the repeats within a chunk); the uncompressed figure (zstd:0) is the bound.
    std::vector<tt::RigState> samples;
    for (std::uint64_t i = 0; i < 256; ++i) samples.push_back(tt::test::make_sample<tt::RigState>(i));
    const auto period = std::chrono::nanoseconds{1'000'000'000 / rate};
    const auto begin = std::chrono::steady_clock::now();
    auto next = begin;
    published = 0;
    while (next < begin + 1s) {
      tt::RigState& sample = samples[published % samples.size()];
      sample.header().stamp_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(next - begin).count());
      if (writer.write(sample)) ++published;
      next += period;
      std::this_thread::sleep_until(next);
    }
    achieved_rate = static_cast<double>(published) /
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    (void)writer.wait_for_acknowledgments(5000ms);
    std::this_thread::sleep_for(300ms);
    recorder.signal(SIGINT);
    if (recorder.wait(20s) != 0) {
      state.SkipWithError(("tt-record failed: " + recorder.output()).c_str());
      return;
    }
    recorded = state_messages(tt::mcap::Reader::open(file));
  }
  state.counters["published"] = static_cast<double>(published);
  state.counters["recorded"] = static_cast<double>(recorded);
  state.counters["lost"] = static_cast<double>(published) - static_cast<double>(recorded);
  state.counters["achieved_rate"] = achieved_rate;
  state.counters["bytes/msg"] = recorded > 0 ? static_cast<double>(fs::file_size(file)) / static_cast<double>(recorded) : 0;
}
// Args: rate [1/s], zstd (1) or uncompressed (0). Loss at a given rate varies from run to run (it comes from the
// scheduling of two cores), hence the repetitions.
BENCHMARK(BM_RecordRigState)
    ->ArgNames({"rate", "zstd"})
    ->Args({500, 1})->Args({500, 0})->Args({2000, 1})->Args({5000, 1})->Args({10000, 1})->Args({20000, 1})
    ->Args({50000, 1})->Repetitions(3)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[static_cast<std::size_t>(std::lround(p * static_cast<double>(v.size() - 1)))];
}

void BM_ReplayTiming(benchmark::State& state) {
  const fs::path file = recording_at(500);
  if (!fs::exists(file)) {
    state.SkipWithError("run BM_RecordRigState/rate:500/zstd:1 first (it makes the recording)");
    return;
  }
  const auto r = tt::mcap::Reader::open(file);
  std::vector<std::int64_t> log_ns;
  for (const auto& m : r.messages()) log_ns.push_back(static_cast<std::int64_t>(m.log_time));
  std::vector<double> error_us;
  std::size_t received = 0;
  for (auto _ : state) {
    tt::dds::Participant participant{dds(kReplayDomain), "bench-replay-subscriber"};
    tt::dds::Reader<tt::RigStatePubSubType> reader{participant, kTopic};
    tt::test::Process replay{{TT_REPLAY_EXE, file.string(), "--rate", "1", "--wait-readers", "10", "--profile-file",
                              TT_LOCAL_PROFILE, "--domain", std::to_string(kReplayDomain)},
                             work_dir() / "replay.log"};
    std::vector<std::int64_t> reception_ns;
    auto take = [&] {
      reader.take_all([&](const tt::RigState&, const eprosima::fastdds::dds::SampleInfo& info) {
        reception_ns.push_back(info.reception_timestamp.to_ns());
      });
    };
    while (!replay.wait(0ms)) {
      take();
      std::this_thread::sleep_for(5ms);  // reception times are stamped by Fast DDS, not by this loop
    }
    take();
    received = reception_ns.size();
    error_us.clear();
    for (std::size_t i = 0; i < std::min(reception_ns.size(), log_ns.size()); ++i) {
      const double e = static_cast<double>((reception_ns[i] - reception_ns[0]) - (log_ns[i] - log_ns[0])) * 1e-3;
      error_us.push_back(std::abs(e));
    }
  }
  state.counters["recorded"] = static_cast<double>(log_ns.size());
  state.counters["received"] = static_cast<double>(received);
  state.counters["err_p50_us"] = percentile(error_us, 0.5);
  state.counters["err_p99_us"] = percentile(error_us, 0.99);
  state.counters["err_max_us"] = percentile(error_us, 1.0);
}
BENCHMARK(BM_ReplayTiming)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
