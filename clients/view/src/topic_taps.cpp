#include "topic_taps.hpp"

#include <chrono>
#include <stdexcept>

#include "tt/dds/clock.hpp"
#include "tt/msgs/topics.hpp"
#include "tt/record/schemas.hpp"

namespace tt::view {

std::vector<TappedTopic> tapped_topics(const std::string& prefix) {
  std::vector<TappedTopic> out;
  for (const tt::record::TopicType& type : tt::record::topic_types()) out.push_back({&type, std::string{type.topic}});
  if (!prefix.empty()) {
    for (const tt::record::TopicType& type : tt::record::topic_types()) {
      out.push_back({&type, tt::topics::with_prefix(prefix, type.topic)});
    }
  }
  return out;
}

std::vector<Source> sources_of(tt::dds::Participant& participant, const std::vector<TappedTopic>& topics) {
  std::vector<Source> out;
  for (const TappedTopic& t : topics) {
    const bool latched = tt::record::is_transient_local(tt::record::qos_metadata(participant, std::string{t.type->topic}));
    out.push_back({t.name, std::string{t.type->type_name}, tt::record::self_contained_idl(t.type->idl_file), latched});
  }
  return out;
}

TopicTaps::TopicTaps(tt::dds::Node& node, const tt::dds::DdsOptions& dds, const std::vector<TappedTopic>& topics,
                     Gateway& gateway)
    : participant_{dds, "tt-view (readers)"}, gateway_{gateway}, log_{node.log()} {
  for (const TappedTopic& t : topics) {
    const tt::msgjson::CdrToJson to_json = tt::msgjson::cdr_to_json(t.type->topic);
    if (to_json == nullptr) throw std::logic_error("tt::msgjson has no decoder of " + std::string{t.type->topic});
    taps_.push_back({std::make_unique<tt::record::RawReader>(participant_, *t.type, t.name,
                                                              std::string{t.type->topic}),
                     to_json});
  }
  for (std::size_t i = 0; i < taps_.size(); ++i) node.loop().on_data(*taps_[i].reader, [this, i] { drain(i); });
}

void TopicTaps::drain(std::size_t source) {
  Tap& tap = taps_[source];
  tt::record::RawSample sample;
  eprosima::fastdds::dds::SampleInfo info;
  while (tap.reader->take(sample, info)) {
    const auto& t = info.reception_timestamp;
    const std::uint64_t received = t.seconds() > 0 ? static_cast<std::uint64_t>(t.to_ns())
                                                   : static_cast<std::uint64_t>(tt::dds::wall_now_ns());
    gateway_.publish(source, received, sample.cdr, [&] {
      try {
        // A string member that is not UTF-8 (another writer's bytes) is replaced, not a reason to throw.
        return tap.to_json(sample.cdr).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
      } catch (const std::invalid_argument& e) {
        // Bytes that do not decode as the type (another build's IDL, say): the cdr channel still carries
        // them; the json one says why not.
        if (!tap.decode_failure_logged) log_.warn("{}: {} (logged once)", tap.reader->topic_name(), e.what());
        tap.decode_failure_logged = true;
        return nlohmann::json{{"error", e.what()}}.dump();
      }
    });
  }
}

}  // namespace tt::view
