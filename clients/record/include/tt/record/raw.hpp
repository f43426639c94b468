#pragma once
// DDS readers and writers of serialized samples: the CDR bytes as they travel, encapsulation header included.
//
// Why raw instead of the typed reader plus re-serialisation: the bytes in the recording are then exactly the
// bytes on the wire (nothing of ours can drop or re-encode a field), replay publishes them back without decoding
// (a recording of another build's sample replays unchanged), and the recorder does no per-field work. The type
// is still the generated one: RawPubSubType carries its name and maximum size, and computes instance keys (keyed
// topics such as tt/plan/goal_status) by decoding with it, so DDS matching and instances behave as for the typed
// endpoints. No DynamicTypes or type objects are involved (DESIGN.md §9: plain types on the wire).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include "tt/dds/endpoint.hpp"
#include "tt/mcap/mcap.hpp"
#include "tt/record/topics.hpp"

namespace tt::record {

/// A sample as serialized CDR: 4-byte encapsulation header, then the data.
struct RawSample {
  std::vector<std::uint8_t> cdr;
};

/// TopicDataType over RawSample with the name, size bound and key of a generated type.
class RawPubSubType : public eprosima::fastdds::dds::TopicDataType {
 public:
  explicit RawPubSubType(std::unique_ptr<eprosima::fastdds::dds::TopicDataType> typed);
  ~RawPubSubType() override;
  RawPubSubType(const RawPubSubType&) = delete;
  RawPubSubType& operator=(const RawPubSubType&) = delete;

  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override;
  void* createData() override;
  void deleteData(void* data) override;
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle, bool force_md5) override;

 private:
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> typed_;
  void* typed_sample_{nullptr};  // scratch sample for getKey
};

/// A writer of serialized samples on a tt topic (QoS from the profile named after `qos_profile`, default the
/// topic). The sample is published as given: its header (stamp, seq, writer id) is the recorded one.
class RawWriter : public tt::dds::WriterBase {
 public:
  RawWriter(tt::dds::Participant& participant, const TopicType& type, std::string topic_name = {},
            std::string qos_profile = {});
  /// Publishes `cdr` (encapsulation header included); false when DDS refused it (logged), never throws.
  bool write(mcap::ByteView cdr);
};

/// A reader of serialized samples. Do not create a typed Reader of the same type in the same participant: the
/// type registered first wins, and this class checks it is its own (DdsError otherwise).
class RawReader : public tt::dds::ReaderBase {
 public:
  RawReader(tt::dds::Participant& participant, const TopicType& type, std::string topic_name = {},
            std::string qos_profile = {});
  /// Takes the next sample with data; false when none is left.
  bool take(RawSample& out, eprosima::fastdds::dds::SampleInfo& info) { return take_raw(&out, info); }
};

}  // namespace tt::record
