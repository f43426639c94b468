// Replay regression tests (label replay, DESIGN.md §3 and §6): a checked-in recording of the sim-time loop
// (tests/record/data/loop_eq32.mcap, made by tests/record/rerecord.sh) is replayed into one process under test,
// and what that process publishes is compared with what the recording says it published.
//  - setpoints (and the rig description) into tt-ik: the commands, to 1e-9;
//  - commands into tt-twin in sim time, paced three ways (recorded timing at rate 1 and 0.5, and lockstep as
//    fast as the twin answers): the states and the twin's truth, to the integrator's tolerance;
//  - the same with a wrong spring stiffness given to the twin: the comparison must fail, with a readable diff.
// Pacing: the twin acts on each command's stamp, never on its arrival time, so the states do not depend on the
// pacing as long as every command is delivered. tt-replay cannot wait for acknowledgments of tt/ik/command (it
// has a lifespan, and Fast DDS 2.9 never completes that wait then), so delivery rests on either the recorded
// timing at a rate the twin keeps up with (its reader keeps the last 256 commands; at rate 4 this machine's twin
// fell behind that and commands were lost), or on --sim-time --lockstep tt/rig/state: each command is sent
// once the state answering the previous one is back, as the planner does, which holds at any speed. The test
// waits for the state that answers the last recorded command. Domains 56..58.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <utility>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "child_process.hpp"
#include "replay_compare.hpp"
#include "tt/dds/endpoint.hpp"
#include "tt/dds/participant.hpp"
#include "tt/dds/wait_loop.hpp"
#include "tt/mcap/mcap.hpp"
#include "tt/msgs/ActuatorCommandPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/SetpointPubSubTypes.h"
#include "tt/msgs/TwinTruthPubSubTypes.h"
#include "tt/msgs/topics.hpp"
#include "work_dir.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using tt::test::ChildProcess;
using tt::test::Tolerance;
using tt::test::TopicDiff;

// $TT_REPLAY_RECORDING: another recording (rerecord.sh checks a new one before it replaces the checked-in file).
const fs::path kRecording = [] {
  const char* other = std::getenv("TT_REPLAY_RECORDING");
  return other != nullptr && *other != '\0' ? fs::path{other} : fs::path{TT_RECORD_DATA_DIR} / "loop_eq32.mcap";
}();

// The twin is deterministic (same binary, same commands, same stamps): a replay reproduces the recorded values
// to the last bit in practice. The bound allowed is CVODE's relative tolerance (Model: 1e-7) with an absolute
// floor far below any physical resolution, so an integrator that takes other steps still passes.
const Tolerance kTwinTolerance{.absolute = 1e-9, .relative = 1e-7};
const Tolerance kIkTolerance{.absolute = 1e-9, .relative = 0.0};

fs::path work_dir() {
  static const fs::path dir = tt::test::make_work_dir("tt_replay_regression_");
  return dir;
}
::testing::Environment* const kCleanup =
    ::testing::AddGlobalTestEnvironment(new tt::test::RemoveWorkDirOnSuccess{work_dir()});

std::map<std::string, std::string> loop_env(int domain, const fs::path& mechanism) {
  return {{"TT_DDS_PROFILE_FILE", TT_LOCAL_PROFILE},
          {"TT_DDS_PROFILE", "tt_local"},
          {"TT_DOMAIN_ID", std::to_string(domain)},
          {"TT_TIME_BASE", "sim"},
          {"TT_MECHANISM_FILE", mechanism.string()}};
}

tt::dds::DdsOptions dds(int domain) {
  tt::dds::DdsOptions o;
  o.profile_file = TT_LOCAL_PROFILE;
  o.domain_id = domain;
  return o;
}

std::string seconds(std::int64_t stamp_ns) {
  char text[48];
  std::snprintf(text, sizeof text, "stamp %.6f s", static_cast<double>(stamp_ns) * 1e-9);
  return text;
}

// What the recording holds, decoded once.
struct Loop {
  std::vector<tt::Setpoint> setpoints;
  std::vector<tt::ActuatorCommand> commands;
  std::vector<tt::RigState> states;
  std::vector<tt::TwinTruth> truths;
};

const Loop& recorded() {
  static const Loop loop = [] {
    const auto file = tt::mcap::Reader::open(kRecording);
    if (!file.intact()) throw std::runtime_error(kRecording.string() + ": " + file.problems().front());
    Loop l;
    l.setpoints = tt::test::decode_topic<tt::SetpointPubSubType>(file, tt::topics::kSetpoint);
    l.commands = tt::test::decode_topic<tt::ActuatorCommandPubSubType>(file, tt::topics::kActuatorCommand);
    l.states = tt::test::decode_topic<tt::RigStatePubSubType>(file, tt::topics::kRigState);
    l.truths = tt::test::decode_topic<tt::TwinTruthPubSubType>(file, tt::topics::kTwinTruth);
    return l;
  }();
  return loop;
}

