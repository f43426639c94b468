// tt-replay: publishes an MCAP recording of tt/ topics back onto DDS (DESIGN.md §6).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <thread>

#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/rtps/common/InstanceHandle.h>
#include <spdlog/spdlog.h>

#include "tt/replay/plan.hpp"
#include "tt/cli/args.hpp"
#include "tt/dds/node.hpp"
#include "tt/dds/participant.hpp"
#include "tt/dds/shutdown.hpp"
#include "tt/mcap/mcap.hpp"
#include "tt/record/raw.hpp"
#include "tt/record/schemas.hpp"
#include "tt/record/topics.hpp"

namespace {

constexpr const char* kUsage = R"(usage: tt-replay FILE [--rate R] [--start S] [--duration S] [--loop] [--topics a,b]
                 [--sim-time] [--lockstep TOPIC[,TOPIC]] [--window N] [--wait-readers S] [--ack-timeout S]
                 [DDS options]

Publishes the tt/ messages of an MCAP recording (tt-record's) as recorded, bytes unchanged (header stamps,
sequence numbers and writer ids are the recorded ones).
  --rate R          speed factor of the original timing (log times); default 1
  --start S         skip the first S seconds of the recording; the latest transient-local samples before it
                    (RigDescription, each goal's GoalStatus) are published first, as a late joiner gets them
  --duration S      replay S seconds from the start offset
  --loop            start over at the end until SIGINT/SIGTERM
  --topics a,b      only these topics
  --sim-time        order by header stamp and publish as fast as the readers take it: after each sample, wait
                    until every matched reliable reader acknowledged it (at most --ack-timeout S, default 5)
                    (acknowledgments come with the writer's heartbeat: about 10 samples a second with the
                    local profile's 100 ms heartbeat period)
  --lockstep TOPIC  with --sim-time: pace on the process under test's answer instead, as the loop does: a
                    sample (other than a transient-local one) stamped t counts as answered once one of the
                    TOPICs (comma-separated) brings a sample stamped >= t; no acknowledgment is awaited (the
                    answer is the proof of delivery). Unanswered samples wait at most --ack-timeout S each.
                    Into tt-twin: --topics tt/ik/command --lockstep tt/rig/state; into tt-ik:
                    --topics tt/rig/description,tt/plan/setpoint --lockstep tt/ik/command,tt/ik/status
  --window N        with --lockstep: up to N samples may be unanswered at once (default 1: each waits for its
                    answer). Keep N within the depth of the process under test's reader history (256 for the
                    local profile's streams), or a reader that falls behind drops the oldest
  --wait-readers S  before publishing, wait up to S seconds until every topic has a matched reader (default 1)
A truncated or damaged file is reported and what is intact is replayed; the exit status is then 2. An
unknown schema (not a tt type of this build) is reported and its channel skipped; exit status 2 as well.
With --lockstep, samples that were not answered within the ack timeout give exit status 3.
At the end the replay prints how many messages it published in how many seconds (messages/s).
)";

std::chrono::nanoseconds seconds_option(tt::cli::Args& args, const std::string& name, double fallback,
                                        bool allow_zero) {
  const double s = allow_zero ? args.number(name, fallback) : args.positive(name, fallback);
  if (s < 0) throw std::invalid_argument(name + ": must be >= 0");
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

struct Output {
  const tt::record::TopicType* type;
  std::string topic;
  std::unique_ptr<tt::record::RawWriter> writer;
  std::unique_ptr<tt::record::RawPubSubType> keys;  // instance keys of recorded samples
  bool transient_local{false};
  bool reliable{false};
  // Fast DDS 2.9's wait_for_acknowledgments does not return on a writer with a finite lifespan (tt/ik/command)
  // once its samples expired; such writers are not waited on.
  bool ack_waitable{false};
  std::uint64_t published{0};
};

/// Sleeps until `deadline`, waking for a shutdown; false when a shutdown was requested.
bool sleep_until(std::chrono::steady_clock::time_point deadline, tt::dds::ShutdownSignal& shutdown) {
  for (;;) {
    if (shutdown.requested()) return false;
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return true;
    std::this_thread::sleep_until(std::min(deadline, now + std::chrono::milliseconds{50}));
  }
}

int replay(tt::dds::MainContext& ctx) {
  // FILE comes first, so that it cannot be taken for the value of an option.
  std::vector<std::string> rest = ctx.args;
  std::string file;
  if (!rest.empty() && !rest.front().starts_with("-")) {
    file = rest.front();
    rest.erase(rest.begin());
  }
  tt::cli::Args args{rest};
  if (args.help()) {
    std::fputs(kUsage, stdout);
    std::fputs(std::string{tt::dds::dds_options_help()}.c_str(), stdout);
    return 0;
  }
  if (file.empty()) throw std::invalid_argument("no recording given: tt-replay FILE [options] (see --help)");
  const double rate = args.positive("--rate", 1.0);
  const auto start = seconds_option(args, "--start", 0.0, true);
  std::optional<std::chrono::nanoseconds> duration;
  if (auto d = args.value("--duration")) {
    tt::cli::Args one{{"--duration", *d}};
    duration = seconds_option(one, "--duration", 1.0, false);
  }
  const bool loop = args.flag("--loop");
  const bool sim_time = args.flag("--sim-time");
  const auto filter = tt::record::split_list(args.string("--topics", ""));
  (void)tt::record::select_topics(filter);  // an unknown topic name is an error before anything starts
  const auto wait_readers = seconds_option(args, "--wait-readers", 1.0, true);
  const auto ack_timeout = seconds_option(args, "--ack-timeout", 5.0, false);
  const std::string lockstep_topic = args.string("--lockstep", "");
  const auto window_text = args.value("--window");
  const bool window_given = window_text.has_value();
  tt::cli::Args window_args{window_given ? std::vector<std::string>{"--window", *window_text} : std::vector<std::string>{}};
  const double window_option = window_args.positive("--window", 1.0);
  args.finish();
  std::vector<const tt::record::TopicType*> lockstep_types;
  for (const std::string& topic : tt::record::split_list(lockstep_topic)) {
    if (!sim_time) throw std::invalid_argument("--lockstep needs --sim-time (it paces a stamp-ordered replay)");
    const tt::record::TopicType* type = tt::record::find_topic(topic);
    if (type == nullptr) throw std::invalid_argument("--lockstep: unknown topic '" + topic + "'");
    if (filter.empty() || std::find(filter.begin(), filter.end(), topic) != filter.end()) {
      throw std::invalid_argument("--lockstep " + topic +
                                  ": the answer topic must not be replayed; name the replayed topics with --topics");
    }
    lockstep_types.push_back(type);
  }
  if (window_given && lockstep_types.empty()) throw std::invalid_argument("--window needs --lockstep");
  if (window_option != std::floor(window_option) || window_option > 65536) {
    throw std::invalid_argument("--window: a whole number of samples from 1 to 65536");
  }
  const auto window = static_cast<std::size_t>(window_option);

  int status = 0;
  tt::mcap::Reader recording = [&] {
    try {
      return tt::mcap::Reader::open(file);
    } catch (const tt::mcap::McapError& e) {
      throw std::runtime_error(e.what());
    }
  }();
  for (const std::string& p : recording.problems()) ctx.log->error("{}: {}", file, p);
  if (!recording.intact()) {
    ctx.log->error("{}: damaged; replaying the {} intact messages", file, recording.messages().size());
    status = 2;
  }

  tt::dds::Participant participant{ctx.dds, "tt-replay"};
  std::vector<Output> outputs;
  std::map<std::uint16_t, std::size_t> output_of_channel;
  for (const auto& [id, channel] : recording.channels()) {
    auto schema = recording.schemas().find(channel.schema_id);
    const tt::record::TopicType* type =
        schema == recording.schemas().end() ? nullptr : tt::record::find_type(schema->second.name);
    if (type == nullptr || schema->second.encoding != "omgidl" || channel.message_encoding != "cdr") {
      ctx.log->error("{}: channel '{}' has an unknown schema '{}' ({}/{}); not replayed", file, channel.topic,
                     schema == recording.schemas().end() ? std::string{"(none)"} : schema->second.name,
                     schema == recording.schemas().end() ? std::string{"-"} : schema->second.encoding,
                     channel.message_encoding);
      status = 2;
      continue;
    }
    if (!filter.empty() && std::find(filter.begin(), filter.end(), channel.topic) == filter.end()) continue;
    if (schema->second.data != tt::record::self_contained_idl(type->idl_file)) {
      ctx.log->warn("{}: the recorded IDL of {} differs from this build's; replaying the bytes as recorded", file,
                    type->type_name);
    }
    auto qos = channel.metadata.find("qos_profile");
    std::string profile = qos != channel.metadata.end() ? qos->second : std::string{type->topic};
    Output out{type, channel.topic, nullptr, std::make_unique<tt::record::RawPubSubType>(type->make_type())};
    out.writer = std::make_unique<tt::record::RawWriter>(participant, *type, channel.topic, profile);
    const auto meta = tt::record::qos_metadata(participant, profile);
    out.transient_local = tt::record::is_transient_local(meta);
    out.reliable = meta.at("reliability") == "reliable";
    out.ack_waitable = out.reliable && meta.at("lifespan_ns") == "infinite";
    if (sim_time && out.reliable && !out.ack_waitable) {
      ctx.log->warn("'{}' has a lifespan: its acknowledgments cannot be awaited (Fast DDS 2.9); sim-time replay "
                    "publishes it without waiting", channel.topic);
    }
    output_of_channel[id] = outputs.size();
    outputs.push_back(std::move(out));
  }

  std::vector<tt::replay::Item> items;
  std::uint64_t unstamped = 0;
  for (const tt::mcap::Message& m : recording.messages()) {
    auto o = output_of_channel.find(m.channel_id);
    if (o == output_of_channel.end()) continue;
    std::int64_t t = static_cast<std::int64_t>(m.log_time);
    if (sim_time) {
      auto stamp = tt::record::cdr_stamp_ns(m.data);
      if (!stamp) {
        ++unstamped;
        continue;
      }
      t = *stamp;
    }
    items.push_back({&m, o->second, t});
  }
  if (unstamped > 0) {
    ctx.log->error("{}: {} messages without a readable header stamp skipped", file, unstamped);
    status = 2;
  }
  const tt::replay::Plan plan = tt::replay::make_plan(
      std::move(items), {.start_ns = start.count(), .duration_ns = duration ? std::optional{duration->count()} : std::nullopt},
      [&](std::size_t o) { return outputs[o].transient_local; },
      [&](const tt::replay::Item& it) {
        tt::record::RawSample sample{it.message->data};
        eprosima::fastrtps::rtps::InstanceHandle_t handle;
        if (!outputs[it.output].keys->getKey(&sample, &handle, false)) return std::string{};
        std::string key(16, '\0');
        for (std::size_t i = 0; i < key.size(); ++i) key[i] = static_cast<char>(handle.value[static_cast<std::uint8_t>(i)]);
        return key;
      });
  ctx.log->info("{}: {} messages on {} topic(s) to replay ({} transient-local first){}", file, plan.timeline.size(),
                outputs.size(), plan.preload.size(), sim_time ? ", sim time" : "");

  // The answers of the process under test, for --lockstep: raw readers (only the header stamp is read).
  std::vector<std::unique_ptr<tt::record::RawReader>> answers;
  eprosima::fastdds::dds::WaitSet answer_wait;
  for (const tt::record::TopicType* type : lockstep_types) {
    answers.push_back(std::make_unique<tt::record::RawReader>(participant, *type));
    answers.back()->status_condition().set_enabled_statuses(eprosima::fastdds::dds::StatusMask::data_available());
    answer_wait.attach_condition(answers.back()->status_condition());
  }
  std::int64_t latest_answer_ns = std::numeric_limits<std::int64_t>::min();
  std::uint64_t answers_missed = 0;
  // Stamps of the samples sent and not answered yet, oldest first (stamp order: the timeline is sorted).
  std::deque<std::int64_t> unanswered;
  auto take_answers = [&] {
    tt::record::RawSample sample;
    eprosima::fastdds::dds::SampleInfo info;
    for (auto& reader : answers) {
      while (reader->take(sample, info)) {
        if (!info.valid_data) continue;
        if (auto stamp = tt::record::cdr_stamp_ns(sample.cdr)) latest_answer_ns = std::max(latest_answer_ns, *stamp);
      }
    }
    while (!unanswered.empty() && unanswered.front() <= latest_answer_ns) unanswered.pop_front();
  };
  // Waits until at most `allowed` samples are unanswered. An oldest sample without an answer within the ack
  // timeout is counted as missed and given up, so that one lost answer does not stall the rest of the replay.
  auto await_answers = [&](std::size_t allowed) {
    auto deadline = std::chrono::steady_clock::now() + ack_timeout;
    for (;;) {
      take_answers();
      if (unanswered.size() <= allowed) return;
      const auto now = std::chrono::steady_clock::now();
      if (tt::dds::ShutdownSignal::instance().requested()) return;
      if (now >= deadline) {
        if (answers_missed++ == 0) {
          ctx.log->warn("no '{}' stamped >= {} ns within the ack timeout (latest {} ns)", lockstep_topic,
                        unanswered.front(), latest_answer_ns);
        }
        unanswered.pop_front();
        deadline = now + ack_timeout;
        continue;
      }
      eprosima::fastdds::dds::ConditionSeq active;
      const auto left = std::min(deadline - now, std::chrono::steady_clock::duration{std::chrono::milliseconds{50}});
      const auto left_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(left).count();
      (void)answer_wait.wait(active, eprosima::fastrtps::Duration_t{0, static_cast<std::uint32_t>(left_ns)});
    }
  };

  auto& shutdown = tt::dds::ShutdownSignal::instance();
  const auto wait_deadline = std::chrono::steady_clock::now() + wait_readers;
  for (Output& o : outputs) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(wait_deadline - std::chrono::steady_clock::now());
    if (!o.writer->wait_for_readers(1, std::max(left, std::chrono::milliseconds{0}))) {
      ctx.log->debug("no reader of '{}' yet", o.topic);
    }
  }
  for (auto& reader : answers) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(wait_deadline - std::chrono::steady_clock::now());
    if (!reader->wait_for_writers(1, std::max(left, std::chrono::milliseconds{0}))) {
      ctx.log->warn("no writer of '{}' (the answers --lockstep waits for) yet", reader->topic_name());
    }
  }

  std::uint64_t ack_timeouts = 0;
  std::chrono::steady_clock::duration ack_wall{};  // spent waiting for acknowledgments
  auto publish = [&](const tt::replay::Item& it) {
    Output& o = outputs[it.output];
    if (o.writer->write(it.message->data)) ++o.published;
    const bool paced_by_answers = !answers.empty() && !o.transient_local;
    if (paced_by_answers) {
      unanswered.push_back(it.time_ns);
      await_answers(window - 1);
      return;
    }
    if (sim_time && o.ack_waitable && o.writer->matched_readers() > 0) {
      const auto ack_begin = std::chrono::steady_clock::now();
      if (!o.writer->wait_for_acknowledgments(std::chrono::duration_cast<std::chrono::milliseconds>(ack_timeout))) {
        if (ack_timeouts++ == 0) ctx.log->warn("a reader of '{}' did not acknowledge within the ack timeout", o.topic);
      }
      ack_wall += std::chrono::steady_clock::now() - ack_begin;
    }
  };

  std::uint64_t timeline_published = 0;
  std::chrono::steady_clock::duration timeline_wall{};
  std::chrono::steady_clock::duration timeline_ack_wall{};
  do {
    for (const auto& it : plan.preload) publish(it);
    const auto wall_begin = std::chrono::steady_clock::now();
    const auto ack_before = ack_wall;
    for (const auto& it : plan.timeline) {
      if (!sim_time) {
        const double offset_s = static_cast<double>(it.time_ns - plan.window_begin_ns) * 1e-9 / rate;
        const auto due = wall_begin + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                          std::chrono::duration<double>(offset_s));
        if (!sleep_until(due, shutdown)) break;
      } else if (shutdown.requested()) {
        break;
      }
      publish(it);
      ++timeline_published;
    }
    if (!answers.empty()) await_answers(0);
    timeline_wall += std::chrono::steady_clock::now() - wall_begin;
    timeline_ack_wall += ack_wall - ack_before;
  } while (loop && !shutdown.requested());

