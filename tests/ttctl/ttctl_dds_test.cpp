// ttctl's DDS subcommands, run as the real binary against fake peers inside the test (a planner that reads
// Goal and writes GoalStatus; a rig that reads RigControl and writes RigState), over the `local` profile, each
// test in a domain of its own (60..69).

#include <gtest/gtest.h>

#include <atomic>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "ttctl_process.hpp"
#include "tt/dds/endpoint.hpp"
#include "tt/dds/participant.hpp"
#include "tt/dds/wait_loop.hpp"
#include "tt/msgs/GoalPubSubTypes.h"
#include "tt/msgs/GoalStatusPubSubTypes.h"
#include "tt/msgs/RigControlPubSubTypes.h"
#include "tt/msgs/RigDescriptionPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/topics.hpp"

namespace {

using namespace std::chrono_literals;
using nlohmann::json;

tt::dds::DdsOptions dds_options(int domain) {
  tt::dds::DdsOptions options;
  options.profile_file = TT_LOCAL_PROFILE;
  options.domain_id = domain;
  return options;
}

tt::test::Run ttctl(int domain, std::vector<std::string> args, std::chrono::milliseconds kill_after = 20s) {
  args.insert(args.begin(), TTCTL_PATH);
  args.insert(args.end(), {"--domain", std::to_string(domain), "--profile-file", TT_LOCAL_PROFILE});
  return tt::test::run_process(std::move(args), kill_after);
}

// Runs `body` on a thread with a WaitLoop of its own until the object goes away.
class LoopThread {
 public:
  void start(std::function<void(tt::dds::WaitLoop&)> setup) {
    thread_ = std::thread([this, setup = std::move(setup)] {
      tt::dds::WaitLoop loop;
      setup(loop);
      loop.every(20ms, [] {});  // wake often, so stop() is seen quickly
      loop.run_until([this] { return stop_.load(); }, 120s);
    });
  }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  ~LoopThread() { stop(); }

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

tt::GoalStatus status_of(const tt::Goal& goal, tt::GoalState state, const std::string& reason = {},
                         tt::GoalReason code = tt::GOAL_REASON_NONE) {
  tt::GoalStatus status;
  status.goal_id(goal.goal_id());
  status.state(state);
  status.reason_code(code);
  status.reason(reason);
  status.first_failing_time(-1.0);
  return status;
}

// Reads goals; answers each with the statuses `answer` gives, one after the other, each acknowledged before the
// next (the writer keeps one sample per goal: a status overwritten before delivery would never be seen).
class FakePlanner {
 public:
  using Answer = std::function<std::vector<tt::GoalStatus>(const tt::Goal&)>;

  FakePlanner(int domain, Answer answer)
      : participant_{dds_options(domain), "fake-planner"},
        goals_{participant_, std::string{tt::topics::kGoal}},
        statuses_{participant_, std::string{tt::topics::kGoalStatus}},
        answer_{std::move(answer)} {
    thread_.start([this](tt::dds::WaitLoop& loop) {
      loop.on_data(goals_, [this] {
        goals_.take_all([this](const tt::Goal& goal, const eprosima::fastdds::dds::SampleInfo&) {
          {
            std::lock_guard lock{mutex_};
            received_.push_back(goal);
          }
          for (tt::GoalStatus status : answer_(goal)) publish(status);
        });
      });
    });
  }
  ~FakePlanner() { thread_.stop(); }

  void publish(tt::GoalStatus& status) {
    statuses_.write(status);
    statuses_.wait_for_acknowledgments(2s);
  }
  std::vector<tt::Goal> goals() {
    std::lock_guard lock{mutex_};
    return received_;
  }

