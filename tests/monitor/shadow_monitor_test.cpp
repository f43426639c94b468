// Shadow mode on the hardware path (issue 14): tt-rig-emulator (hydraulic plant, wall clock) with tt-bridge,
// tt-ik and tt-planner as bridge.json runs them; beside them tt-twin --shadow (the nominal hydraulic model)
// and tt-monitor. The oracle is the emulator itself: it injects each fault at an instant it logs on the wall
// clock, and the test reads the alarms on tt/monitor/alarm.
//  - ShadowMonitorLearning: the monitor learns its thresholds on a healthy run (eq. 31 and eq. 32 at full speed,
//    twice each, rest around them); the file is the fixture the other cases use (CTest FIXTURES_SETUP).
//  - ShadowMonitorHealthy: a healthy run raises no alarm. Label campaign, not in tests/run.sh: the false alarms
//    a loaded host gives are the campaign's figure (bench/monitor/shadow_campaign.sh, bench/RESULTS.md).
//  - ShadowMonitor.<fault>: each fault is detected, on the axis or spring it hit where the residual says so,
//    within its bound; the detection time (from the emulator's fault instant to the alarm's arrival here) is
//    printed.
// Each case its own DDS domain (190..199) and Modbus port (15060..15069); label dds.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include <csignal>

#include "child_process.hpp"
#include "tt/dds/endpoint.hpp"
#include "tt/dds/participant.hpp"
#include "tt/dds/wait_loop.hpp"
#include "tt/monitor/thresholds.hpp"
#include "tt/msgs/AlarmPubSubTypes.h"
#include "tt/msgs/GoalPubSubTypes.h"
#include "tt/msgs/GoalStatusPubSubTypes.h"
#include "tt/msgs/RigControlPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/goal_refusal.hpp"
#include "tt/msgs/topics.hpp"

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using tt::test::ChildProcess;

const std::string kThresholds = std::string(TT_TEST_OUTPUT_DIR) + "/thresholds.json";

std::int64_t wall_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

tt::Goal paper_goal(tt::GoalKind kind, unsigned periods) {
  tt::Goal goal;
  goal.kind(kind);
  goal.period(1.0);
  goal.number_of_periods(periods);
  goal.centre_xy({0.0, 0.0});
  if (kind == tt::GOAL_KIND_CIRCLE_EQ31) {
    goal.radii({0.2, 0.1});
    goal.height(0.4);
  } else {
    goal.radii({0.1, 0.0});
    goal.height(0.7);
  }
  return goal;
}

struct Received {
  tt::Alarm alarm;
  std::int64_t wall_ns;  ///< when it arrived here
};