  // The last samples must reach the readers before the writers go away.
  for (Output& o : outputs) {
    if (o.ack_waitable && o.writer->matched_readers() > 0) (void)o.writer->wait_for_acknowledgments(std::chrono::seconds{2});
    if (o.reliable && !o.ack_waitable) std::this_thread::sleep_for(std::chrono::milliseconds{100});
  }
  std::uint64_t total = 0;
  for (const Output& o : outputs) total += o.published;
  ctx.log->info("{}: published {} messages{}{}", file, total,
                ack_timeouts > 0 ? fmt::format(" ({} acknowledgment timeouts)", ack_timeouts) : std::string{},
                answers_missed > 0 ? fmt::format(" ({} unanswered on {})", answers_missed, lockstep_topic) : std::string{});
  // The rate of the timeline (the transient-local preload and the final acknowledgment wait excluded): with
  // --lockstep it includes waiting for the last answer.
  const double timeline_s = std::chrono::duration<double>(timeline_wall).count();
  std::printf("replay rate: %llu messages in %.3f s = %.0f messages/s (%.3f s of it waiting for acknowledgments)\n",
              static_cast<unsigned long long>(timeline_published), timeline_s,
              timeline_s > 0 ? static_cast<double>(timeline_published) / timeline_s : 0.0,
              std::chrono::duration<double>(timeline_ack_wall).count());
  std::fflush(stdout);
  if (answers_missed > 0) status = std::max(status, 3);
  return status;
}

}  // namespace

int main(int argc, char** argv) { return tt::dds::run_main("tt-replay", argc, argv, replay); }
