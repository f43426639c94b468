#pragma once
// A DomainParticipant created from a named XML profile, with the one Publisher and Subscriber that every
// writer and reader of the process uses, and the topics they share.

#include <chrono>
#include <cstddef>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include "tt/dds/error.hpp"
#include "tt/dds/options.hpp"

namespace tt::dds {

namespace detail {
/// The entities, shared by the Participant and every Writer and Reader made from it, so that whichever goes
/// last deletes them (delete_contained_entities, then the participant), whatever order the owners die in.
struct ParticipantEntities {
  ParticipantEntities() = default;
  ParticipantEntities(const ParticipantEntities&) = delete;
  ParticipantEntities& operator=(const ParticipantEntities&) = delete;
  ~ParticipantEntities();

  std::string name;
  eprosima::fastdds::dds::DomainParticipant* participant{nullptr};
  eprosima::fastdds::dds::Publisher* publisher{nullptr};
  eprosima::fastdds::dds::Subscriber* subscriber{nullptr};
  std::mutex mutex;  // guards topics and the entity factories
  std::map<std::string, eprosima::fastdds::dds::Topic*, std::less<>> topics;

  /// True when the participant runs the DDS Security plugins (the secure profile).
  bool secure{false};
  /// Remote writers as discovery (SEDP) announced them, with the time they were announced: with the secure
  /// profile that is after authentication, so a reader that has not matched such a writer some time later, or
  /// has matched it and got nothing, is missing its keys (deploy/security/README.md; ReaderBase::heal_if_starved).
  struct RemoteWriter {
    std::string topic;
    std::chrono::steady_clock::time_point discovered_at;
  };
  mutable std::mutex discovery_mutex;  // guards remote_writers (written on a Fast DDS discovery thread)
  std::map<eprosima::fastrtps::rtps::GUID_t, RemoteWriter> remote_writers;
  /// Remote writers of `topic` announced no later than `before`.
  [[nodiscard]] std::size_t remote_writers_of(std::string_view topic,
                                              std::chrono::steady_clock::time_point before) const;
  /// Set before the participant is created, destroyed after it (members outlive the destructor's body).
  std::unique_ptr<eprosima::fastdds::dds::DomainParticipantListener> listener;
};
}  // namespace detail

class Participant {
 public:
  /// Loads the XML profiles (Fast DDS's own defaults first, then options.profile_file, or the `local` profile
  /// of this checkout when nothing else is configured), then creates, in this order and each checked: the
  /// participant from profile options.profile in domain options.domain_id, named `name` (discovery shows it;
  /// writers put it in MessageHeader.writer_id), its Publisher and its Subscriber.
  /// Throws DdsError naming the file, profile or entity that failed.
  Participant(const DdsOptions& options, std::string name);

  [[nodiscard]] const std::string& name() const noexcept { return entities_->name; }
  [[nodiscard]] int domain_id() const noexcept { return domain_id_; }
  [[nodiscard]] eprosima::fastdds::dds::DomainParticipant& native() noexcept { return *entities_->participant; }

  /// The topic `topic_name` of the type `type` (registered on first use); one Topic per name per process.
  /// Throws DdsError if the name is already used with another type.
  eprosima::fastdds::dds::Topic& topic(const std::string& topic_name,
                                      std::unique_ptr<eprosima::fastdds::dds::TopicDataType> type);

  /// QoS of the data_writer / data_reader profile `profile` in the loaded XML; DdsError when there is none.
  [[nodiscard]] eprosima::fastdds::dds::DataWriterQos writer_qos(const std::string& profile) const;
  [[nodiscard]] eprosima::fastdds::dds::DataReaderQos reader_qos(const std::string& profile) const;

  [[nodiscard]] const std::shared_ptr<detail::ParticipantEntities>& entities() const noexcept { return entities_; }

 private:
  std::shared_ptr<detail::ParticipantEntities> entities_;
  int domain_id_{0};
};

}  // namespace tt::dds