class ShadowRig {
 public:
  /// The hardware path with its shadow and monitor on `domain`; `faults` are the emulator's --fault specs;
  /// `monitor_mode` is {"--learn", FILE} or {"--thresholds", FILE}.
  ShadowRig(int domain, const std::vector<std::string>& faults, std::vector<std::string> monitor_mode) {
    const std::string port = std::to_string(15060 + domain - 190);
    env_ = {{"TT_DDS_PROFILE_FILE", TT_LOCAL_PROFILE},
            {"TT_DDS_PROFILE", "tt_local"},
            {"TT_DOMAIN_ID", std::to_string(domain)},
            {"TT_TIME_BASE", "wall"},
            {"TT_MECHANISM_FILE", TT_MECHANISM_FILE}};
    participant_ = std::make_unique<tt::dds::Participant>(
        tt::dds::DdsOptions{.profile_file = TT_LOCAL_PROFILE, .profile = "tt_local", .domain_id = domain}, "shadow-test");
    states_.emplace(*participant_, std::string(tt::topics::kRigState));
    predictions_.emplace(*participant_, tt::topics::with_prefix("shadow", tt::topics::kRigState),
                         std::string(tt::topics::kRigState));
    alarms_.emplace(*participant_, std::string(tt::topics::kAlarm));
    statuses_.emplace(*participant_, std::string(tt::topics::kGoalStatus));
    goals_.emplace(*participant_, std::string(tt::topics::kGoal));
    control_.emplace(*participant_, std::string(tt::topics::kRigControl));
    loop_.emplace();
    loop_->on_data(*states_, [this] {
      states_->take_all([this](const tt::RigState& s, const auto&) {
        last_state_ = s;
        ++states_seen_;
      });
    });
    loop_->on_data(*predictions_, [this] {
      predictions_->take_all([this](const tt::RigState&, const auto&) { ++predictions_seen_; });
    });
    loop_->on_data(*alarms_, [this] {
      alarms_->take_all([this](const tt::Alarm& a, const auto&) { alarms.push_back({a, wall_now_ns()}); });
    });
    loop_->on_data(*statuses_, [this] {
      statuses_->take_all([this](const tt::GoalStatus& s, const auto&) {
        if (s.goal_id() != goal_id_) return;
        status_ = s;
        const bool ended = s.state() == tt::GOAL_STATE_SUCCEEDED || s.state() == tt::GOAL_STATE_ABORTED ||
                           s.state() == tt::GOAL_STATE_CANCELLED || s.state() == tt::GOAL_STATE_REJECTED;
        if (s.state() == tt::GOAL_STATE_EXECUTING && !executing_since_ns_) executing_since_ns_ = wall_now_ns();
        if (ended && !ended_ns_) ended_ns_ = wall_now_ns();
      });
    });
    std::vector<std::string> emulator = {TT_RIG_EMULATOR, "--port", port, "--start", "0,0,0.5", "--following-error", "0.05",
                                         "--realtime", "20"};
    for (const std::string& f : faults) emulator.insert(emulator.end(), {"--fault", f});
    emulator_ = spawn("emulator", emulator);
    bridge_ = spawn("bridge", {TT_BRIDGE, "--controller", "127.0.0.1:" + port, "--heartbeat-timeout", "0.25", "--realtime", "10"});
    ik_ = spawn("ik", {TT_IK, "--mode", "dynamic"});
    planner_ = spawn("planner", {TT_PLANNER});
    shadow_ = spawn("shadow", {TT_TWIN, "--shadow", "--topic-prefix", "shadow", "--actuator", "hydraulic"});
    const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::vector<std::string> monitor = {TT_MONITOR, "--residuals", std::string(TT_TEST_OUTPUT_DIR) + "/" + test + "-residuals.csv"};
    monitor.insert(monitor.end(), monitor_mode.begin(), monitor_mode.end());
    monitor_ = spawn("monitor", monitor);
  }

  ~ShadowRig() {
    loop_.reset();
    states_.reset();
    predictions_.reset();
    alarms_.reset();
    statuses_.reset();
    goals_.reset();
    control_.reset();
    participant_.reset();
    for (auto* child : {&monitor_, &shadow_, &planner_, &ik_, &bridge_, &emulator_})
      if (*child) (*child)->stop();
  }

  std::unique_ptr<ChildProcess> spawn(const std::string& what, std::vector<std::string> args) {
    const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    return std::make_unique<ChildProcess>(std::move(args), env_, std::string(TT_TEST_OUTPUT_DIR) + "/" + test + "-" + what + ".log");
  }

  std::string logs() const {
    std::string out;
    const std::pair<const char*, const std::unique_ptr<ChildProcess>*> all[] = {
        {"emulator", &emulator_}, {"bridge", &bridge_}, {"ik", &ik_}, {"planner", &planner_}, {"shadow", &shadow_}, {"monitor", &monitor_}};
    for (const auto& [name, child] : all)
      if (*child) out += std::string("--- ") + name + "\n" + (*child)->output();
    return out;
  }

  void run_for(std::chrono::milliseconds d) { loop_->run_until([] { return false; }, d); }

  /// The rig enabled and the shadow predicting.
  ::testing::AssertionResult enable() {
    if (!control_->wait_for_readers(1, 20s)) return ::testing::AssertionFailure() << "no rig reads tt/rig/control\n" << logs();
    for (int i = 0; i < 40; ++i) {
      tt::RigControl c;
      c.request(tt::RIG_REQUEST_ENABLE);
      c.reason("shadow test");
      control_->write(c);
      if (loop_->run_until([&] { return last_state_ && last_state_->mode() == tt::RIG_MODE_ENABLED; }, 500ms)) break;
    }
    if (!last_state_ || last_state_->mode() != tt::RIG_MODE_ENABLED)
      return ::testing::AssertionFailure() << "the bridge did not enable\n" << logs();
    if (!loop_->run_until([&] { return predictions_seen_ > 100; }, 10s))
      return ::testing::AssertionFailure() << "the shadow does not predict\n" << logs();
    return ::testing::AssertionSuccess();
  }

