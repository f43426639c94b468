// tt_dds_test_peer: the far end of the DDS integration tests, a real process over the `local` profile.
//
//   tt_dds_test_peer send     [--only TOPIC] [--timeout S] DDS-OPTIONS
//       waits for a reader on every topic, writes one filled sample of each topic type, waits until they are
//       acknowledged and the readers have gone; exit 0, or 3 on timeout.
//   tt_dds_test_peer describe [--timeout S] DDS-OPTIONS
//       writes a RigDescription at once (before anyone listens), prints "written", then waits for a reader to
//       take it and go; exit 0, or 3 on timeout.
//   tt_dds_test_peer receive  [--only TOPIC] [--timeout S] DDS-OPTIONS
//       waits for one sample of every topic (or of TOPIC only) and compares it field by field with what `send`
//       writes; prints "ok TOPIC" or "mismatch TOPIC: ..." per topic; exit 0 when all match, 1 on a mismatch,
//       3 on timeout.
//   tt_dds_test_peer idle DDS-OPTIONS
//       a Node (with Health) reading tt/rig/control until SIGINT/SIGTERM; prints "ready" once it is up.
// stdout carries only those protocol lines (the driver reads them); logs go to stderr.

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>
#include <utility>

#include "sample_values.hpp"
#include "tt/dds/node.hpp"
#include "tt/msgs/ActuatorCommandPubSubTypes.h"
#include "tt/msgs/GoalPubSubTypes.h"
#include "tt/msgs/GoalStatusPubSubTypes.h"
#include "tt/msgs/HealthPubSubTypes.h"
#include "tt/msgs/IkStatusPubSubTypes.h"
#include "tt/msgs/RigControlPubSubTypes.h"
#include "tt/msgs/RigDescriptionPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/SetpointPubSubTypes.h"
#include "tt/msgs/TwinTruthPubSubTypes.h"
#include "tt/msgs/topics.hpp"

