// tt_security_probe: the test-only participant of tests/security.
//
//   tt_security_probe write --seconds S --seq-base B --writer-id ID [--rate HZ] [--length M,M,M] [DDS options]
//       Tries for S seconds to get ActuatorCommand samples onto tt/ik/command: header.seq = B, B+1, ...,
//       header.writer_id = ID, the given lengths at rate zero (harmless if the rig applies them). It takes the
//       per-topic QoS of the profile file when it has one and Fast DDS's defaults otherwise, and when access
//       control refuses the DataWriter it keeps retrying the creation, so a refusal is not a crash.
//   tt_security_probe watch --seconds S --seq-base B --seq-span N [DDS options]
//       Reads tt/rig/state for S seconds and counts the distinct RigState.last_command_seq values in
//       [B, B+N): the rig's own report of which commands it applied.
//   tt_security_probe heal --writer-profile NAME [--silent S] [DDS options]
//       tt::dds's starved-reader healing (ReaderBase::heal_if_starved): in one process, a tt/rig/state writer
//       (participant profile NAME of the same file) that stays silent for S seconds, then writes at 100 Hz for
//       2 s, and a reader (the DDS options' profile) attached to a WaitLoop; then a second reader made while
//       the writer writes. Reports the first reader's recreations, when the first one happened, the samples
//       each reader took, and whether the second one was recreated.
//
// Both print one JSON object on stdout (the test reads it) and log to stderr. Exit 0 when the probe ran to the
// end (whether or not a participant or writer could be created: that is a result, reported in the JSON),
// 2 on bad arguments.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "tt/cli/args.hpp"
#include "tt/dds/clock.hpp"
#include "tt/dds/endpoint.hpp"
#include "tt/dds/error.hpp"
#include "tt/dds/logging.hpp"
#include "tt/dds/options.hpp"
#include "tt/dds/participant.hpp"
#include "tt/dds/shutdown.hpp"
#include "tt/dds/wait_loop.hpp"
#include "tt/msgs/ActuatorCommandPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/topics.hpp"

namespace {

namespace fdds = eprosima::fastdds::dds;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr const char* kUsage = R"(tt_security_probe write --seconds S --seq-base B --writer-id ID [--rate HZ] [--length M,M,M]
tt_security_probe watch --seconds S --seq-base B --seq-span N
tt_security_probe heal --writer-profile NAME [--silent S]
  plus the DDS options --profile-file FILE --profile NAME --domain ID
)";

std::vector<double> parse_lengths(const std::string& text) {
  std::vector<double> l;
  std::stringstream in{text};
  std::string item;
  while (std::getline(in, item, ',')) {
    std::size_t used = 0;
    const double x = std::stod(item, &used);
    if (used != item.size() || !(x > 0)) throw std::invalid_argument("--length: '" + item + "' is not a length > 0");
    l.push_back(x);
  }
  if (l.size() != 3) throw std::invalid_argument("--length needs three comma-separated lengths [m]");
  return l;
}

std::uint64_t parse_count(tt::cli::Args& args, const std::string& name) {
  const double x = args.number(name, -1);
  if (x < 0 || x != static_cast<double>(static_cast<std::uint64_t>(x)))
    throw std::invalid_argument(name + ": a whole number >= 0 is required");
  return static_cast<std::uint64_t>(x);
}