  /// Sends the goal until the planner takes it, and waits for it to end (or `max`).
  ::testing::AssertionResult run_goal(tt::Goal goal, const std::string& id, std::chrono::seconds max, bool wait_for_end = true) {
    goal_id_ = id;
    goal.goal_id(id);
    if (!goals_->wait_for_readers(1, 20s)) return ::testing::AssertionFailure() << "no planner\n" << logs();
    const auto give_up = Clock::now() + 30s;
    for (;;) {
      status_.reset();
      executing_since_ns_.reset();
      ended_ns_.reset();
      goals_->write(goal);
      if (!loop_->run_until([this] { return status_.has_value(); }, 10s))
        return ::testing::AssertionFailure() << "no answer to the goal\n" << logs();
      if (!tt::msgs::refused_until_ready(*status_)) break;
      if (Clock::now() > give_up) return ::testing::AssertionFailure() << "the loop was not ready: " << status_->reason();
      run_for(200ms);
    }
    if (status_->state() == tt::GOAL_STATE_REJECTED) return ::testing::AssertionFailure() << "rejected: " << status_->reason();
    if (!wait_for_end) return ::testing::AssertionSuccess();
    const bool ended = loop_->run_until(
        [this] {
          return status_ && (status_->state() == tt::GOAL_STATE_SUCCEEDED || status_->state() == tt::GOAL_STATE_ABORTED ||
                             status_->state() == tt::GOAL_STATE_CANCELLED);
        },
        max);
    if (!ended) return ::testing::AssertionFailure() << "the goal did not end in time\n" << logs();
    if (status_->state() != tt::GOAL_STATE_SUCCEEDED)
      return ::testing::AssertionFailure() << "the goal ended " << status_->state() << ": " << status_->reason() << "\n" << logs();
    return ::testing::AssertionSuccess();
  }

  /// The emulator's wall instant of its (only) injected fault, from its log; nullopt before it.
  std::optional<std::int64_t> fault_wall_ns() const {
    static const std::regex re{R"(fault injected at t = [0-9.]+ s \(wall clock ([0-9]+) ns\))"};
    std::smatch m;
    const std::string log = emulator_->output();
    if (!std::regex_search(log, m, re)) return std::nullopt;
    return std::stoll(m[1]);
  }

  void stop_monitor() {
    monitor_->signal(SIGINT);
    monitor_exit_ = monitor_->wait(10s);
  }

  std::vector<Received> alarms;
  std::optional<tt::RigState> last_state_;
  std::optional<tt::GoalStatus> status_;
  std::optional<std::int64_t> executing_since_ns_;  ///< wall clock, when the goal was first reported executing
  std::optional<std::int64_t> ended_ns_;            ///< wall clock, when it first ended
  std::uint64_t states_seen_{0};
  std::uint64_t predictions_seen_{0};
  std::optional<int> monitor_exit_;
  std::unique_ptr<ChildProcess> emulator_, bridge_, ik_, planner_, shadow_, monitor_;

 private:
  std::map<std::string, std::string> env_;
  std::unique_ptr<tt::dds::Participant> participant_;
  std::optional<tt::dds::Reader<tt::RigStatePubSubType>> states_;
  std::optional<tt::dds::Reader<tt::RigStatePubSubType>> predictions_;
  std::optional<tt::dds::Reader<tt::AlarmPubSubType>> alarms_;
  std::optional<tt::dds::Reader<tt::GoalStatusPubSubType>> statuses_;
  std::optional<tt::dds::Writer<tt::GoalPubSubType>> goals_;
  std::optional<tt::dds::Writer<tt::RigControlPubSubType>> control_;
  std::optional<tt::dds::WaitLoop> loop_;
  std::string goal_id_;
};