namespace {

namespace fdds = eprosima::fastdds::dds;
constexpr const char* kSenderName = "tt-test-sender";

template <class P> struct Spec {
  using PubSub = P;
  using Data = typename P::type;
  std::string_view topic;
  std::uint64_t salt;
};

// Every topic with the type it carries; the salt makes each topic's sample distinct.
constexpr auto kSpecs = std::make_tuple(
    Spec<tt::RigDescriptionPubSubType>{tt::topics::kRigDescription, 1}, Spec<tt::GoalPubSubType>{tt::topics::kGoal, 2},
    Spec<tt::GoalStatusPubSubType>{tt::topics::kGoalStatus, 3}, Spec<tt::SetpointPubSubType>{tt::topics::kSetpoint, 4},
    Spec<tt::ActuatorCommandPubSubType>{tt::topics::kActuatorCommand, 5},
    Spec<tt::IkStatusPubSubType>{tt::topics::kIkStatus, 6}, Spec<tt::RigStatePubSubType>{tt::topics::kRigState, 7},
    Spec<tt::RigControlPubSubType>{tt::topics::kRigControl, 8},
    Spec<tt::TwinTruthPubSubType>{tt::topics::kTwinTruth, 9}, Spec<tt::HealthPubSubType>{tt::topics::kHealth, 10});

// What the receiver must get: the filled sample with the header fields the Writer sets itself.
template <class S> typename S::Data expected_sample(const S& spec) {
  auto sample = tt::test::make_sample<typename S::Data>(spec.salt);
  sample.header().seq(1);
  sample.header().writer_id(kSenderName);
  return sample;
}

struct Args {
  std::string role;
  std::string only;
  std::chrono::milliseconds timeout{20000};
};

Args parse(std::vector<std::string> args) {
  if (args.empty()) throw std::invalid_argument("usage: tt_dds_test_peer send|describe|receive|idle [options]");
  Args out;
  out.role = args[0];
  for (std::size_t i = 1; i < args.size(); ++i) {
    if (i + 1 >= args.size()) throw std::invalid_argument(args[i] + ": missing value");
    if (args[i] == "--only") {
      out.only = args[++i];
    } else if (args[i] == "--timeout") {
      out.timeout = std::chrono::milliseconds{static_cast<long>(std::stod(args[++i]) * 1000.0)};
    } else {
      throw std::invalid_argument("unknown option " + args[i]);
    }
  }
  return out;
}

bool selected(const Args& args, std::string_view topic) { return args.only.empty() || args.only == topic; }

void say(const std::string& line) {
  std::fputs((line + "\n").c_str(), stdout);
  std::fflush(stdout);
}

int send(tt::dds::MainContext& ctx, const Args& args) {
  // No Health of the Node itself: tt/health is one of the topics under test.
  tt::dds::Node node{{.name = kSenderName, .dds = ctx.dds, .health_period = std::chrono::milliseconds{0}}};
  // All writers first, then write: the receiver leaves only when it has every topic.
  auto writers = std::apply(
      [&](const auto&... spec) {
        return std::make_tuple(
            selected(args, spec.topic)
                ? std::make_unique<tt::dds::Writer<typename std::decay_t<decltype(spec)>::PubSub>>(
                      node.participant(), std::string{spec.topic})
                : nullptr...);
      },
      kSpecs);
  const auto deadline = std::chrono::steady_clock::now() + args.timeout;
  auto remaining = [&] {
    return std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
  };
  bool ok = true;
  auto write_one = [&](const auto& spec, auto& writer) {
    if (!writer || !ok) return;
    if (!writer->wait_for_readers(1, remaining())) {
      node.log().error("no reader matched {} within the timeout", spec.topic);
      ok = false;
      return;
    }
    auto sample = tt::test::make_sample<typename std::decay_t<decltype(spec)>::Data>(spec.salt);
    if (!writer->write(sample)) {
      node.log().error("{}: write refused", spec.topic);
      ok = false;
    }
  };
  auto settle = [&](const auto& spec, auto& writer) {
    if (!writer || !ok) return;
    if (writer->matched_readers() > 0) {
      node.log().error("{}: the receiver did not finish within the timeout", spec.topic);
      ok = false;
    }
  };
  // A best-effort sample may be lost (that is what best effort means, e.g. while the reader has not yet
  // finished matching us): those are written again every 50 ms until the receiver has gone.
  auto any_reader = [&](const auto&, auto& writer) { return writer && writer->matched_readers() > 0; };
  auto resend = [&](const auto& spec, auto& writer) {
    if (!writer || writer->native().get_qos().reliability().kind != fdds::BEST_EFFORT_RELIABILITY_QOS) return;
    auto sample = tt::test::make_sample<typename std::decay_t<decltype(spec)>::Data>(spec.salt);
    writer->write(sample);
  };
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (write_one(std::get<I>(kSpecs), std::get<I>(writers)), ...);
    // Keep every writer until the receiver has gone, so it cannot miss a sample by our leaving early.
    while (ok && (any_reader(std::get<I>(kSpecs), std::get<I>(writers)) || ...) && remaining().count() > 0 &&
           !node.shutdown().requested()) {
      (resend(std::get<I>(kSpecs), std::get<I>(writers)), ...);
      std::this_thread::sleep_for(std::chrono::milliseconds{50});
    }
    (settle(std::get<I>(kSpecs), std::get<I>(writers)), ...);
  }(std::make_index_sequence<std::tuple_size_v<decltype(kSpecs)>>{});
  return ok ? 0 : 3;
}