// The state that answers a command: the first one stamped like it that reports it as the last command applied
// (heartbeats and a later fault repeat the stamp; they come after it).
std::map<std::pair<std::int64_t, std::uint64_t>, tt::RigState> answers(const std::vector<tt::RigState>& states) {
  std::map<std::pair<std::int64_t, std::uint64_t>, tt::RigState> out;
  for (const auto& s : states) out.try_emplace({s.header().stamp_ns(), s.last_command_seq()}, s);
  return out;
}

// The truth published with a state: the first one of its stamp (the stamp only moves on a command).
std::map<std::int64_t, tt::TwinTruth> by_stamp(const std::vector<tt::TwinTruth>& truths) {
  std::map<std::int64_t, tt::TwinTruth> out;
  for (const auto& t : truths) out.try_emplace(t.header().stamp_ns(), t);
  return out;
}

struct TwinRun {
  std::vector<tt::RigState> states;
  std::vector<tt::TwinTruth> truths;
  std::string log;
};

// How tt-replay paces the commands: their recorded timing scaled by a rate, or lockstep on the twin's states.
struct Pacing {
  std::string name;
  std::vector<std::string> args;
};
const Pacing kRate1{"Rate1", {"--rate", "1"}};
const Pacing kRateHalf{"RateHalf", {"--rate", "0.5"}};
const Pacing kLockstep{"LockstepAsFastAsTheTwinAnswers", {"--sim-time", "--lockstep", std::string{tt::topics::kRigState}}};

