#pragma once
// Typed writers and readers over a generated TopicDataType (tt::RigStatePubSubType, ...), with their QoS from
// the XML profile named after the topic (deploy/profiles/*.xml).
//
//   tt::dds::Writer<tt::RigStatePubSubType> state{participant, std::string{tt::topics::kRigState}};
//   tt::RigState s;  s.header().stamp_ns(clock.now_ns());  ...;  state.write(s);
//
//   tt::dds::Reader<tt::ActuatorCommandPubSubType> commands{participant, std::string{tt::topics::kActuatorCommand}};
//   loop.on_data(commands, [&] { commands.take_all([&](const tt::ActuatorCommand& c, const auto&) { ... }); });
//
// A Writer or Reader keeps its participant's entities alive; it may outlive the Participant object.

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/status/DeadlineMissedStatus.hpp>
#include <fastdds/dds/core/status/LivelinessChangedStatus.hpp>
#include <fastdds/dds/core/status/StatusMask.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "tt/dds/participant.hpp"

namespace tt::dds {

class WaitLoop;

/// The untyped part of a writer.
class WriterBase {
 public:
  WriterBase(const WriterBase&) = delete;
  WriterBase& operator=(const WriterBase&) = delete;
  WriterBase(WriterBase&& other) noexcept;
  WriterBase& operator=(WriterBase&&) = delete;
  /// Deletes the DataWriter.
  ~WriterBase();

  [[nodiscard]] const std::string& topic_name() const noexcept { return topic_name_; }
  /// Number of readers currently matched.
  [[nodiscard]] int matched_readers() const;
  /// Waits (steady clock, bounded) until at least `count` readers are matched; false on timeout or shutdown.
  bool wait_for_readers(int count, std::chrono::milliseconds timeout) const;
  /// Waits until every matched reliable reader acknowledged every sample written; false on timeout.
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout);
  /// Total offered deadlines this writer missed.
  [[nodiscard]] std::int32_t offered_deadline_missed_total() const;
  /// Header.seq of the last sample written; 0 before the first.
  [[nodiscard]] std::uint64_t last_seq() const noexcept { return seq_; }
  [[nodiscard]] eprosima::fastdds::dds::DataWriter& native() noexcept { return *writer_; }

 protected:
  WriterBase(Participant& participant, std::string topic_name,
             std::unique_ptr<eprosima::fastdds::dds::TopicDataType> type, const std::string& qos_profile);
  /// Writes a sample whose header is already filled; logs a refused write (rate-limited) and returns false.
  bool write_raw(void* sample);
  std::uint64_t next_seq() noexcept { return ++seq_; }
  [[nodiscard]] const std::string& writer_id() const noexcept { return entities_->name; }

 private:
  std::shared_ptr<detail::ParticipantEntities> entities_;
  std::string topic_name_;
  eprosima::fastdds::dds::DataWriter* writer_{nullptr};
  std::uint64_t seq_{0};
  std::uint64_t failed_writes_{0};
};

/// Writer of one topic. Data is the generated type (PubSubType::type); it must have a `header()` member of
/// type tt::MessageHeader, as every tt type has.
template <class PubSubType> class Writer : public WriterBase {
 public:
  using Data = typename PubSubType::type;

  /// Creates the DataWriter with the QoS of data_writer profile `qos_profile` (default: the topic name; a
  /// prefixed topic such as "shadow/tt/rig/state" passes the unprefixed name). Throws DdsError.
  Writer(Participant& participant, std::string topic_name, std::string qos_profile = {})
      : WriterBase(participant, topic_name, std::make_unique<PubSubType>(),
                   qos_profile.empty() ? topic_name : qos_profile) {}

  /// Sets header.seq (1, 2, ...) and header.writer_id (the participant's name), keeps header.stamp_ns as the
  /// caller set it, and writes. Returns false when DDS refused the sample (it is logged); never throws.
  bool write(Data& sample) {
    sample.header().seq(next_seq());
    sample.header().writer_id(writer_id());
    return write_raw(&sample);
  }
};

/// The untyped part of a reader.
class ReaderBase {
 public:
  ReaderBase(const ReaderBase&) = delete;
  ReaderBase& operator=(const ReaderBase&) = delete;
  ReaderBase(ReaderBase&& other) noexcept;
  ReaderBase& operator=(ReaderBase&&) = delete;
  /// Detaches from every WaitLoop it is attached to, then deletes the DataReader. Not while such a loop runs
  /// on another thread.
  ~ReaderBase();

  [[nodiscard]] const std::string& topic_name() const noexcept { return topic_name_; }
  [[nodiscard]] int matched_writers() const;
  /// Waits (steady clock, bounded) until at least `count` writers are matched; false on timeout.
  bool wait_for_writers(int count, std::chrono::milliseconds timeout) const;
  /// The reader's status condition, for a WaitSet (WaitLoop attaches it for you).
  [[nodiscard]] eprosima::fastdds::dds::StatusCondition& status_condition();

