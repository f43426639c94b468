#include "recorder.hpp"

#include <algorithm>
#include <vector>

#include <fastdds/dds/subscriber/DataReader.hpp>
#include <spdlog/spdlog.h>

#include "tt/msgs/topics.hpp"
#include "tt/record/schemas.hpp"

namespace tt::record {

namespace {
std::uint64_t wall_ns() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
}
// Held-back messages are bounded: a rig without a description must not make the recorder grow without end.
constexpr std::size_t kMaxHeld = 100'000;
}  // namespace

Recorder::Recorder(RecorderOptions options, std::shared_ptr<spdlog::logger> log)
    : options_{std::move(options)},
      log_{std::move(log)},
      participant_{options_.dds, "tt-record"},
      writer_{options_.out, mcap::WriterOptions{.profile = "",
                                                .library = "tt-record (tensegrity-twin)",
                                                .compression = options_.compression,
                                                .chunk_size = options_.chunk_size}} {
  for (const TopicType* type : select_topics(options_.topics)) {
    const std::uint16_t schema = writer_.add_schema(std::string{type->type_name}, "omgidl",
                                                    self_contained_idl(type->idl_file));
    const std::string topic{type->topic};
    Topic t{type, nullptr, writer_.add_channel(schema, topic, "cdr", qos_metadata(participant_, topic)), 0, {}};
    t.reader = std::make_unique<RawReader>(participant_, *type);
    topics_.push_back(std::move(t));
  }
  holding_ = options_.description_wait.count() > 0 && !topics_.empty() &&
             topics_.front().type->topic == tt::topics::kRigDescription;
  for (Topic& t : topics_) loop_.on_data(*t.reader, [this, &t] { drain(t); });
  loop_.every(std::chrono::milliseconds{100}, [this] {
    if (holding_ && std::chrono::steady_clock::now() >= hold_until_) {
      log_->warn("no RigDescription within {} s: recording without it first",
                 std::chrono::duration<double>(options_.description_wait).count());
      release_held();
    }
    flush_old_chunk();
    if (std::chrono::steady_clock::now() - last_progress_ >= options_.progress_period) progress();
  });
}

void Recorder::flush_old_chunk() {
  if (writer_.open_chunk_bytes() == 0) {
    chunk_open_since_.reset();
    return;
  }
  const auto now = std::chrono::steady_clock::now();
  if (!chunk_open_since_) chunk_open_since_ = now;
  if (now - *chunk_open_since_ >= options_.chunk_duration) {
    writer_.flush();
    chunk_open_since_.reset();
  }
}

void Recorder::drain(Topic& topic) {
  // A keyed topic (tt/plan/goal_status) hands out what it has instance by instance, not in arrival order:
  // the batch is put back in the order it was published (source timestamp, then the writer's sequence
  // number) before it is written, so that a replay publishes it in that order too.
  struct Taken {
    std::uint64_t publish_time;
    std::uint64_t sequence;
    WriterGuid writer;
    RawSample sample;
  };
  std::vector<Taken> batch;
  RawSample sample;
  eprosima::fastdds::dds::SampleInfo info;
  while (topic.reader->take(sample, info)) {
    const auto& ts = info.source_timestamp;
    const std::uint64_t publish_time =
        ts.seconds() < 0 ? 0 : static_cast<std::uint64_t>(ts.seconds()) * 1'000'000'000U + ts.nanosec();
    WriterGuid writer{};
    const auto& guid = info.sample_identity.writer_guid();
    std::copy(std::begin(guid.guidPrefix.value), std::end(guid.guidPrefix.value), writer.begin());
    std::copy(std::begin(guid.entityId.value), std::end(guid.entityId.value), writer.begin() + 12);
    batch.push_back({publish_time, info.sample_identity.sequence_number().to64long(), writer, std::move(sample)});
    sample = RawSample{};
  }
  std::stable_sort(batch.begin(), batch.end(), [](const Taken& a, const Taken& b) {
    return a.publish_time != b.publish_time ? a.publish_time < b.publish_time : a.sequence < b.sequence;
  });
  const std::uint64_t log_time = wall_ns();
  for (Taken& t : batch) {
    ++topic.count;
    count_sample(topic.gaps, t.writer, t.sequence, t.publish_time < started_wall_ns_);
    if (holding_ && &topic != &topics_.front()) {
      held_.push_back({topic.channel, log_time, t.publish_time, std::move(t.sample.cdr)});
      if (held_.size() >= kMaxHeld) {
        log_->warn("{} messages held back waiting for a RigDescription: recording without it first", held_.size());
        release_held();
      }
      continue;
    }
    writer_.write(topic.channel, log_time, t.publish_time, t.sample.cdr);
    if (holding_) release_held();  // the description is written: now what came before it
  }
}

