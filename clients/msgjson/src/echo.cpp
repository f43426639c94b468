#include "tt/msgjson/echo.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "tt/dds/shutdown.hpp"
#include "tt/dds/wait_loop.hpp"
#include "tt/msgjson/msgjson.hpp"
#include "tt/msgs/ActuatorCommandPubSubTypes.h"
#include "tt/msgs/GoalPubSubTypes.h"
#include "tt/msgs/GoalStatusPubSubTypes.h"
#include "tt/msgs/AlarmPubSubTypes.h"
#include "tt/msgs/HealthPubSubTypes.h"
#include "tt/msgs/IkStatusPubSubTypes.h"
#include "tt/msgs/RigControlPubSubTypes.h"
#include "tt/msgs/RigDescriptionPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/SetpointPubSubTypes.h"
#include "tt/msgs/TwinTruthPubSubTypes.h"
#include "tt/msgs/topics.hpp"

namespace tt::msgjson {
namespace {

template <class PubSubType> class TypedEcho final : public TopicEcho {
 public:
  TypedEcho(tt::dds::Participant& participant, const std::string& topic_name, const std::string& qos_profile)
      : reader_{participant, topic_name, qos_profile} {}

  tt::dds::ReaderBase& reader() noexcept override { return reader_; }

  std::size_t take_all(const std::function<void(const nlohmann::json&)>& sink) override {
    return reader_.take_all(
        [&](const typename PubSubType::type& sample, const eprosima::fastdds::dds::SampleInfo&) { sink(to_json(sample)); });
  }

 private:
  tt::dds::Reader<PubSubType> reader_;
};

template <class PubSubType>
std::unique_ptr<TopicEcho> make(tt::dds::Participant& participant, const std::string& topic_name,
                                const std::string& qos_profile) {
  return std::make_unique<TypedEcho<PubSubType>>(participant, topic_name, qos_profile);
}

EchoResult run_echo(TopicEchoFactory factory, std::string_view topic, tt::dds::Participant& participant,
                    const EchoOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::string topic_name = tt::topics::with_prefix(options.prefix, topic);
  const std::unique_ptr<TopicEcho> echo = factory(participant, topic_name, std::string{topic});
  EchoResult result;
  if (options.writer_timeout > std::chrono::milliseconds::zero()) {
    auto wait = options.writer_timeout;
    if (options.duration > std::chrono::nanoseconds::zero()) {
      wait = std::min(wait, std::chrono::duration_cast<std::chrono::milliseconds>(options.duration));
    }
    if (!echo->reader().wait_for_writers(1, wait)) return result;
  }
  result.writer_found = true;
  tt::dds::WaitLoop loop;
  std::size_t& printed = result.printed;
  const auto done = [&] { return options.count != 0 && printed >= options.count; };
  loop.on_data(echo->reader(), [&] {
    echo->take_all([&](const nlohmann::json& line) {
      // Samples already taken beyond --count are dropped: the caller asked for exactly that many lines.
      if (done()) return;
      const std::string text = line.dump();
      std::fprintf(options.out, "%s\n", text.c_str());
      std::fflush(options.out);
      ++printed;
    });
  });
  const auto limit = options.duration > std::chrono::nanoseconds::zero()
                         ? options.duration - (std::chrono::steady_clock::now() - start)
                         : std::chrono::nanoseconds::max() / 2;
  loop.run_until(done, limit);
  return result;
}

template <class PubSubType> nlohmann::json decode(std::span<const std::uint8_t> cdr) {
  eprosima::fastrtps::rtps::SerializedPayload_t payload{static_cast<std::uint32_t>(cdr.size())};
  if (!cdr.empty()) std::memcpy(payload.data, cdr.data(), cdr.size());
  payload.length = static_cast<std::uint32_t>(cdr.size());
  PubSubType type;
  typename PubSubType::type sample;
  // The generated deserialize returns false on short data, and Fast CDR throws on some other malformed data
  // (its exceptions derive from std::exception): to a caller both are bytes that do not decode.
  bool ok = false;
  try {
    ok = type.deserialize(&payload, &sample);
  } catch (const std::exception&) {
  }
  if (!ok) throw std::invalid_argument(std::string{"CDR does not decode as "} + type.getName());
  return to_json(sample);
}

struct Entry {
  std::string_view topic;
  TopicEchoFactory factory;
  CdrToJson decode;
};

template <class PubSubType> constexpr Entry make_entry(std::string_view topic) {
  return {topic, &make<PubSubType>, &decode<PubSubType>};
}

constexpr Entry kEntries[] = {
    make_entry<tt::RigDescriptionPubSubType>(tt::topics::kRigDescription),
    make_entry<tt::GoalPubSubType>(tt::topics::kGoal),
    make_entry<tt::GoalStatusPubSubType>(tt::topics::kGoalStatus),
    make_entry<tt::SetpointPubSubType>(tt::topics::kSetpoint),
    make_entry<tt::ActuatorCommandPubSubType>(tt::topics::kActuatorCommand),
    make_entry<tt::IkStatusPubSubType>(tt::topics::kIkStatus),
    make_entry<tt::RigStatePubSubType>(tt::topics::kRigState),
    make_entry<tt::RigControlPubSubType>(tt::topics::kRigControl),
    make_entry<tt::TwinTruthPubSubType>(tt::topics::kTwinTruth),
    make_entry<tt::HealthPubSubType>(tt::topics::kHealth),
    make_entry<tt::AlarmPubSubType>(tt::topics::kAlarm),
};
static_assert(std::size(kEntries) == std::size(tt::topics::kAll), "one echo entry per topic of tt::topics::kAll");

// A plain function pointer per topic (EchoFunction), so the registry is a constant table.
template <std::size_t I> EchoResult echo_entry(tt::dds::Participant& participant, const EchoOptions& options) {
  return run_echo(kEntries[I].factory, kEntries[I].topic, participant, options);
}
template <std::size_t... I> constexpr std::array<EchoFunction, sizeof...(I)> echo_functions(std::index_sequence<I...>) {
  return {&echo_entry<I>...};
}
constexpr auto kEchoFunctions = echo_functions(std::make_index_sequence<std::size(kEntries)>{});

}  // namespace

TopicEchoFactory topic_echo_factory(std::string_view topic) noexcept {
  for (const Entry& entry : kEntries) {
    if (entry.topic == topic) return entry.factory;
  }
  return nullptr;
}

CdrToJson cdr_to_json(std::string_view topic) noexcept {
  for (const Entry& entry : kEntries) {
    if (entry.topic == topic) return entry.decode;
  }
  return nullptr;
}

EchoFunction echo_topic(std::string_view topic) noexcept {
  for (std::size_t i = 0; i < std::size(kEntries); ++i) {
    if (kEntries[i].topic == topic) return kEchoFunctions[i];
  }
  return nullptr;
}

}  // namespace tt::msgjson