// Writes commands for `seconds`; the writer is created (or its creation retried) inside the loop.
json run_write(const tt::dds::DdsOptions& dds, tt::cli::Args& args) {
  const double seconds = args.positive("--seconds", 4.0);
  const double rate = args.positive("--rate", 200.0);
  const std::uint64_t seq_base = parse_count(args, "--seq-base");
  const std::string writer_id = args.string("--writer-id", "tt-security-probe");
  const std::vector<double> length = parse_lengths(args.string("--length", "0.5,0.5,0.5"));
  args.finish();

  json result{{"mode", "write"}, {"profile", dds.profile}, {"participant", false}, {"writer", false},
              {"written", 0}, {"refused_writes", 0}, {"max_matched_readers", 0}};
  std::optional<tt::dds::Participant> participant;
  try {
    participant.emplace(dds, writer_id);
  } catch (const tt::dds::DdsError& e) {
    spdlog::warn("probe: no participant: {}", e.what());
    result["error"] = e.what();
    return result;
  }
  result["participant"] = true;
  fdds::Topic* topic = nullptr;
  try {  // access control may refuse the topic itself (a participant with no grant on it at all)
    topic = &participant->topic(std::string{tt::topics::kActuatorCommand}, std::make_unique<tt::ActuatorCommandPubSubType>());
  } catch (const tt::dds::DdsError& e) {
    spdlog::warn("probe: no topic: {}", e.what());
    result["error"] = e.what();
    return result;
  }
  fdds::Publisher* publisher = participant->entities()->publisher;
  fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
  try {
    qos = participant->writer_qos(std::string{tt::topics::kActuatorCommand});
  } catch (const tt::dds::DdsError&) {
    spdlog::info("probe: no tt/ik/command profile in the profile file: Fast DDS's default QoS");
  }
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;

  fdds::DataWriter* writer = nullptr;
  int creation_attempts = 0;
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate));
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  auto next = Clock::now();
  std::uint64_t written = 0, refused = 0;
  int max_matched = 0;
  tt::ActuatorCommand c;
  c.header().writer_id(writer_id);
  while (Clock::now() < end && !tt::dds::ShutdownSignal::instance().requested()) {
    if (writer == nullptr) {
      ++creation_attempts;
      writer = publisher->create_datawriter(topic, qos);
      if (writer == nullptr) {
        if (creation_attempts == 1) spdlog::warn("probe: DataWriter on tt/ik/command refused (access control?); retrying");
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        continue;
      }
      result["writer"] = true;
    }
    fdds::PublicationMatchedStatus matched;
    if (writer->get_publication_matched_status(matched) == ReturnCode_t::RETCODE_OK)
      max_matched = std::max(max_matched, matched.current_count);
    c.header().seq(seq_base + written);
    c.header().stamp_ns(tt::dds::wall_now_ns());
    for (std::size_t i = 0; i < 3; ++i) {
      c.length_commanded()[i] = length[i];
      c.length_rate_commanded()[i] = 0.0;
      c.force_feedforward()[i] = 0.0;
    }
    c.setpoint_seq(seq_base + written);
    if (writer->write(&c)) ++written;
    else ++refused;
    next += period;
    std::this_thread::sleep_until(next);
  }
  if (writer != nullptr) {
    // Let reliable repair deliver the last samples before the writer goes.
    (void)writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t{1, 0});
    publisher->delete_datawriter(writer);
  }
  result["written"] = written;
  result["refused_writes"] = refused;
  result["writer_creation_attempts"] = creation_attempts;
  result["max_matched_readers"] = max_matched;
  return result;
}