void Recorder::release_held() {
  holding_ = false;
  for (const Held& h : held_) writer_.write(h.channel, h.log_time, h.publish_time, h.cdr);
  held_.clear();
}

void Recorder::progress() {
  const auto now = std::chrono::steady_clock::now();
  const double dt = std::chrono::duration<double>(now - last_progress_).count();
  const std::uint64_t n = writer_.message_count();
  std::uint64_t missed = 0;
  for (const Topic& t : topics_) missed += t.gaps.missed;
  log_->info("recording {}: {} messages, {:.1f} MB, {:.0f} msg/s, {} missed", options_.out.string(), n,
             static_cast<double>(writer_.bytes_written()) / 1e6,
             dt > 0 ? static_cast<double>(n - last_progress_messages_) / dt : 0.0, missed);
  last_progress_messages_ = n;
  last_progress_ = now;
}

TopicLoss Recorder::loss_of(const Topic& topic) const {
  TopicLoss loss{.topic = std::string{topic.type->topic},
                 .recorded = topic.count,
                 .missed = topic.gaps.missed,
                 .writers = topic.gaps.writers.size()};
  eprosima::fastdds::dds::SampleLostStatus lost;
  if (topic.reader->native().get_sample_lost_status(lost) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    loss.sample_lost = static_cast<std::uint64_t>(std::max(lost.total_count, 0));
  }
  eprosima::fastdds::dds::SampleRejectedStatus rejected;
  if (topic.reader->native().get_sample_rejected_status(rejected) ==
      eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    loss.sample_rejected = rejected.total_count;
  }
  return loss;
}

RecorderStats Recorder::run() {
  started_ = std::chrono::steady_clock::now();
  started_wall_ns_ = wall_ns();
  last_progress_ = started_;
  hold_until_ = started_ + options_.description_wait;
  log_->info("recording {} topic(s) into {}", topics_.size(), options_.out.string());
  if (options_.duration) {
    loop_.run_until([] { return false; }, *options_.duration);
  } else {
    loop_.run();
  }
  // Whatever is still queued in the readers belongs to the recording.
  for (Topic& t : topics_) drain(t);
  release_held();
  RecorderStats stats;
  mcap::Metadata metadata;
  for (const Topic& t : topics_) {
    stats.messages_per_topic.push_back(t.count);
    TopicLoss loss = loss_of(t);
    metadata[loss.topic + ".recorded"] = std::to_string(loss.recorded);
    metadata[loss.topic + ".missed"] = std::to_string(loss.missed);
    metadata[loss.topic + ".sample_lost"] = std::to_string(loss.sample_lost);
    metadata[loss.topic + ".sample_rejected"] = std::to_string(loss.sample_rejected);
    metadata[loss.topic + ".writers"] = std::to_string(loss.writers);
    stats.loss.push_back(std::move(loss));
  }
  writer_.write_metadata(kLossMetadataName, metadata);
  writer_.close();
  stats.messages = writer_.message_count();
  stats.bytes = writer_.bytes_written();
  return stats;
}

}  // namespace tt::record
