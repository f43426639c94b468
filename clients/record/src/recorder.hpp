#pragma once
// tt-record's recorder: raw DDS readers of the selected tt/ topics feeding one MCAP writer, on one loop thread.

#include <chrono>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <spdlog/logger.h>

#include "tt/dds/participant.hpp"
#include "tt/dds/wait_loop.hpp"
#include "tt/mcap/mcap.hpp"
#include "tt/record/raw.hpp"
#include "tt/record/sequence_gaps.hpp"
#include "tt/record/topics.hpp"

namespace tt::record {

struct RecorderOptions {
  std::filesystem::path out{"tt.mcap"};
  std::vector<std::string> topics;  ///< empty: every tt/ topic
  std::optional<std::chrono::nanoseconds> duration;  ///< none: until SIGINT/SIGTERM
  std::uint64_t chunk_size{1024 * 1024};
  /// The open chunk is written out (and the file flushed to the OS) once it has been open this long, so a
  /// crash of the recorder (SIGKILL, OOM kill) loses at most this much of the recording, plus one 0.1 s tick.
  std::chrono::nanoseconds chunk_duration{std::chrono::seconds{1}};
  mcap::Compression compression{mcap::Compression::zstd};
  std::chrono::nanoseconds progress_period{std::chrono::seconds{5}};
  /// How long messages of other topics are held back, at the start, so that the RigDescription (transient
  /// local: it arrives on matching the rig) is the first message of the file.
  std::chrono::nanoseconds description_wait{std::chrono::seconds{2}};
  tt::dds::DdsOptions dds;
};

/// What one topic's recording lacks, by the three counts a DDS reader offers.
struct TopicLoss {
  std::string topic;
  std::uint64_t recorded{0};
  std::uint64_t missed{0};           ///< sequence numbers skipped between taken samples (SequenceGaps)
  std::uint64_t sample_lost{0};      ///< the reader's SAMPLE_LOST status, total
  std::uint64_t sample_rejected{0};  ///< the reader's SAMPLE_REJECTED status, total
  std::uint64_t writers{0};          ///< writers a sample was taken from
};

struct RecorderStats {
  std::uint64_t messages{0};
  std::uint64_t bytes{0};  ///< file size at the end
  std::vector<std::uint64_t> messages_per_topic;  ///< in the order of the selected topics
  std::vector<TopicLoss> loss;                    ///< the same order
};

/// The name of the Metadata record tt-record writes its loss counts into: keys "<topic>.<count>" with count
/// recorded, missed, sample_lost, sample_rejected, writers (decimal).
inline constexpr const char* kLossMetadataName = "tt-record loss";

class Recorder {
 public:
  /// Creates the participant, the MCAP file (schemas and channels written at once, RigDescription's first) and
  /// a raw reader per topic. Throws DdsError, McapError, std::invalid_argument (unknown topic).
  Recorder(RecorderOptions options, std::shared_ptr<spdlog::logger> log);

  /// Records until the duration ends, stop(), or SIGINT/SIGTERM; then closes the file (valid MCAP).
  RecorderStats run();
  void stop() noexcept { loop_.stop(); }

 private:
  struct Topic {
    const TopicType* type;
    std::unique_ptr<RawReader> reader;
    std::uint16_t channel{};
    std::uint64_t count{0};
    SequenceGaps gaps;
  };
  struct Held {
    std::uint16_t channel;
    std::uint64_t log_time;
    std::uint64_t publish_time;
    std::vector<std::uint8_t> cdr;
  };
  void drain(Topic& topic);
  void release_held();
  void progress();
  void flush_old_chunk();
  [[nodiscard]] TopicLoss loss_of(const Topic& topic) const;

  RecorderOptions options_;
  std::shared_ptr<spdlog::logger> log_;
  tt::dds::Participant participant_;
  mcap::Writer writer_;
  std::vector<Topic> topics_;
  tt::dds::WaitLoop loop_;
  bool holding_{false};  // holding other topics back until the description arrives
  std::chrono::steady_clock::time_point hold_until_;
  std::deque<Held> held_;
  std::chrono::steady_clock::time_point started_;
  std::uint64_t started_wall_ns_{0};  // samples published before it count as history, not as loss
  std::uint64_t last_progress_messages_{0};
  std::chrono::steady_clock::time_point last_progress_;
  std::optional<std::chrono::steady_clock::time_point> chunk_open_since_;  // first tick that saw it open
};

}  // namespace tt::record
