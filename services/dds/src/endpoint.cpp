#include "tt/dds/endpoint.hpp"

#include <thread>

#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <spdlog/spdlog.h>

#include "tt/dds/shutdown.hpp"
#include "tt/dds/wait_loop.hpp"

namespace tt::dds {
namespace fdds = eprosima::fastdds::dds;

namespace {

constexpr auto kPollInterval = std::chrono::milliseconds{10};

template <class Predicate> bool poll_until(Predicate&& done, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    if (done()) return true;
    if (std::chrono::steady_clock::now() >= deadline || ShutdownSignal::instance().requested()) return false;
    std::this_thread::sleep_for(kPollInterval);
  }
}

eprosima::fastrtps::Duration_t to_duration(std::chrono::nanoseconds t) {
  const auto ns = std::max<std::int64_t>(0, t.count());
  return eprosima::fastrtps::Duration_t{static_cast<std::int32_t>(ns / 1'000'000'000),
                          static_cast<std::uint32_t>(ns % 1'000'000'000)};
}

}  // namespace

// ---------------------------------------------------------------------------------------------------- writer

WriterBase::WriterBase(Participant& participant, std::string topic_name, std::unique_ptr<fdds::TopicDataType> type,
                       const std::string& qos_profile)
    : entities_{participant.entities()}, topic_name_{std::move(topic_name)} {
  const fdds::DataWriterQos qos = participant.writer_qos(qos_profile);
  fdds::Topic& topic = participant.topic(topic_name_, std::move(type));
  std::lock_guard lock{entities_->mutex};
  writer_ = entities_->publisher->create_datawriter(&topic, qos);
  if (writer_ == nullptr) {
    throw DdsError("dds: could not create the writer of '" + topic_name_ + "' with QoS profile '" + qos_profile +
                   "' (inconsistent QoS? see the Fast DDS log above)");
  }
}

WriterBase::WriterBase(WriterBase&& other) noexcept
    : entities_{std::move(other.entities_)},
      topic_name_{std::move(other.topic_name_)},
      writer_{std::exchange(other.writer_, nullptr)},
      seq_{other.seq_},
      failed_writes_{other.failed_writes_} {}

WriterBase::~WriterBase() {
  if (writer_ == nullptr) return;
  std::lock_guard lock{entities_->mutex};
  if (entities_->publisher->delete_datawriter(writer_) != ReturnCode_t::RETCODE_OK) {
    spdlog::error("dds: could not delete the writer of '{}'", topic_name_);
  }
}

bool WriterBase::write_raw(void* sample) {
  if (writer_->write(sample)) return true;
  // Rate-limited: a writer refused at 1 kHz must not flood the log.
  if (failed_writes_++ % 1000 == 0) {
    spdlog::warn("dds: write on '{}' refused ({} refused so far)", topic_name_, failed_writes_);
  }
  return false;
}

int WriterBase::matched_readers() const {
  fdds::PublicationMatchedStatus status;
  return writer_->get_publication_matched_status(status) == ReturnCode_t::RETCODE_OK ? status.current_count : 0;
}

bool WriterBase::wait_for_readers(int count, std::chrono::milliseconds timeout) const {
  return poll_until([&] { return matched_readers() >= count; }, timeout);
}

bool WriterBase::wait_for_acknowledgments(std::chrono::milliseconds timeout) {
  return writer_->wait_for_acknowledgments(to_duration(timeout)) == ReturnCode_t::RETCODE_OK;
}

std::int32_t WriterBase::offered_deadline_missed_total() const {
  fdds::OfferedDeadlineMissedStatus status;
  return writer_->get_offered_deadline_missed_status(status) == ReturnCode_t::RETCODE_OK ? status.total_count : 0;
}

// ---------------------------------------------------------------------------------------------------- reader

ReaderBase::ReaderBase(Participant& participant, std::string topic_name, std::unique_ptr<fdds::TopicDataType> type,
                       const std::string& qos_profile)
    : entities_{participant.entities()}, topic_name_{std::move(topic_name)} {
  const fdds::DataReaderQos qos = participant.reader_qos(qos_profile);
  fdds::Topic& topic = participant.topic(topic_name_, std::move(type));
  std::lock_guard lock{entities_->mutex};
  reader_ = entities_->subscriber->create_datareader(&topic, qos);
  if (reader_ == nullptr) {
    throw DdsError("dds: could not create the reader of '" + topic_name_ + "' with QoS profile '" + qos_profile +
                   "' (inconsistent QoS? see the Fast DDS log above)");
  }
}

ReaderBase::ReaderBase(ReaderBase&& other) noexcept
    : entities_{std::move(other.entities_)},
      topic_name_{std::move(other.topic_name_)},
      reader_{std::exchange(other.reader_, nullptr)},
      loops_{std::move(other.loops_)},
      deadline_missed_{other.deadline_missed_},
      liveliness_{other.liveliness_} {
  other.loops_.clear();
  for (WaitLoop* loop : loops_) loop->repoint(other, *this);
}

ReaderBase::~ReaderBase() {
  // Copy: forget() does not touch loops_, but keep the iteration independent of it anyway.
  for (WaitLoop* loop : std::vector<WaitLoop*>{loops_}) loop->forget(*this);
  if (reader_ == nullptr) return;
  std::lock_guard lock{entities_->mutex};
  if (entities_->subscriber->delete_datareader(reader_) != ReturnCode_t::RETCODE_OK) {
    spdlog::error("dds: could not delete the reader of '{}'", topic_name_);
  }
}

int ReaderBase::matched_writers() const {
  fdds::SubscriptionMatchedStatus status;
  return reader_->get_subscription_matched_status(status) == ReturnCode_t::RETCODE_OK ? status.current_count : 0;
}

bool ReaderBase::wait_for_writers(int count, std::chrono::milliseconds timeout) const {
  return poll_until([&] { return matched_writers() >= count; }, timeout);
}

fdds::StatusCondition& ReaderBase::status_condition() { return reader_->get_statuscondition(); }

void ReaderBase::refresh_statuses(const fdds::StatusMask& changed) {
  if (changed.is_active(fdds::StatusMask::requested_deadline_missed())) {
    reader_->get_requested_deadline_missed_status(deadline_missed_);
  }
  if (changed.is_active(fdds::StatusMask::liveliness_changed())) {
    reader_->get_liveliness_changed_status(liveliness_);
  }
}

bool ReaderBase::take_raw(void* sample, fdds::SampleInfo& info) {
  while (reader_->take_next_sample(sample, &info) == ReturnCode_t::RETCODE_OK) {
    if (info.valid_data) return true;
  }
  return false;
}

}  // namespace tt::dds