 private:
  tt::dds::Participant participant_;
  tt::dds::Reader<tt::GoalPubSubType> goals_;
  tt::dds::Writer<tt::GoalStatusPubSubType> statuses_;
  Answer answer_;
  std::mutex mutex_;
  std::vector<tt::Goal> received_;
  LoopThread thread_;
};

// Publishes RigState every 20 ms in its current mode; requests move the mode as a real rig would (enable and
// disable are refused while faulted or e-stopped; reset leaves those for disabled).
class FakeRig {
 public:
  FakeRig(int domain, tt::RigMode initial)
      : participant_{dds_options(domain), "fake-rig"},
        controls_{participant_, std::string{tt::topics::kRigControl}},
        states_{participant_, std::string{tt::topics::kRigState}},
        descriptions_{participant_, std::string{tt::topics::kRigDescription}},
        mode_{initial} {
    tt::RigDescription description;
    description.version("fake-0");
    description.backend(tt::BACKEND_TWIN);
    description.platform_mass(1.25);
    descriptions_.write(description);
    thread_.start([this](tt::dds::WaitLoop& loop) {
      loop.on_data(controls_, [this] {
        controls_.take_all([this](const tt::RigControl& control, const eprosima::fastdds::dds::SampleInfo&) {
          std::lock_guard lock{mutex_};
          received_.push_back(control);
          const bool latched = mode_ == tt::RIG_MODE_FAULT || mode_ == tt::RIG_MODE_ESTOP;
          switch (control.request()) {
            case tt::RIG_REQUEST_ENABLE: if (!latched) mode_ = tt::RIG_MODE_ENABLED; break;
            case tt::RIG_REQUEST_DISABLE: if (!latched) mode_ = tt::RIG_MODE_DISABLED; break;
            case tt::RIG_REQUEST_ESTOP: mode_ = tt::RIG_MODE_ESTOP; break;
            case tt::RIG_REQUEST_RESET: mode_ = tt::RIG_MODE_DISABLED; break;
          }
        });
      });
      loop.every(20ms, [this] {
        tt::RigState state;
        {
          std::lock_guard lock{mutex_};
          state.mode(mode_);
          if (mode_ == tt::RIG_MODE_FAULT) state.fault_text("command timeout");
        }
        state.header().stamp_ns(++stamp_ns_);
        state.length_measured({0.5, 0.5, 0.5});
        states_.write(state);
      });
    });
  }
  ~FakeRig() { thread_.stop(); }

  std::vector<tt::RigControl> controls() {
    std::lock_guard lock{mutex_};
    return received_;
  }