  /// Reads and clears the communication statuses in `changed` (deadline, liveliness) into the values below.
  /// WaitLoop calls it before your status callback; call it yourself when you poll.
  void refresh_statuses(const eprosima::fastdds::dds::StatusMask& changed);
  /// Latest requested-deadline-missed status (total_count: deadlines missed so far).
  [[nodiscard]] const eprosima::fastdds::dds::RequestedDeadlineMissedStatus& deadline_missed() const noexcept {
    return deadline_missed_;
  }
  /// Latest liveliness status (alive_count: writers currently alive).
  [[nodiscard]] const eprosima::fastdds::dds::LivelinessChangedStatus& liveliness() const noexcept {
    return liveliness_;
  }
  /// The DataReader; a starved reader is replaced (heal_if_starved), so do not keep the reference.
  [[nodiscard]] eprosima::fastdds::dds::DataReader& native() noexcept { return *reader_; }

  /// Samples with data taken since this reader (or its last replacement) was created.
  [[nodiscard]] std::uint64_t samples_taken() const noexcept { return samples_taken_; }
  /// Times the DataReader was replaced because it was starved.
  [[nodiscard]] int recreations() const noexcept { return recreations_; }

  /// With the secure profile only (Fast DDS 2.9's endpoint key exchange, deploy/security/README.md): replaces
  /// the DataReader (new GUID, so a new key exchange with every writer) when, `starved_after()` after it was
  /// created and after a remote writer of its topic was discovered, it has matched fewer writers than were
  /// discovered, or, on a topic whose writers always publish (tt/rig/description, tt/rig/state, tt/health),
  /// has received nothing. Logged at warning level; at most kMaxRecreations times, the wait doubling each time.
  /// WaitLoop calls it for the readers attached to it; call it yourself for a reader you poll. True when the
  /// reader was replaced. Never throws (a replacement that cannot be created keeps the old reader).
  bool heal_if_starved(std::chrono::steady_clock::time_point now = std::chrono::steady_clock::now());
  /// The first wait of heal_if_starved: TT_DDS_HEAL_AFTER_S (seconds; 0 turns healing off), default 2 s.
  [[nodiscard]] static std::chrono::milliseconds starved_after();
  static constexpr int kMaxRecreations = 5;

 protected:
  ReaderBase(Participant& participant, std::string topic_name,
             std::unique_ptr<eprosima::fastdds::dds::TopicDataType> type, const std::string& qos_profile);
  /// Takes the next sample carrying data (skipping dispose/unregister notices); false when none is left.
  bool take_raw(void* sample, eprosima::fastdds::dds::SampleInfo& info);

 private:
  /// Creates a new DataReader with the same topic and QoS, moves the wait loops' attachments to it, deletes the
  /// old one. False (old reader kept) when Fast DDS refuses the new one.
  bool recreate();

  std::shared_ptr<detail::ParticipantEntities> entities_;
  std::string topic_name_;
  eprosima::fastdds::dds::Topic* topic_{nullptr};
  eprosima::fastdds::dds::DataReaderQos qos_{};
  eprosima::fastdds::dds::DataReader* reader_{nullptr};
  std::vector<WaitLoop*> loops_;  // loops this reader is attached to; they are told when it goes away
  friend class WaitLoop;
  eprosima::fastdds::dds::RequestedDeadlineMissedStatus deadline_missed_{};
  eprosima::fastdds::dds::LivelinessChangedStatus liveliness_{};
  bool always_published_{false};  // a topic whose writers always have data for a matched reader
  std::chrono::steady_clock::time_point created_at_{};
  std::chrono::milliseconds starved_after_{};
  std::uint64_t samples_taken_{0};
  int recreations_{0};
};

/// Reader of one topic.
template <class PubSubType> class Reader : public ReaderBase {
 public:
  using Data = typename PubSubType::type;

  /// Creates the DataReader with the QoS of data_reader profile `qos_profile` (default: the topic name).
  /// Throws DdsError.
  Reader(Participant& participant, std::string topic_name, std::string qos_profile = {})
      : ReaderBase(participant, topic_name, std::make_unique<PubSubType>(),
                   qos_profile.empty() ? topic_name : qos_profile) {}

  /// Takes the next sample; false when there is none. `info`, when given, receives its SampleInfo
  /// (source_timestamp, publication_handle, ...).
  bool take(Data& out, eprosima::fastdds::dds::SampleInfo* info = nullptr) {
    eprosima::fastdds::dds::SampleInfo local;
    return take_raw(&out, info != nullptr ? *info : local);
  }

  /// Takes every available sample, calling fn(const Data&, const SampleInfo&) for each in arrival order.
  /// Returns how many were taken.
  template <class F> std::size_t take_all(F&& fn) {
    std::size_t n = 0;
    Data sample;
    eprosima::fastdds::dds::SampleInfo info;
    while (take_raw(&sample, info)) {
      ++n;
      fn(std::as_const(sample), std::as_const(info));
    }
    return n;
  }
};

}  // namespace tt::dds