int describe(tt::dds::MainContext& ctx, const Args& args) {
  tt::dds::Node node{{.name = kSenderName, .dds = ctx.dds, .health_period = std::chrono::milliseconds{0}}};
  const auto& spec = std::get<0>(kSpecs);
  tt::dds::Writer<tt::RigDescriptionPubSubType> writer{node.participant(), std::string{spec.topic}};
  auto sample = tt::test::make_sample<tt::RigDescription>(spec.salt);
  if (!writer.write(sample)) return 1;
  say("written");
  if (!writer.wait_for_readers(1, args.timeout) || !writer.wait_for_acknowledgments(args.timeout)) return 3;
  const auto deadline = std::chrono::steady_clock::now() + args.timeout;
  while (writer.matched_readers() > 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds{10});
  }
  return writer.matched_readers() == 0 ? 0 : 3;
}

int receive(tt::dds::MainContext& ctx, const Args& args) {
  tt::dds::Node node{{.name = "tt-test-receiver", .dds = ctx.dds, .health_period = std::chrono::milliseconds{0}}};
  std::map<std::string, std::string> verdicts;  // topic -> "ok" or the differences
  std::size_t expected_count = 0;
  // Readers live in this tuple of optionals for the whole run.
  auto readers = std::apply(
      [](const auto&... spec) {
        return std::make_tuple(std::unique_ptr<tt::dds::Reader<typename std::decay_t<decltype(spec)>::PubSub>>{}...);
      },
      kSpecs);
  auto attach = [&](const auto& spec, auto& reader) {
    using S = std::decay_t<decltype(spec)>;
    if (!selected(args, spec.topic)) return;
    ++expected_count;
    reader = std::make_unique<tt::dds::Reader<typename S::PubSub>>(node.participant(), std::string{spec.topic});
    node.loop().on_data(*reader, [&verdicts, &reader, spec] {
      const bool reliable =
          reader->native().get_qos().reliability().kind == fdds::RELIABLE_RELIABILITY_QOS;
      reader->take_all([&](const typename S::Data& sample, const auto&) {
        auto expected = expected_sample(spec);
        // A best-effort topic is written again until it arrives: any seq will do there; reliable ones get 1.
        if (!reliable) expected.header().seq(sample.header().seq());
        const auto diff = tt::test::differences(expected, sample);
        std::string verdict = "ok";
        if (!diff.empty()) {
          verdict = "mismatch:";
          for (const auto& d : diff) verdict += " " + d + ";";
        }
        verdicts.emplace(std::string{spec.topic}, verdict);  // the first sample counts
      });
    });
  };
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (attach(std::get<I>(kSpecs), std::get<I>(readers)), ...);
  }(std::make_index_sequence<std::tuple_size_v<decltype(kSpecs)>>{});
  if (expected_count == 0) throw std::invalid_argument("--only " + args.only + ": not a tt topic");

  const bool all = node.loop().run_until([&] { return verdicts.size() == expected_count; }, args.timeout);
  bool ok = all;
  for (const auto& [topic, verdict] : verdicts) {
    say(verdict == "ok" ? "ok " + topic : "mismatch " + topic + ": " + verdict);
    ok = ok && verdict == "ok";
  }
  if (!all) {
    say("timeout: " + std::to_string(verdicts.size()) + " of " + std::to_string(expected_count) + " topics arrived");
    return 3;
  }
  return ok ? 0 : 1;
}

int idle(tt::dds::MainContext& ctx) {
  tt::dds::Node node{{.name = "tt-test-idle", .dds = ctx.dds}};
  tt::dds::Reader<tt::RigControlPubSubType> control{node.participant(), std::string{tt::topics::kRigControl}};
  node.loop().on_data(control, [&] { control.take_all([](const tt::RigControl&, const auto&) {}); });
  say("ready");
  node.run();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return tt::dds::run_main("tt-dds-test-peer", argc, argv, [](tt::dds::MainContext& ctx) {
    const Args args = parse(ctx.args);
    if (args.role == "send") return send(ctx, args);
    if (args.role == "describe") return describe(ctx, args);
    if (args.role == "receive") return receive(ctx, args);
    if (args.role == "idle") return idle(ctx);
    throw std::invalid_argument("unknown role '" + args.role + "'");
  });
}