std::string describe(const std::vector<Received>& alarms) {
  std::string out;
  for (const Received& r : alarms) out += "  " + r.alarm.text() + "\n";
  return out;
}

int raised(const std::vector<Received>& alarms) {
  int n = 0;
  for (const Received& r : alarms) n += r.alarm.state() == tt::ALARM_STATE_RAISED ? 1 : 0;
  return n;
}

TEST(ShadowMonitorLearning, LearnsThresholdsOnAHealthyRunOfThePapersTrajectories) {
  std::filesystem::remove(kThresholds);
  ShadowRig rig(190, {}, {"--learn", kThresholds});  // (and its residuals, for a look: --residuals below)
  ASSERT_TRUE(rig.enable());
  rig.run_for(2s);
  for (const std::string run : {"1", "2"}) {
    ASSERT_TRUE(rig.run_goal(paper_goal(tt::GOAL_KIND_CIRCLE_EQ31, 3), "learn-eq31-" + run, 30s));
    rig.run_for(2s);
    ASSERT_TRUE(rig.run_goal(paper_goal(tt::GOAL_KIND_LINE_EQ32, 3), "learn-eq32-" + run, 30s));
    rig.run_for(2s);
  }
  rig.stop_monitor();
  ASSERT_EQ(rig.monitor_exit_, std::optional<int>(0)) << rig.logs();
  const tt::monitor::Thresholds t = tt::monitor::load_thresholds(kThresholds);
  for (const auto& [what, l] : {std::pair{"moving", &t.learned_moving}, std::pair{"at rest", &t.learned_rest}})
    std::printf("learned %s over %llu pairs (%llu with a dynamic estimate): worst length [%.3g %.3g %.3g] m, force "
                "[%.3g %.3g %.3g] N, centroid %.3g m\n",
                what, static_cast<unsigned long long>(l->samples), static_cast<unsigned long long>(l->position_samples),
                l->worst_length[0], l->worst_length[1], l->worst_length[2], l->worst_force[0], l->worst_force[1],
                l->worst_force[2], l->worst_position);
  // Every measurement of the run has its prediction (a few at the start and the end excepted).
  const std::uint64_t pairs = t.learned_moving.samples + t.learned_rest.samples;
  EXPECT_GT(static_cast<double>(pairs), 0.95 * static_cast<double>(rig.states_seen_)) << rig.states_seen_ << " states";
  EXPECT_GE(t.learned_rest.samples, tt::monitor::kMinimumLearningSamples) << "rest before and after the goals";
}

class ShadowMonitor : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(std::filesystem::exists(kThresholds)) << "the learning case makes " << kThresholds;
  }
};

class ShadowMonitorHealthy : public ShadowMonitor {};

TEST_F(ShadowMonitorHealthy, RunsOfThePapersTrajectoriesRaiseNoAlarm) {
  ShadowRig rig(191, {}, {"--thresholds", kThresholds});
  ASSERT_TRUE(rig.enable());
  rig.run_for(1s);
  ASSERT_TRUE(rig.run_goal(paper_goal(tt::GOAL_KIND_CIRCLE_EQ31, 3), "healthy-eq31", 30s));
  ASSERT_TRUE(rig.run_goal(paper_goal(tt::GOAL_KIND_LINE_EQ32, 3), "healthy-eq32", 30s));
  rig.run_for(1s);
  EXPECT_GT(rig.predictions_seen_, 2000U);
  EXPECT_EQ(raised(rig.alarms), 0) << describe(rig.alarms);
}

struct FaultCase {
  std::string spec;         ///< the emulator's --fault
  bool moving;              ///< an eq. 31 goal runs when it comes
  double bound_s;           ///< detection within
  std::optional<tt::AlarmKind> kind;  ///< the first alarm's kind (nullopt: any)
  int member;               ///< and member (-2: any)
};