// Starts tt-twin (as the main job does, enabled) with `mechanism`, replays the recorded commands into it with
// `pacing`, and collects what it publishes until the state answering the last command came.
TwinRun replay_into_twin(int domain, const Pacing& pacing, const fs::path& mechanism, const std::string& name) {
  const auto& last = recorded().commands.back();
  TwinRun run;
  ChildProcess twin{{TT_TWIN, "--actuator", "servo", "--start", "0,0,0.5", "--enabled"}, loop_env(domain, mechanism),
                    (work_dir() / (name + "-twin.log")).string()};
  tt::dds::Participant participant{dds(domain), "replay-regression-" + name};
  tt::dds::Reader<tt::RigStatePubSubType> states{participant, std::string{tt::topics::kRigState}};
  tt::dds::Reader<tt::TwinTruthPubSubType> truths{participant, std::string{tt::topics::kTwinTruth}};
  tt::dds::WaitLoop loop;
  bool answered_last = false;
  loop.on_data(states, [&] {
    states.take_all([&](const tt::RigState& s, const auto&) {
      run.states.push_back(s);
      if (s.last_command_seq() == last.header().seq() && s.header().stamp_ns() == last.header().stamp_ns()) answered_last = true;
    });
  });
  loop.on_data(truths, [&] { truths.take_all([&](const tt::TwinTruth& t, const auto&) { run.truths.push_back(t); }); });
  // The twin's sim-time heartbeat: once one arrives, the twin is up and matched with this participant.
  EXPECT_TRUE(loop.run_until([&] { return !run.states.empty(); }, 20s)) << "tt-twin published no state:\n" << twin.output();
  run.states.clear();
  run.truths.clear();

  std::vector<std::string> args{TT_REPLAY_EXE, kRecording.string(), "--topics", std::string{tt::topics::kActuatorCommand},
                                "--wait-readers", "10", "--profile-file", TT_LOCAL_PROFILE, "--domain", std::to_string(domain)};
  args.insert(args.end(), pacing.args.begin(), pacing.args.end());
  ChildProcess replay{std::move(args), {}, (work_dir() / (name + "-replay.log")).string()};
  const bool done = loop.run_until([&] { return answered_last && !replay.running(); }, 120s);
  const auto status = replay.wait(0ms);
  EXPECT_TRUE(done) << "no state answered the last command (seq " << last.header().seq() << ")\n"
                    << replay.output() << twin.output();
  EXPECT_TRUE(status && WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << replay.output();
  run.log = twin.output();
  twin.stop();
  return run;
}

// The replayed states and truths against the recorded ones, at every recorded command.
std::pair<TopicDiff, TopicDiff> compare_twin(const TwinRun& run) {
  const auto expected_states = answers(recorded().states);
  const auto got_states = answers(run.states);
  const auto expected_truths = by_stamp(recorded().truths);
  const auto got_truths = by_stamp(run.truths);
  TopicDiff states{.topic = std::string{tt::topics::kRigState}};
  TopicDiff truths{.topic = std::string{tt::topics::kTwinTruth}};
  for (const auto& c : recorded().commands) {
    const std::pair key{c.header().stamp_ns(), c.header().seq()};
    const std::string where = seconds(key.first) + ", command seq " + std::to_string(key.second);
    auto e = expected_states.find(key);
    if (e == expected_states.end()) throw std::runtime_error("the recording has no state answering " + where);
    auto g = got_states.find(key);
    if (g == got_states.end()) {
      states.missing.push_back(where);
    } else {
      ++states.compared;
      auto d = tt::test::tolerant_differences(e->second, g->second, kTwinTolerance);
      if (!d.empty()) states.samples.push_back({where, std::move(d)});
    }
    // tt/twin/truth is best effort: compare the ones both runs have.
    auto et = expected_truths.find(key.first);
    auto gt = got_truths.find(key.first);
    if (et == expected_truths.end() || gt == got_truths.end()) continue;
    ++truths.compared;
    auto d = tt::test::tolerant_differences(et->second, gt->second, kTwinTolerance);
    if (!d.empty()) truths.samples.push_back({where, std::move(d)});
  }
  return {states, truths};
}

// Every setpoint answered by one command of its stamp, in order, and every command by a state: what the other
// tests compare against. Empty when complete, else what is wrong.
std::string loop_problem() {
  const Loop& l = recorded();
  if (l.setpoints.size() < 100) return "only " + std::to_string(l.setpoints.size()) + " setpoints";
  if (l.commands.size() != l.setpoints.size()) {
    return std::to_string(l.setpoints.size()) + " setpoints but " + std::to_string(l.commands.size()) + " commands";
  }
  const auto states = answers(l.states);
  for (std::size_t k = 0; k < l.commands.size(); ++k) {
    const auto& c = l.commands[k];
    if (c.setpoint_seq() != l.setpoints[k].header().seq() || c.header().stamp_ns() != l.setpoints[k].header().stamp_ns())
      return "command #" + std::to_string(k) + " does not answer setpoint #" + std::to_string(k);
    if (!states.contains({c.header().stamp_ns(), c.header().seq()}))
      return "no state answers command #" + std::to_string(k) + " (" + seconds(c.header().stamp_ns()) + ")";
  }
  return {};
}

#define TT_REQUIRE_COMPLETE_RECORDING()                                                                     \
  do {                                                                                                      \
    const std::string problem = loop_problem();                                                             \
    ASSERT_TRUE(problem.empty()) << kRecording << ": " << problem << "; re-record with tests/record/rerecord.sh"; \
  } while (false)

TEST(ReplayRecording, IsACompleteSimTimeLoop) { TT_REQUIRE_COMPLETE_RECORDING(); }

// The recording is the expected output of every replay test, so it must be right when made, not only complete:
// scored here from its own samples (a second scoring beside tt-mission's: in sim time a truth is stamped like the
// setpoint it answers) against the bounds the main job's test asserts: the centroid within 0.1 mm of the path
// (e2e.paper_trajectories_track_within_0.1mm), every true actuator force within the rig's [force_min, force_max]
// and every top-cable tension above the rig's cable_tension_min (deploy/mechanism/paper_rig.json, the limits the
// planner and tt-ik hold a goal to). rerecord.sh runs this before it replaces the checked-in file.
TEST(ReplayRecording, TracksWithinTheMainJobsBounds) {
  TT_REQUIRE_COMPLETE_RECORDING();
  nlohmann::json rig;
  std::ifstream{TT_MECHANISM_FILE} >> rig;
  const double force_min = rig["mechanism"]["actuator"]["force_min"].get<double>();
  const double force_max = rig["mechanism"]["actuator"]["force_max"].get<double>();
  const double tension_min = rig["mechanism"]["cable_tension_min"].get<double>();
  const auto truths = by_stamp(recorded().truths);
  std::size_t scored = 0, compared = 0;
  double error_max = 0.0, force_low = 1e300, force_high = -1e300, tension_low = 1e300;
  for (const tt::Setpoint& s : recorded().setpoints) {
    if (!s.scored()) continue;
    ++scored;
    const auto t = truths.find(s.header().stamp_ns());
    if (t == truths.end()) continue;
    ++compared;
    double e2 = 0.0;
    for (int i = 0; i < 3; ++i) e2 += std::pow(t->second.position_base()[i] - s.position_base()[i], 2);
    error_max = std::max(error_max, std::sqrt(e2));
    for (int i = 0; i < 3; ++i) {
      force_low = std::min(force_low, t->second.actuator_force()[i]);
      force_high = std::max(force_high, t->second.actuator_force()[i]);
      tension_low = std::min(tension_low, t->second.cable_tension()[i]);
    }
  }
  std::printf("recording: %zu of %zu scored setpoints with their truth; max error %.3g m, forces %.1f..%.1f N, "
              "least tension %.2f N\n", compared, scored, error_max, force_low, force_high, tension_low);
  // One 1 s period at the recording's 125 Hz: 125 scored setpoints; the truth travelled best effort, so up to
  // 10 % may be missing (tt-mission's margin).
  ASSERT_GE(scored, 120u) << kRecording;
  ASSERT_GE(compared, scored * 9 / 10) << kRecording << ": too few truths to score the recording";
  EXPECT_LT(error_max, 1e-4) << kRecording;
  EXPECT_GE(force_low, force_min) << kRecording;
  EXPECT_LE(force_high, force_max) << kRecording;
  EXPECT_GT(tension_low, tension_min) << kRecording;
}

TEST(ReplayIntoIk, CommandsEqualTheRecordedCommands) {
  TT_REQUIRE_COMPLETE_RECORDING();
  const auto& expected = recorded().commands;
  const int domain = 56;
  // The reader before tt-ik, so that it is in tt-ik's first discovery. Still, a volatile writer sends only to
  // the readers it has matched, and the two sides see a match at different moments: tt-ik's first commands can
  // go to no one (seq 7..586 and 17..586 of 1..586 arrived) although this side had matched. So the
  // comparison is by seq, and a lost head of the stream (at most the writer's history depth, 64) is counted and
  // printed, not failed; a command tt-ik did not write, or wrote differently, still fails.
  tt::dds::Participant participant{dds(domain), "replay-regression-ik"};
  tt::dds::Reader<tt::ActuatorCommandPubSubType> commands{participant, std::string{tt::topics::kActuatorCommand}};
  ChildProcess ik{{TT_IK, "--mode", "dynamic"}, loop_env(domain, TT_MECHANISM_FILE), (work_dir() / "ik.log").string()};
  ASSERT_TRUE(commands.wait_for_writers(1, 20s)) << "tt-ik's command writer never matched:\n" << ik.output();
  std::vector<tt::ActuatorCommand> got;
  tt::dds::WaitLoop loop;
  loop.on_data(commands, [&] { commands.take_all([&](const tt::ActuatorCommand& c, const auto&) { got.push_back(c); }); });
  // The description first (transient local, the first message of the recording), then the setpoints at twice
  // their recorded rate. (`--sim-time --lockstep tt/ik/command,tt/ik/status --window 64`, paced on tt-ik's
  // answers, waits for an answer to every sample: a lost head of the stream, below, would hang it.)
  ChildProcess replay{{TT_REPLAY_EXE, kRecording.string(), "--topics",
                       std::string{tt::topics::kRigDescription} + "," + std::string{tt::topics::kSetpoint}, "--rate",
                       "2", "--wait-readers", "10", "--profile-file", TT_LOCAL_PROFILE, "--domain",
                       std::to_string(domain)},
                      {}, (work_dir() / "ik-replay.log").string()};
  // 60 s, under ctest's 90 s, so that a missing command fails here with what is known (which commands were
  // missing is the clue).
  const std::uint64_t last_seq = expected.back().header().seq();
  const bool done =
      loop.run_until([&] { return !got.empty() && got.back().header().seq() >= last_seq && !replay.running(); }, 60s);
  loop.run_until([] { return false; }, 100ms);  // anything extra would show up as a count mismatch
  const auto status = replay.wait(0ms);
  const auto stamps = [](const std::vector<tt::ActuatorCommand>& v) {
    return v.empty() ? std::string("none")
                     : seconds(v.front().header().stamp_ns()) + " .. " + seconds(v.back().header().stamp_ns()) +
                           " (seq " + std::to_string(v.front().header().seq()) + " .. " +
                           std::to_string(v.back().header().seq()) + ")";
  };
  EXPECT_TRUE(done) << got.size() << " of " << expected.size() << " commands; got stamps " << stamps(got)
                    << ", expected " << stamps(expected) << "\n" << replay.output() << ik.output();
  EXPECT_TRUE(status && WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << replay.output();
  // The rate is printed for bench/RESULTS.md, never asserted (speed belongs to benchmarks, not tests).
  const std::string out = replay.output();
  const auto rate = out.find("replay rate:");
  std::printf("tt-ik replay: %s\n",
              rate == std::string::npos ? "(no rate printed)" : out.substr(rate, out.find('\n', rate) - rate).c_str());
  ASSERT_LE(got.size(), expected.size()) << stamps(got) << "\n" << ik.output();
  const std::size_t missed = expected.size() - got.size();
  std::printf("tt-ik replay: %zu of %zu commands compared, %zu at the head of the stream not delivered\n",
              got.size(), expected.size(), missed);
  ASSERT_LE(missed, 64U) << stamps(got) << "\n" << ik.output();
  ASSERT_FALSE(got.empty());
  ASSERT_EQ(got.front().header().seq(), expected[missed].header().seq())
      << "not a lost head: got " << stamps(got) << ", expected " << stamps(expected);

  TopicDiff diff{.topic = std::string{tt::topics::kActuatorCommand}};
  for (std::size_t k = 0; k < got.size(); ++k) {
    ++diff.compared;
    const tt::ActuatorCommand& want = expected[missed + k];
    auto d = tt::test::tolerant_differences(want, got[k], kIkTolerance);
    if (!d.empty())
      diff.samples.push_back({seconds(want.header().stamp_ns()) + ", command #" + std::to_string(missed + k), std::move(d)});
  }
  EXPECT_TRUE(diff.equal()) << diff.report();
  EXPECT_EQ(ik.stop(), 0) << ik.output();
}

class ReplayIntoTwin : public ::testing::TestWithParam<Pacing> {};

TEST_P(ReplayIntoTwin, StatesEqualTheRecordedStatesAtAnyRate) {
  TT_REQUIRE_COMPLETE_RECORDING();
  // Each run in a domain of its own, so that a twin still shutting down cannot answer the next run's commands.
  const int domain = GetParam().name == kRate1.name ? 57 : GetParam().name == kRateHalf.name ? 58 : 56;
  const TwinRun run = replay_into_twin(domain, GetParam(), TT_MECHANISM_FILE, "twin-" + GetParam().name);
  const auto [states, truths] = compare_twin(run);
  EXPECT_TRUE(states.equal()) << states.report() << "\n" << run.log;
  EXPECT_EQ(states.compared, recorded().commands.size());
  EXPECT_TRUE(truths.equal()) << truths.report();
  std::printf("%s: %zu states and %zu truths compared, of %zu commands\n", GetParam().name.c_str(), states.compared,
              truths.compared, recorded().commands.size());
  // Best effort, but on the loopback every truth arrived in 6 of 6 runs (586 of 586, each pacing twice); up to
  // 10 % may go missing (tt-mission's margin), more means the comparison saw too little.
  EXPECT_GE(truths.compared, recorded().commands.size() * 9 / 10) << truths.report();
}

INSTANTIATE_TEST_SUITE_P(Pacings, ReplayIntoTwin, ::testing::Values(kRate1, kRateHalf, kLockstep),
                         [](const ::testing::TestParamInfo<Pacing>& p) { return p.param.name; });

// The test can fail: the same commands into a twin whose springs are 10 % stiffer than the recorded rig's.
TEST(ReplayIntoTwinWithAWrongSpring, ComparisonFailsWithAReadableDiff) {
  TT_REQUIRE_COMPLETE_RECORDING();
  nlohmann::json rig;
  std::ifstream{TT_MECHANISM_FILE} >> rig;
  ASSERT_EQ(rig["mechanism"]["k"].get<double>(), 100.0) << "the recorded rig's k changed; update this test";
  rig["mechanism"]["k"] = 110.0;
  const fs::path wrong = work_dir() / "paper_rig_k110.json";
  std::ofstream{wrong} << rig.dump(1);

  const TwinRun run = replay_into_twin(58, kLockstep, wrong, "twin-k110");
  const auto [states, truths] = compare_twin(run);
  EXPECT_TRUE(states.missing.empty()) << states.report();
  EXPECT_FALSE(states.equal()) << "a twin with k = 110 N/m reproduced the states recorded with k = 100 N/m";
  EXPECT_GT(states.samples.size(), states.compared / 2) << states.report();
  const std::string report = states.report(3, 30);
  EXPECT_NE(report.find(".force_measured[0]: recorded "), std::string::npos) << report;
  EXPECT_NE(report.find("tolerance"), std::string::npos) << report;
  spdlog::info("the diff a wrong spring stiffness gives (expected):\n{}\n{}", report, truths.report(2, 4));
}

}  // namespace
