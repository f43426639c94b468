// tt-record and tt-replay end to end over DDS (the local profile, domains 120 and 121), with RigState samples
// (the largest periodic topic):
//  - BM_RecordRigState/rate/zstd/seconds: a publisher offering `rate` samples per second for `seconds` into
//    tt-record (a process, as deployed). Prints: achieved_rate (what the publisher managed), recorded_rate
//    (what the file holds per second of publishing), lost = published - recorded, missed = what tt-record
//    says it missed (its 'tt-record loss' metadata: sequence gaps; equal to lost unless the first or last
//    samples went missing), the CPU of tt-record (rusage of the reaped child, start and shutdown included) and
//    of the publisher process, per message and as a share of one core, and bytes/msg = file size / recorded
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

#include <sys/resource.h>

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

double cpu_s(int who) {
  rusage u{};
  ::getrusage(who, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

std::size_t state_messages(const tt::mcap::Reader& r) {
  return static_cast<std::size_t>(std::count_if(r.messages().begin(), r.messages().end(), [&](const auto& m) {
    return r.channels().at(m.channel_id).topic == kTopic;
  }));
}

void BM_RecordRigState(benchmark::State& state) {
  const std::int64_t rate = state.range(0);
  const bool compressed = state.range(1) != 0;
  const auto seconds = std::chrono::seconds{state.range(2)};
  const fs::path file = compressed ? recording_at(rate) : work_dir() / "uncompressed.mcap";
  std::uint64_t published = 0;
  std::size_t recorded = 0;
  double achieved_rate = 0;
  double publish_s = 0;
  double missed = -1;
  double recorder_cpu_s = 0;
  double publisher_cpu_s = 0;
  for (auto _ : state) {
    const double children_before = cpu_s(RUSAGE_CHILDREN);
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
    const double self_before = cpu_s(RUSAGE_SELF);
    const auto begin = std::chrono::steady_clock::now();
    auto next = begin;
    published = 0;
    while (next < begin + seconds) {
      tt::RigState& sample = samples[published % samples.size()];
      sample.header().stamp_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(next - begin).count());
      if (writer.write(sample)) ++published;
      next += period;
      std::this_thread::sleep_until(next);
    }
    publish_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    achieved_rate = static_cast<double>(published) / publish_s;
    (void)writer.wait_for_acknowledgments(5000ms);
    std::this_thread::sleep_for(300ms);
    recorder.signal(SIGINT);
    if (recorder.wait(20s) != 0) {
      state.SkipWithError(("tt-record failed: " + recorder.output()).c_str());
      return;
    }
    publisher_cpu_s = cpu_s(RUSAGE_SELF) - self_before;
    recorder_cpu_s = cpu_s(RUSAGE_CHILDREN) - children_before;
    const auto r = tt::mcap::Reader::open(file);
    recorded = state_messages(r);
    for (const auto& [name, values] : r.metadata()) {
      auto m = values.find(kTopic + ".missed");
      if (name == "tt-record loss" && m != values.end()) missed = std::stod(m->second);
    }
  }
  state.counters["offered_rate"] = static_cast<double>(rate);
  state.counters["recorded_rate"] = publish_s > 0 ? static_cast<double>(recorded) / publish_s : 0;
  state.counters["missed"] = missed;  // -1: the file has no loss metadata
  state.counters["rec_cpu_us/msg"] = recorded > 0 ? recorder_cpu_s * 1e6 / static_cast<double>(recorded) : 0;
  state.counters["rec_cpu_core"] = publish_s > 0 ? recorder_cpu_s / publish_s : 0;
  state.counters["pub_cpu_us/msg"] = published > 0 ? publisher_cpu_s * 1e6 / static_cast<double>(published) : 0;
  state.counters["published"] = static_cast<double>(published);
  state.counters["recorded"] = static_cast<double>(recorded);
  state.counters["lost"] = static_cast<double>(published) - static_cast<double>(recorded);
  state.counters["achieved_rate"] = achieved_rate;
  state.counters["bytes/msg"] = recorded > 0 ? static_cast<double>(fs::file_size(file)) / static_cast<double>(recorded) : 0;
}
// Args: rate [1/s], zstd (1) or uncompressed (0), seconds. Loss at a given rate varies from run to run (it comes
// from the scheduling of two cores), hence the repetitions. The 60 s run at 100k/s is the target of issue 16
// (rosbag2's benchmark load); pick it with --benchmark_filter='rate:100000/zstd:1/seconds:60'.
BENCHMARK(BM_RecordRigState)
    ->ArgNames({"rate", "zstd", "seconds"})
    ->Args({500, 1, 1})->Args({500, 0, 1})->Args({2000, 1, 1})->Args({5000, 1, 1})->Args({10000, 1, 1})
    ->Args({20000, 1, 1})->Args({50000, 1, 1})->Args({100000, 1, 1})->Args({100000, 0, 1})
    ->Repetitions(3)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK(BM_RecordRigState)
    ->ArgNames({"rate", "zstd", "seconds"})
    ->Args({100000, 1, 60})->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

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