 private:
  tt::dds::Participant participant_;
  tt::dds::Reader<tt::RigControlPubSubType> controls_;
  tt::dds::Writer<tt::RigStatePubSubType> states_;
  tt::dds::Writer<tt::RigDescriptionPubSubType> descriptions_;
  std::mutex mutex_;
  tt::RigMode mode_;
  std::vector<tt::RigControl> received_;
  std::int64_t stamp_ns_{0};
  LoopThread thread_;
};

std::vector<json> json_lines(const tt::test::Run& run) {
  std::vector<json> out;
  for (const std::string& line : run.lines()) {
    out.push_back(json::parse(line, nullptr, false));
    EXPECT_FALSE(out.back().is_discarded()) << "not JSON: " << line;
  }
  return out;
}

// ------------------------------------------------------------------------------------------- no answer

TEST(TtctlGoal, NoPlannerExitsThreeWithinTheTimeoutAndSaysSo) {
  const auto run = ttctl(60, {"goal", "circle", "--timeout", "2"});
  EXPECT_EQ(run.exit_status, 3) << run.err;
  EXPECT_LE(run.elapsed, 2s + 2s);
  EXPECT_GE(run.elapsed, 2s - 100ms);
  EXPECT_NE(run.err.find("no planner answered on domain 60 within 2 s (is tt-planner running?)"), std::string::npos)
      << run.err;
  EXPECT_TRUE(run.out.empty()) << run.out;
}

TEST(TtctlRig, NoRigExitsThreeWithinTheTimeoutAndSaysSo) {
  const auto run = ttctl(61, {"rig", "enable", "--timeout", "1.5"});
  EXPECT_EQ(run.exit_status, 3) << run.err;
  EXPECT_LE(run.elapsed, 1500ms + 2s);
  EXPECT_NE(run.err.find("no rig answered on domain 61 within 1.5 s (is tt-twin or tt-bridge running?)"),
            std::string::npos)
      << run.err;
}

// ----------------------------------------------------------------------------------------------- goals

TEST(TtctlGoal, CircleDefaultsAreThePapersEq31AndAcceptedExitsZero) {
  FakePlanner planner{62, [](const tt::Goal& g) { return std::vector{status_of(g, tt::GOAL_STATE_ACCEPTED)}; }};
  const auto run = ttctl(62, {"goal", "circle", "--timeout", "10"});
  EXPECT_EQ(run.exit_status, 0) << run.err;
  const auto goals = planner.goals();
  ASSERT_EQ(goals.size(), 1U);
  const tt::Goal& goal = goals[0];
  EXPECT_EQ(goal.kind(), tt::GOAL_KIND_CIRCLE_EQ31);
  // Eq. 31 of the paper: centre (0, 0), radii a = 0.2, b = 0.1, height 0.4, period 1 s; three periods.
  EXPECT_EQ(goal.centre_xy(), (std::array<double, 2>{0.0, 0.0}));
  EXPECT_EQ(goal.radii(), (std::array<double, 2>{0.2, 0.1}));
  EXPECT_EQ(goal.height(), 0.4);
  EXPECT_EQ(goal.period(), 1.0);
  EXPECT_EQ(goal.number_of_periods(), 3U);
  EXPECT_EQ(goal.payload_mass(), 0.0);
  EXPECT_TRUE(goal.waypoints().empty());
  EXPECT_EQ(goal.goal_id().rfind("goal-", 0), 0U) << goal.goal_id();
  EXPECT_EQ(goal.header().writer_id(), "ttctl");
  EXPECT_EQ(goal.header().seq(), 1U);
  EXPECT_GT(goal.header().stamp_ns(), 0);
  const auto lines = json_lines(run);
  ASSERT_EQ(lines.size(), 1U) << run.out;
  EXPECT_EQ(lines[0].at("goal_id"), goal.goal_id());
  EXPECT_EQ(lines[0].at("state"), "accepted");
  EXPECT_EQ(lines[0].at("header").at("writer_id"), "fake-planner");
}

TEST(TtctlGoal, RejectedExitsNonZeroWithTheReason) {
  FakePlanner planner{63, [](const tt::Goal& g) {
                        auto s = status_of(g, tt::GOAL_STATE_REJECTED, "outside the workspace: cable slack",
                                                 tt::GOAL_REASON_OUT_OF_WORKSPACE);
                        s.first_failing_time(0.25);
                        return std::vector{s};
                      }};
  const auto run = ttctl(63, {"goal", "circle", "--radii", "0.5,0.5", "--id", "too-big", "--timeout", "10"});
  EXPECT_EQ(run.exit_status, 4) << run.err;
  const auto lines = json_lines(run);
  ASSERT_EQ(lines.size(), 1U) << run.out;
  EXPECT_EQ(lines[0].at("state"), "rejected");
  EXPECT_EQ(lines[0].at("goal_id"), "too-big");
  EXPECT_EQ(lines[0].at("first_failing_time"), 0.25);
  EXPECT_NE(run.err.find("outside the workspace: cable slack"), std::string::npos) << run.err;
  ASSERT_EQ(planner.goals().size(), 1U);
  EXPECT_EQ(planner.goals()[0].radii(), (std::array<double, 2>{0.5, 0.5}));
}

TEST(TtctlGoal, WaitFollowsTheGoalToItsEnd) {
  FakePlanner planner{64, [](const tt::Goal& g) {
                        auto executing = status_of(g, tt::GOAL_STATE_EXECUTING);
                        executing.progress(0.5);
                        const auto end = g.goal_id() == "ok" ? tt::GOAL_STATE_SUCCEEDED : tt::GOAL_STATE_ABORTED;
                        return std::vector{status_of(g, tt::GOAL_STATE_ACCEPTED), executing, status_of(g, end)};
                      }};
  const auto ok = ttctl(64, {"goal", "line", "--wait", "--id", "ok", "--timeout", "10"});
  EXPECT_EQ(ok.exit_status, 0) << ok.err;
  const auto lines = json_lines(ok);
  ASSERT_EQ(lines.size(), 3U) << ok.out;
  EXPECT_EQ(lines[0].at("state"), "accepted");
  EXPECT_EQ(lines[1].at("state"), "executing");
  EXPECT_EQ(lines[1].at("progress"), 0.5);
  EXPECT_EQ(lines[2].at("state"), "succeeded");

  const auto aborted = ttctl(64, {"goal", "line", "--wait", "--id", "bad", "--timeout", "10"});
  EXPECT_EQ(aborted.exit_status, 5) << aborted.err;
  EXPECT_EQ(json_lines(aborted).back().at("state"), "aborted");

  // Without --wait the first answer is enough.
  const auto first = ttctl(64, {"goal", "line", "--id", "ok2", "--timeout", "10"});
  EXPECT_EQ(first.exit_status, 0) << first.err;
  EXPECT_EQ(json_lines(first).size(), 1U) << first.out;

  const auto goals = planner.goals();
  ASSERT_EQ(goals.size(), 3U);
  // Eq. 32 of the paper: a = 0.1 (b unused), height 0.7, period 1 s, centre (0, 0); three periods.
  EXPECT_EQ(goals[0].kind(), tt::GOAL_KIND_LINE_EQ32);
  EXPECT_EQ(goals[0].radii(), (std::array<double, 2>{0.1, 0.0}));
  EXPECT_EQ(goals[0].height(), 0.7);
  EXPECT_EQ(goals[0].period(), 1.0);
  EXPECT_EQ(goals[0].number_of_periods(), 3U);
  EXPECT_EQ(goals[0].centre_xy(), (std::array<double, 2>{0.0, 0.0}));
}

// The planner refuses goals while the loop comes up ("no IK service ready: ..."); --wait-ready sends the goal
// again meanwhile and prints only the answer that counts. Past its bound the last refusal is the answer.
TEST(TtctlGoal, WaitReadySendsTheGoalAgainWhileTheLoopIsNotReady) {
  const std::string not_ready = "no IK service ready: tt-ik is starting (waiting for the rig description)";
  {
    std::atomic<int> seen{0};
    FakePlanner planner{179, [&](const tt::Goal& g) {
                          return std::vector{++seen <= 2 ? status_of(g, tt::GOAL_STATE_REJECTED, not_ready, tt::GOAL_REASON_NO_IK)
                                                         : status_of(g, tt::GOAL_STATE_ACCEPTED)};
                        }};
    const auto run = ttctl(179, {"goal", "hold", "--id", "when-ready", "--wait-ready", "10", "--timeout", "10"});
    EXPECT_EQ(run.exit_status, 0) << run.err;
    const auto lines = json_lines(run);
    ASSERT_EQ(lines.size(), 1U) << run.out;
    EXPECT_EQ(lines[0].at("state"), "accepted");
    EXPECT_EQ(planner.goals().size(), 3U);
    EXPECT_NE(run.err.find("not ready yet: " + not_ready), std::string::npos) << run.err;
  }
  {
    FakePlanner planner{179, [&](const tt::Goal& g) {
                          return std::vector{status_of(g, tt::GOAL_STATE_REJECTED, not_ready, tt::GOAL_REASON_NO_IK)};
                        }};
    const auto run = ttctl(179, {"goal", "hold", "--id", "never-ready", "--wait-ready", "0.5", "--timeout", "10"});
    EXPECT_EQ(run.exit_status, 4) << run.err;
    const auto lines = json_lines(run);
    ASSERT_EQ(lines.size(), 1U) << run.out;
    EXPECT_EQ(lines[0].at("state"), "rejected");
    EXPECT_EQ(lines[0].at("reason"), not_ready);
    EXPECT_GE(planner.goals().size(), 2U);
  }
  {
    // The code decides, not the text: the same words with a code that is not "not ready" are the final answer.
    FakePlanner planner{179, [&](const tt::Goal& g) {
                          return std::vector{status_of(g, tt::GOAL_STATE_REJECTED, not_ready, tt::GOAL_REASON_INVALID_GOAL)};
                        }};
    const auto run = ttctl(179, {"goal", "hold", "--id", "coded", "--wait-ready", "10", "--timeout", "10"});
    EXPECT_EQ(run.exit_status, 4) << run.err;
    EXPECT_EQ(planner.goals().size(), 1U);
    const auto lines = json_lines(run);
    ASSERT_EQ(lines.size(), 1U) << run.out;
    EXPECT_EQ(lines[0].at("reason_code"), "invalid_goal");
  }
  // Without --wait-ready the first refusal is the answer, as before.
  FakePlanner planner{179, [&](const tt::Goal& g) {
                        return std::vector{status_of(g, tt::GOAL_STATE_REJECTED, not_ready, tt::GOAL_REASON_NO_IK)};
                      }};
  const auto run = ttctl(179, {"goal", "hold", "--id", "no-retry", "--timeout", "10"});
  EXPECT_EQ(run.exit_status, 4) << run.err;
  EXPECT_EQ(planner.goals().size(), 1U);
}

TEST(TtctlGoal, MoveToWaypointsAndHoldCarryTheirParameters) {
  FakePlanner planner{65, [](const tt::Goal& g) { return std::vector{status_of(g, tt::GOAL_STATE_ACCEPTED)}; }};
  const auto move = ttctl(65, {"goal", "move-to", "-0.05,0.02,0.45", "--duration", "2.5", "--payload", "0.3",
                               "--id", "m1", "--timeout", "10"});
  EXPECT_EQ(move.exit_status, 0) << move.err;
  const auto pick = ttctl(65, {"goal", "waypoints", "0.1,0,0.5:1.5:0.25", "0,0.1,0.45", "--id", "p1", "--timeout", "10"});
  EXPECT_EQ(pick.exit_status, 0) << pick.err;
  const auto hold = ttctl(65, {"goal", "hold", "--duration", "4", "--id", "h1", "--timeout", "10"});
  EXPECT_EQ(hold.exit_status, 0) << hold.err;

  const auto goals = planner.goals();
  ASSERT_EQ(goals.size(), 3U);
  EXPECT_EQ(goals[0].kind(), tt::GOAL_KIND_MOVE_TO);
  EXPECT_EQ(goals[0].target_base(), (std::array<double, 3>{-0.05, 0.02, 0.45}));
  EXPECT_EQ(goals[0].duration(), 2.5);
  EXPECT_EQ(goals[0].payload_mass(), 0.3);
  EXPECT_EQ(goals[1].kind(), tt::GOAL_KIND_WAYPOINTS);
  ASSERT_EQ(goals[1].waypoints().size(), 2U);
  EXPECT_EQ(goals[1].waypoints()[0].position_base(), (std::array<double, 3>{0.1, 0.0, 0.5}));
  EXPECT_EQ(goals[1].waypoints()[0].segment_duration(), 1.5);
  EXPECT_EQ(goals[1].waypoints()[0].dwell(), 0.25);
  EXPECT_EQ(goals[1].waypoints()[1].position_base(), (std::array<double, 3>{0.0, 0.1, 0.45}));
  EXPECT_EQ(goals[1].waypoints()[1].segment_duration(), 0.0);
  EXPECT_EQ(goals[1].waypoints()[1].dwell(), 0.0);
  EXPECT_EQ(goals[2].kind(), tt::GOAL_KIND_HOLD);
  EXPECT_EQ(goals[2].duration(), 4.0);
  EXPECT_EQ(goals[2].goal_id(), "h1");
}

TEST(TtctlCancel, WaitReportsTheGoalCancelledAndStatusShowsTheHistory) {
  FakePlanner planner{66, [](const tt::Goal& g) {
                        if (g.kind() == tt::GOAL_KIND_CANCEL) return std::vector{status_of(g, tt::GOAL_STATE_CANCELLED)};
                        return std::vector{status_of(g, tt::GOAL_STATE_EXECUTING)};
                      }};
  const auto hold = ttctl(66, {"goal", "hold", "--id", "h1", "--timeout", "10"});
  ASSERT_EQ(hold.exit_status, 0) << hold.err;
  const auto cancel = ttctl(66, {"cancel", "h1", "--wait", "--timeout", "10"});
  EXPECT_EQ(cancel.exit_status, 0) << cancel.err;
  ASSERT_FALSE(json_lines(cancel).empty()) << cancel.out;
  EXPECT_EQ(json_lines(cancel).back().at("state"), "cancelled");
  const auto goals = planner.goals();
  ASSERT_EQ(goals.size(), 2U);
  EXPECT_EQ(goals[1].kind(), tt::GOAL_KIND_CANCEL);
  EXPECT_EQ(goals[1].goal_id(), "h1");

  // Transient-local history: a client that joins later still learns how h1 ended.
  const auto status = ttctl(66, {"status", "--id", "h1", "--timeout", "10"});
  EXPECT_EQ(status.exit_status, 0) << status.err;
  const auto lines = json_lines(status);
  ASSERT_EQ(lines.size(), 1U) << status.out;
  EXPECT_EQ(lines[0].at("state"), "cancelled");
  const auto unknown = ttctl(66, {"status", "--id", "nope", "--timeout", "10"});
  EXPECT_EQ(unknown.exit_status, 4) << unknown.err;

  // Without --wait: done once the planner has the request.
  const auto quick = ttctl(66, {"cancel", "h1", "--timeout", "10"});
  EXPECT_EQ(quick.exit_status, 0) << quick.err;
  EXPECT_EQ(planner.goals().size(), 3U);
}

// ------------------------------------------------------------------------------------------ echo, rig

TEST(TtctlEcho, PrintsExactlyCountRigStatesAsJsonLines) {
  FakeRig rig{67, tt::RIG_MODE_DISABLED};
  const auto run = ttctl(67, {"echo", "tt/rig/state", "--count", "2", "--timeout", "10"});
  EXPECT_EQ(run.exit_status, 0) << run.err;
  const auto lines = json_lines(run);
  ASSERT_EQ(lines.size(), 2U) << run.out;
  for (const json& line : lines) {
    EXPECT_EQ(line.at("mode"), "disabled");
    EXPECT_EQ(line.at("length_measured"), json::parse("[0.5,0.5,0.5]"));
    EXPECT_EQ(line.at("header").at("writer_id"), "fake-rig");
  }
  EXPECT_LT(lines[0].at("header").at("seq").get<std::uint64_t>(), lines[1].at("header").at("seq").get<std::uint64_t>());
}

TEST(TtctlRig, RequestsWaitForTheModeTheyLeadTo) {
  FakeRig rig{68, tt::RIG_MODE_FAULT};
  // Faulted: enable is refused until a reset.
  const auto refused = ttctl(68, {"rig", "enable", "--timeout", "1"});
  EXPECT_EQ(refused.exit_status, 4) << refused.err;
  EXPECT_NE(refused.err.find("did not become enabled"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("fault: command timeout"), std::string::npos) << refused.err;

  const auto reset = ttctl(68, {"rig", "reset", "--reason", "test", "--timeout", "10"});
  EXPECT_EQ(reset.exit_status, 0) << reset.err;
  ASSERT_EQ(json_lines(reset).size(), 1U);
  EXPECT_EQ(json_lines(reset)[0].at("mode"), "disabled");
  const auto enable = ttctl(68, {"rig", "enable", "--timeout", "10"});
  EXPECT_EQ(enable.exit_status, 0) << enable.err;
  EXPECT_EQ(json_lines(enable).at(0).at("mode"), "enabled");
  const auto estop = ttctl(68, {"rig", "estop", "--timeout", "10"});
  EXPECT_EQ(estop.exit_status, 0) << estop.err;
  EXPECT_EQ(json_lines(estop).at(0).at("mode"), "estop");

  const auto controls = rig.controls();
  ASSERT_EQ(controls.size(), 4U);
  EXPECT_EQ(controls[0].request(), tt::RIG_REQUEST_ENABLE);
  EXPECT_EQ(controls[1].request(), tt::RIG_REQUEST_RESET);
  EXPECT_EQ(controls[1].reason(), "test");
  EXPECT_EQ(controls[2].request(), tt::RIG_REQUEST_ENABLE);
  EXPECT_EQ(controls[3].request(), tt::RIG_REQUEST_ESTOP);

  const auto state = ttctl(68, {"rig", "state", "--timeout", "10"});
  EXPECT_EQ(state.exit_status, 0) << state.err;
  const auto lines = json_lines(state);
  ASSERT_EQ(lines.size(), 1U) << state.out;
  EXPECT_EQ(lines[0].at("state").at("mode"), "estop");
  EXPECT_EQ(lines[0].at("description").at("version"), "fake-0");
  EXPECT_EQ(lines[0].at("description").at("backend"), "twin");
}

TEST(TtctlEcho, NoWriterExitsThreeWithinTheTimeout) {
  const auto run = ttctl(69, {"echo", "tt/health", "--timeout", "1"});
  EXPECT_EQ(run.exit_status, 3) << run.err;
  EXPECT_LE(run.elapsed, 1s + 2s);
  EXPECT_NE(run.err.find("no writer of tt/health appeared on domain 69 within 1 s"), std::string::npos) << run.err;
}

}  // namespace