// Detection of one fault: the emulator injects it 6 s after its start (the rig enabled at rest by then, or
// 2 s into a goal of 10 periods of eq. 31); the first raised alarm after it must come within the bound.
void expect_detected(int domain, const FaultCase& c) {
  ShadowRig rig(domain, {c.spec}, {"--thresholds", kThresholds});
  ASSERT_TRUE(rig.enable());
  if (c.moving) {
    ASSERT_TRUE(rig.run_goal(paper_goal(tt::GOAL_KIND_CIRCLE_EQ31, 10), "fault-goal", 30s, false));
  }
  const bool injected = [&] {
    for (int i = 0; i < 150; ++i) {
      if (rig.fault_wall_ns()) return true;
      rig.run_for(100ms);
    }
    return false;
  }();
  ASSERT_TRUE(injected) << "the emulator did not inject " << c.spec << "\n" << rig.logs();
  const std::int64_t fault_ns = *rig.fault_wall_ns();
  if (c.moving) {
    // Running at the fault: executing before it, not ended before it (the fault itself may end it since).
    ASSERT_TRUE(rig.executing_since_ns_ && *rig.executing_since_ns_ < fault_ns && (!rig.ended_ns_ || *rig.ended_ns_ > fault_ns))
        << "the goal was not running at the fault (setup too slow?)\n" << rig.logs();
  }
  const auto first_after = [&]() -> const Received* {
    for (const Received& r : rig.alarms)
      if (r.alarm.state() == tt::ALARM_STATE_RAISED && r.alarm.header().stamp_ns() >= fault_ns) return &r;
    return nullptr;
  };
  for (int i = 0; i < 30 && !first_after(); ++i) rig.run_for(100ms);
  const Received* first = first_after();
  ASSERT_NE(first, nullptr) << c.spec << " not detected in 3 s; alarms:\n" << describe(rig.alarms) << rig.logs();
  const double detection = static_cast<double>(first->wall_ns - fault_ns) * 1e-9;
  const double since = static_cast<double>(first->alarm.since_ns() - fault_ns) * 1e-9;
  std::printf("%s (%s): detected after %.1f ms (residual over its threshold %.1f ms after the fault): %s\n", c.spec.c_str(),
              c.moving ? "moving" : "at rest", detection * 1e3, since * 1e3, first->alarm.text().c_str());
  // Alarms before the fault are false alarms: counted here, judged by the campaign (the healthy case).
  int before = 0;
  for (const Received& r : rig.alarms)
    before += r.alarm.state() == tt::ALARM_STATE_RAISED && r.alarm.since_ns() < fault_ns ? 1 : 0;
  if (before > 0) std::printf("  %d false alarms before the fault\n", before);
  EXPECT_LT(detection, c.bound_s) << first->alarm.text();
  if (c.kind) {
    EXPECT_EQ(first->alarm.kind(), *c.kind) << first->alarm.text();
  }
  if (c.member >= -1) {
    EXPECT_EQ(first->alarm.member(), c.member) << first->alarm.text();
  }
}

TEST_F(ShadowMonitor, ABrokenSpringAtRestIsDetectedWithin50ms) {
  expect_detected(192, {"break:0@6", false, 0.05, std::nullopt, -2});
}
TEST_F(ShadowMonitor, ABrokenSpringWhileMovingIsDetectedWithin50ms) {
  expect_detected(193, {"break:1@6", true, 0.05, std::nullopt, -2});
}
TEST_F(ShadowMonitor, AStuckValveWhileMovingIsDetectedOnItsAxisWithin50ms) {
  expect_detected(194, {"stick:2@6", true, 0.05, std::nullopt, 2});
}
TEST_F(ShadowMonitor, ASpringLosing20PercentWhileMovingIsDetectedWithinHalfASecond) {
  expect_detected(195, {"weaken:0:0.2@6", true, 0.5, std::nullopt, -2});
}

TEST_F(ShadowMonitor, AnAddedPayloadWhileMovingIsDetectedWithinOneSecond) {
  expect_detected(196, {"payload:2@6", true, 1.0, std::nullopt, -2});
}
TEST_F(ShadowMonitor, AGrowingLeakAtRestIsDetectedOnItsAxisWithinOneSecond) {
  expect_detected(197, {"leak:0:1e-10@6", false, 1.0, std::nullopt, 0});
}
TEST_F(ShadowMonitor, ADriftingTransducerAtRestIsDetectedWithinOneSecond) {
  expect_detected(198, {"drift:1:0.01@6", false, 1.0, std::nullopt, 1});
}

}  // namespace
