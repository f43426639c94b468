#include "tt/record/raw.hpp"

#include <cstring>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>

#include "tt/dds/error.hpp"

namespace tt::record {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;

RawPubSubType::RawPubSubType(std::unique_ptr<fdds::TopicDataType> typed) : typed_{std::move(typed)} {
  setName(typed_->getName());
  m_typeSize = typed_->m_typeSize;
  m_isGetKeyDefined = typed_->m_isGetKeyDefined;
  auto_fill_type_object(false);  // plain types on the wire, as the generated ones (built without -typeobject)
  auto_fill_type_information(false);
  typed_sample_ = typed_->createData();
}

RawPubSubType::~RawPubSubType() { typed_->deleteData(typed_sample_); }

bool RawPubSubType::serialize(void* data, SerializedPayload_t* payload) {
  const auto& cdr = static_cast<const RawSample*>(data)->cdr;
  if (cdr.size() < 4 || cdr.size() > payload->max_size) return false;
  std::memcpy(payload->data, cdr.data(), cdr.size());
  payload->length = static_cast<std::uint32_t>(cdr.size());
  payload->encapsulation = cdr[1] == 0x01 ? CDR_LE : CDR_BE;
  return true;
}

bool RawPubSubType::deserialize(SerializedPayload_t* payload, void* data) {
  auto& cdr = static_cast<RawSample*>(data)->cdr;
  cdr.assign(payload->data, payload->data + payload->length);
  return true;
}

std::function<std::uint32_t()> RawPubSubType::getSerializedSizeProvider(void* data) {
  return [data] { return static_cast<std::uint32_t>(static_cast<const RawSample*>(data)->cdr.size()); };
}

void* RawPubSubType::createData() { return new RawSample(); }

void RawPubSubType::deleteData(void* data) { delete static_cast<RawSample*>(data); }

bool RawPubSubType::getKey(void* data, InstanceHandle_t* handle, bool force_md5) {
  if (!m_isGetKeyDefined) return false;
  const auto& cdr = static_cast<const RawSample*>(data)->cdr;
  SerializedPayload_t payload{static_cast<std::uint32_t>(cdr.size())};
  std::memcpy(payload.data, cdr.data(), cdr.size());
  payload.length = static_cast<std::uint32_t>(cdr.size());
  // Decoding with the generated type is the only way to find the key members; keyed topics are rare and slow.
  if (!typed_->deserialize(&payload, typed_sample_)) return false;
  return typed_->getKey(typed_sample_, handle, force_md5);
}

RawWriter::RawWriter(tt::dds::Participant& participant, const TopicType& type, std::string topic_name,
                     std::string qos_profile)
    : WriterBase(participant, topic_name.empty() ? std::string{type.topic} : topic_name,
                 std::make_unique<RawPubSubType>(type.make_type()),
                 qos_profile.empty() ? std::string{type.topic} : qos_profile) {
  fdds::TypeSupport registered = participant.native().find_type(std::string{type.type_name});
  if (dynamic_cast<RawPubSubType*>(registered.get()) == nullptr) {
    throw tt::dds::DdsError("record: type " + std::string{type.type_name} +
                            " is registered in this participant as a typed type; a raw writer needs its own participant");
  }
}

bool RawWriter::write(mcap::ByteView cdr) {
  RawSample sample{{cdr.begin(), cdr.end()}};
  return write_raw(&sample);
}

RawReader::RawReader(tt::dds::Participant& participant, const TopicType& type, std::string topic_name,
                     std::string qos_profile)
    : ReaderBase(participant, topic_name.empty() ? std::string{type.topic} : topic_name,
                 std::make_unique<RawPubSubType>(type.make_type()),
                 qos_profile.empty() ? std::string{type.topic} : qos_profile) {
  fdds::TypeSupport registered = participant.native().find_type(std::string{type.type_name});
  if (dynamic_cast<RawPubSubType*>(registered.get()) == nullptr) {
    throw tt::dds::DdsError("record: type " + std::string{type.type_name} +
                            " is registered in this participant as a typed type; a raw reader needs its own participant");
  }
}

}  // namespace tt::record
