// tt-record: records tt/ topics into an MCAP file (DESIGN.md §6). Data goes to the file; logs to stderr.
#include <charconv>
#include <cstdio>

#include <spdlog/spdlog.h>

#include "recorder.hpp"
#include "tt/cli/args.hpp"
#include "tt/dds/node.hpp"
#include "tt/dds/options.hpp"

namespace {
constexpr const char* kUsage = R"(usage: tt-record [--out FILE] [--topics a,b] [--duration S] [--chunk-size BYTES]
                 [--chunk-duration S] [--compression zstd|lz4|none] [--progress S] [--description-wait S]
                 [DDS options]

Records the tt/ topics (all, or those of --topics) into an MCAP file (default tt.mcap), until --duration
seconds have passed or SIGINT/SIGTERM; either way the file is finished and valid. Each message is the CDR
sample as it travelled (encapsulation header included); log time = reception, publish time = the writer's
source timestamp, both ns since the Unix epoch. The RigDescription is recorded first: other topics are held
back up to --description-wait seconds (default 2; 0: do not wait) until it arrives. A chunk is written out
when it reaches --chunk-size bytes (default 1 MiB) or has been open --chunk-duration seconds (default 1): a
crash of the recorder loses at most that last stretch, and the intact part stays readable (tt-replay).
On stop it prints per topic what it recorded and what it missed: sequence numbers skipped between the samples
taken from each writer ("missed"), and the readers' SAMPLE_LOST and SAMPLE_REJECTED statuses; the same counts
go into the file, as a Metadata record named "tt-record loss" (keys "<topic>.recorded", ".missed", ...).
)";
}  // namespace

int main(int argc, char** argv) {
  return tt::dds::run_main("tt-record", argc, argv, [](tt::dds::MainContext& ctx) {
    tt::cli::Args args{ctx.args};
    if (args.help()) {
      std::fputs(kUsage, stdout);
      std::fputs(std::string{tt::dds::dds_options_help()}.c_str(), stdout);
      return 0;
    }
    tt::record::RecorderOptions options;
    options.dds = ctx.dds;
    options.out = args.string("--out", "tt.mcap");
    options.topics = tt::record::split_list(args.string("--topics", ""));
    (void)tt::record::select_topics(options.topics);  // an unknown name fails before any file is created
    if (auto d = args.value("--duration")) {
      tt::cli::Args one{{"--duration", *d}};
      options.duration = std::chrono::duration_cast<std::chrono::nanoseconds>(
          std::chrono::duration<double>(one.positive("--duration", 1.0)));
    }
    if (auto c = args.value("--chunk-size")) {
      std::uint64_t bytes = 0;
      auto [end, ec] = std::from_chars(c->data(), c->data() + c->size(), bytes);
      if (ec != std::errc{} || end != c->data() + c->size() || bytes == 0) {
        throw std::invalid_argument("--chunk-size: '" + *c + "' is not a positive number of bytes");
      }
      options.chunk_size = bytes;
    }
    options.chunk_duration = std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::duration<double>(args.positive("--chunk-duration", 1.0)));
    options.compression = tt::mcap::parse_compression(args.string("--compression", "zstd"));
    options.progress_period = std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::duration<double>(args.positive("--progress", 5.0)));
    const double wait = args.number("--description-wait", 2.0);
    if (wait < 0) throw std::invalid_argument("--description-wait: must be >= 0");
    options.description_wait =
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(wait));
    args.finish();

    tt::record::Recorder recorder{options, ctx.log};
    const tt::record::RecorderStats stats = recorder.run();
    ctx.log->info("wrote {}: {} messages, {} bytes", options.out.string(), stats.messages, stats.bytes);
    // Per topic, on stdout (data, not a log): what the file lacks, never silent even when it is nothing.
    std::printf("%-22s %10s %10s %12s %16s %8s\n", "topic", "recorded", "missed", "sample_lost", "sample_rejected",
                "writers");
    for (const tt::record::TopicLoss& l : stats.loss) {
      std::printf("%-22s %10llu %10llu %12llu %16llu %8llu\n", l.topic.c_str(),
                  static_cast<unsigned long long>(l.recorded), static_cast<unsigned long long>(l.missed),
                  static_cast<unsigned long long>(l.sample_lost), static_cast<unsigned long long>(l.sample_rejected),
                  static_cast<unsigned long long>(l.writers));
    }
    std::fflush(stdout);
    return 0;
  });
}
