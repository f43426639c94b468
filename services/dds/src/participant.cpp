#include "tt/dds/participant.hpp"

#include <cstdlib>
#include <filesystem>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <spdlog/spdlog.h>

namespace tt::dds {
namespace fdds = eprosima::fastdds::dds;

namespace detail {
std::size_t ParticipantEntities::remote_writers_of(std::string_view topic,
                                                   std::chrono::steady_clock::time_point before) const {
  std::lock_guard lock{discovery_mutex};
  std::size_t n = 0;
  for (const auto& [guid, writer] : remote_writers) {
    if (writer.topic == topic && writer.discovered_at <= before) ++n;
  }
  return n;
}

ParticipantEntities::~ParticipantEntities() {
  if (participant == nullptr) return;
  // Contained entities first (writers, readers, topics, publisher, subscriber): Fast DDS refuses to delete a
  // participant that still has any.
  if (participant->delete_contained_entities() != ReturnCode_t::RETCODE_OK) {
    spdlog::error("dds: participant '{}': could not delete its contained entities", name);
  }
  if (fdds::DomainParticipantFactory::get_instance()->delete_participant(participant) != ReturnCode_t::RETCODE_OK) {
    spdlog::error("dds: could not delete participant '{}'", name);
  }
}
}  // namespace detail

namespace {

std::mutex g_profiles_mutex;

// Records the remote writers discovery reports; nothing else. Installed with StatusMask::none(), so every
// entity status still reaches the entities' own status conditions (WaitLoop) and no callback runs user code
// on a Fast DDS thread.
class DiscoveryListener final : public fdds::DomainParticipantListener {
 public:
  explicit DiscoveryListener(detail::ParticipantEntities& entities) : entities_{entities} {}

  void on_publisher_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    using Info = eprosima::fastrtps::rtps::WriterDiscoveryInfo;
    std::lock_guard lock{entities_.discovery_mutex};
    switch (info.status) {
      case Info::DISCOVERED_WRITER:
        entities_.remote_writers.insert_or_assign(
            info.info.guid(),
            detail::ParticipantEntities::RemoteWriter{info.info.topicName().to_string(), std::chrono::steady_clock::now()});
        break;
      case Info::REMOVED_WRITER:
        entities_.remote_writers.erase(info.info.guid());
        break;
      case Info::CHANGED_QOS_WRITER:
        break;
    }
  }

 private:
  detail::ParticipantEntities& entities_;
};

bool has_security(const fdds::DomainParticipantQos& qos) {
  for (const auto& property : qos.properties().properties()) {
    if (property.name() == "dds.sec.auth.plugin" && !property.value().empty()) return true;
  }
  return false;
}

// Fast DDS must see the XML before anything reads a default QoS, or is_default_profile is ignored: load
// first, create afterwards. Returns the file loaded explicitly (empty when only Fast DDS's own defaults).
std::filesystem::path load_profiles(const DdsOptions& options) {
  std::lock_guard lock{g_profiles_mutex};
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // DEFAULT_FASTRTPS_PROFILES.xml in the working directory and FASTRTPS_DEFAULT_PROFILES_FILE.
  if (factory->load_profiles() != ReturnCode_t::RETCODE_OK) {
    throw DdsError("dds: Fast DDS could not load its default XML profiles (FASTRTPS_DEFAULT_PROFILES_FILE or "
                   "./DEFAULT_FASTRTPS_PROFILES.xml)");
  }
  std::filesystem::path file = options.profile_file;
  const char* fastdds_env = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  const bool fastdds_has_profiles = (fastdds_env != nullptr && *fastdds_env != '\0') ||
                                    std::filesystem::exists("DEFAULT_FASTRTPS_PROFILES.xml");
  if (file.empty() && !fastdds_has_profiles) file = default_profile_file();
  if (file.empty()) return file;

  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw DdsError("dds: profile file '" + file.string() + "' does not exist or is not a file");
  }
  if (factory->load_XML_profiles_file(file.string()) != ReturnCode_t::RETCODE_OK) {
    throw DdsError("dds: profile file '" + file.string() + "' is not valid Fast DDS XML (see the log above)");
  }
  return file;
}

