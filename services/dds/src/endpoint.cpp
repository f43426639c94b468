#include "tt/dds/endpoint.hpp"

#include <algorithm>
#include <cstdlib>
#include <string_view>
#include <thread>

#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <spdlog/spdlog.h>

#include "tt/dds/shutdown.hpp"
#include "tt/dds/wait_loop.hpp"
#include "tt/msgs/topics.hpp"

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

// Topics whose every writer has data for a reader as soon as it is matched: the rig's description (transient
// local, written at start), the rig's state (at its rate, and in sim time a 0.05 s heartbeat), Health (1 s).
// A matched reader of one of these that got nothing is starved; on other topics silence can be normal.
bool always_published(std::string_view topic) {
  for (const std::string_view base : {tt::topics::kRigDescription, tt::topics::kRigState, tt::topics::kHealth}) {
    // A shadow twin's topics carry a prefix ("shadow/tt/rig/state").
    if (topic == base || (topic.size() > base.size() && topic.ends_with(base) &&
                          topic[topic.size() - base.size() - 1] == '/')) {
      return true;
    }
  }
  return false;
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
    : entities_{participant.entities()},
      topic_name_{std::move(topic_name)},
      qos_{participant.reader_qos(qos_profile)},
      always_published_{always_published(topic_name_)},
      starved_after_{starved_after()} {
  topic_ = &participant.topic(topic_name_, std::move(type));
  std::lock_guard lock{entities_->mutex};
  reader_ = entities_->subscriber->create_datareader(topic_, qos_);
  if (reader_ == nullptr) {
    throw DdsError("dds: could not create the reader of '" + topic_name_ + "' with QoS profile '" + qos_profile +
                   "' (inconsistent QoS? see the Fast DDS log above)");
  }
  created_at_ = std::chrono::steady_clock::now();
}

ReaderBase::ReaderBase(ReaderBase&& other) noexcept
    : entities_{std::move(other.entities_)},
      topic_name_{std::move(other.topic_name_)},
      topic_{other.topic_},
      qos_{other.qos_},
      reader_{std::exchange(other.reader_, nullptr)},
      loops_{std::move(other.loops_)},
      deadline_missed_{other.deadline_missed_},
      liveliness_{other.liveliness_},
      always_published_{other.always_published_},
      created_at_{other.created_at_},
      starved_after_{other.starved_after_},
      samples_taken_{other.samples_taken_},
      recreations_{other.recreations_} {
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
    if (info.valid_data) {
      ++samples_taken_;
      return true;
    }
  }
  return false;
}

std::chrono::milliseconds ReaderBase::starved_after() {
  constexpr std::chrono::milliseconds kDefault{2000};
  const char* text = std::getenv("TT_DDS_HEAL_AFTER_S");
  if (text == nullptr || *text == '\0') return kDefault;
  char* end = nullptr;
  const double seconds = std::strtod(text, &end);
  if (end == text || *end != '\0' || !(seconds >= 0.0) || seconds > 3600.0) {
    throw DdsError(std::string{"TT_DDS_HEAL_AFTER_S: expected seconds in 0..3600, got '"} + text + "'");
  }
  return std::chrono::milliseconds{static_cast<std::int64_t>(seconds * 1000.0)};
}

bool ReaderBase::heal_if_starved(std::chrono::steady_clock::time_point now) {
  if (reader_ == nullptr || !entities_->secure || starved_after_.count() == 0 || recreations_ >= kMaxRecreations) {
    return false;
  }
  if (now - created_at_ < starved_after_) return false;
  // Only writers announced at least the wait ago: a new one gets the same time to exchange keys.
  const std::size_t discovered = entities_->remote_writers_of(topic_name_, now - starved_after_);
  if (discovered == 0) return false;
  const int matched = matched_writers();
  const bool unmatched = matched < static_cast<int>(discovered);
  const bool silent = always_published_ && samples_taken_ == 0 && reader_->get_unread_count() == 0;
  if (!unmatched && !silent) return false;

  const double waited = std::chrono::duration<double>(now - created_at_).count();
  spdlog::warn("dds: reader of '{}' starved {:.1f} s after creation ({} writer(s) discovered, {} matched, {} samples): "
               "recreating it for a new key exchange (Fast DDS 2.9 secure start-up, deploy/security/README.md; "
               "attempt {} of {})",
               topic_name_, waited, discovered, matched, samples_taken_, recreations_ + 1, kMaxRecreations);
  ++recreations_;
  starved_after_ *= 2;
  created_at_ = now;
  if (!recreate()) {
    spdlog::error("dds: could not recreate the reader of '{}'; keeping the old one", topic_name_);
    return false;
  }
  samples_taken_ = 0;
  return true;
}

bool ReaderBase::recreate() {
  fdds::DataReader* replacement = nullptr;
  {
    std::lock_guard lock{entities_->mutex};
    replacement = entities_->subscriber->create_datareader(topic_, qos_);
  }
  if (replacement == nullptr) return false;
  const fdds::StatusMask enabled = reader_->get_statuscondition().get_enabled_statuses();
  for (WaitLoop* loop : loops_) loop->detach_condition(*this);
  fdds::DataReader* const old = std::exchange(reader_, replacement);
  reader_->get_statuscondition().set_enabled_statuses(enabled);
  for (WaitLoop* loop : loops_) loop->attach_condition(*this);
  std::lock_guard lock{entities_->mutex};
  if (entities_->subscriber->delete_datareader(old) != ReturnCode_t::RETCODE_OK) {
    spdlog::error("dds: could not delete the starved reader of '{}'", topic_name_);
  }
  return true;
}

}  // namespace tt::dds