json run_watch(const tt::dds::DdsOptions& dds, tt::cli::Args& args) {
  const double seconds = args.positive("--seconds", 4.0);
  const std::uint64_t seq_base = parse_count(args, "--seq-base");
  const std::uint64_t seq_span = parse_count(args, "--seq-span");
  args.finish();

  tt::dds::Participant participant{dds, "tt-security-watch"};  // a failure here is a broken test: throw
  tt::dds::Reader<tt::RigStatePubSubType> states{participant, std::string{tt::topics::kRigState}};
  std::set<std::uint64_t> applied;
  std::uint64_t state_count = 0, last_seq = 0;
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  while (Clock::now() < end && !tt::dds::ShutdownSignal::instance().requested()) {
    states.take_all([&](const tt::RigState& s, const fdds::SampleInfo&) {
      ++state_count;
      last_seq = s.last_command_seq();
      if (last_seq >= seq_base && last_seq < seq_base + seq_span) applied.insert(last_seq);
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return json{{"mode", "watch"},
              {"profile", dds.profile},
              {"states", state_count},
              {"applied_in_range", applied.size()},
              {"last_command_seq", last_seq},
              {"first_applied", applied.empty() ? 0 : *applied.begin()},
              {"last_applied", applied.empty() ? 0 : *applied.rbegin()}};
}

json run_heal(const tt::dds::DdsOptions& dds, tt::cli::Args& args) {
  tt::dds::DdsOptions writer_dds = dds;
  writer_dds.profile = args.string("--writer-profile", "");
  const double silent_s = args.positive("--silent", 5.0);
  args.finish();
  if (writer_dds.profile.empty()) throw std::invalid_argument("heal: --writer-profile is required");

  const std::string topic{tt::topics::kRigState};
  tt::dds::Participant writer_participant{writer_dds, "tt-heal-writer"};
  tt::dds::Participant reader_participant{dds, "tt-heal-reader"};
  tt::dds::Writer<tt::RigStatePubSubType> writer{writer_participant, topic};
  tt::dds::Reader<tt::RigStatePubSubType> reader{reader_participant, topic};
  std::optional<tt::dds::Reader<tt::RigStatePubSubType>> control;
  tt::dds::WaitLoop loop;
  std::uint64_t taken = 0, control_taken = 0;
  loop.on_data(reader, [&] { taken += reader.take_all([](const tt::RigState&, const fdds::SampleInfo&) {}); });

  const auto start = Clock::now();
  bool writing = false;
  double first_recreation_s = -1;
  loop.every(std::chrono::milliseconds(10), [&] {
    if (first_recreation_s < 0 && reader.recreations() > 0)
      first_recreation_s = std::chrono::duration<double>(Clock::now() - start).count();
    if (!writing) return;
    tt::RigState s;
    s.header().stamp_ns(tt::dds::wall_now_ns());
    writer.write(s);
  });
  const auto seconds = [](double s) { return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s)); };
  loop.run_until({}, seconds(silent_s));
  const int recreations_silent = reader.recreations();
  const int matched_silent = reader.matched_writers();
  writing = true;
  loop.run_until({}, seconds(2.0));
  const std::uint64_t taken_writing = taken;
  control.emplace(reader_participant, topic);
  loop.on_data(*control, [&] { control_taken += control->take_all([](const tt::RigState&, const fdds::SampleInfo&) {}); });
  loop.run_until({}, seconds(3.0));
  return json{{"mode", "heal"},
              {"profile", dds.profile},
              {"silent_s", silent_s},
              {"matched_while_silent", matched_silent},
              {"recreations_while_silent", recreations_silent},
              {"first_recreation_s", first_recreation_s},
              {"taken_while_writing", taken_writing},
              {"recreations", reader.recreations()},
              {"control_taken", control_taken},
              {"control_recreations", control->recreations()},
              {"written", writer.last_seq()}};
}

}  // namespace

int main(int argc, char** argv) {
  auto log = tt::make_process_logger("tt-security-probe");
  spdlog::set_default_logger(log);
  tt::dds::ShutdownSignal::instance();
  std::vector<std::string> raw(argv + 1, argv + argc);
  try {
    if (raw.empty() || raw.front() == "--help" || raw.front() == "-h") {
      std::fputs(kUsage, raw.empty() ? stderr : stdout);
      return raw.empty() ? 2 : 0;
    }
    const std::string mode = raw.front();
    raw.erase(raw.begin());
    const tt::dds::DdsOptions dds = tt::dds::parse_dds_options(raw);
    tt::cli::Args args{raw};
    json result;
    if (mode == "write") result = run_write(dds, args);
    else if (mode == "watch") result = run_watch(dds, args);
    else if (mode == "heal") result = run_heal(dds, args);
    else throw std::invalid_argument("unknown mode '" + mode + "' (write, watch or heal)");
    std::printf("%s\n", result.dump().c_str());
    std::fflush(stdout);
    return 0;
  } catch (const std::invalid_argument& e) {
    spdlog::error("{}", e.what());
    std::fputs(kUsage, stderr);
    return 2;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 1;
  }
}