std::string describe(const std::filesystem::path& file) {
  if (file.empty()) return "Fast DDS's default profile files";
  std::string text{"'"};  // appended, not "'" + ...: GCC 12 warns falsely (-Wrestrict) on that form
  text += file.string();
  text += "'";
  return text;
}

}  // namespace

Participant::Participant(const DdsOptions& options, std::string name)
    : entities_{std::make_shared<detail::ParticipantEntities>()}, domain_id_{options.domain_id} {
  if (name.empty()) throw DdsError("dds: a participant needs a name");
  if (options.domain_id < 0 || options.domain_id > 232) {
    throw DdsError("dds: domain id " + std::to_string(options.domain_id) + " is outside 0..232");
  }
  entities_->name = std::move(name);
  const std::filesystem::path file = load_profiles(options);

  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(options.profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw DdsError("dds: no participant profile '" + options.profile + "' in " + describe(file));
  }
  qos.name(entities_->name);
  entities_->secure = has_security(qos);
  entities_->listener = std::make_unique<DiscoveryListener>(*entities_);
  entities_->participant = factory->create_participant(static_cast<fdds::DomainId_t>(options.domain_id), qos,
                                                       entities_->listener.get(), fdds::StatusMask::none());
  if (entities_->participant == nullptr) {
    throw DdsError("dds: could not create participant '" + entities_->name + "' in domain " +
                   std::to_string(options.domain_id) + " from profile '" + options.profile +
                   "' (see the Fast DDS log above)");
  }
  entities_->publisher = entities_->participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  if (entities_->publisher == nullptr) throw DdsError("dds: could not create the publisher of " + entities_->name);
  entities_->subscriber = entities_->participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (entities_->subscriber == nullptr) throw DdsError("dds: could not create the subscriber of " + entities_->name);
  spdlog::debug("dds: participant '{}' in domain {} from profile '{}' of {}", entities_->name, domain_id_,
                options.profile, describe(file));
}

fdds::Topic& Participant::topic(const std::string& topic_name, std::unique_ptr<fdds::TopicDataType> type) {
  std::lock_guard lock{entities_->mutex};
  const std::string type_name = type->getName();
  if (auto it = entities_->topics.find(topic_name); it != entities_->topics.end()) {
    if (it->second->get_type_name() != type_name) {
      throw DdsError("dds: topic '" + topic_name + "' is already used with type " + it->second->get_type_name() +
                     ", not " + type_name);
    }
    return *it->second;
  }
  auto& participant = *entities_->participant;
  if (participant.find_type(type_name).empty()) {
    fdds::TypeSupport support{type.release()};
    if (support.register_type(&participant) != ReturnCode_t::RETCODE_OK) {
      throw DdsError("dds: could not register type " + type_name);
    }
  }
  fdds::Topic* topic = participant.create_topic(topic_name, type_name, fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw DdsError("dds: could not create topic '" + topic_name + "' of type " + type_name);
  entities_->topics.emplace(topic_name, topic);
  return *topic;
}

fdds::DataWriterQos Participant::writer_qos(const std::string& profile) const {
  fdds::DataWriterQos qos;
  if (entities_->publisher->get_datawriter_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw DdsError("dds: no data_writer profile '" + profile + "' in the loaded XML profiles");
  }
  return qos;
}

fdds::DataReaderQos Participant::reader_qos(const std::string& profile) const {
  fdds::DataReaderQos qos;
  if (entities_->subscriber->get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw DdsError("dds: no data_reader profile '" + profile + "' in the loaded XML profiles");
  }
  return qos;
}

}  // namespace tt::dds
