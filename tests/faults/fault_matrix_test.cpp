// The fault matrix (issue 12 item 7) for the loop's own processes: tt-planner, tt-ik and tt-twin, each
// SIGKILLed mid-goal and SIGSTOPped for 1 s mid-goal, in the main job's loop (sim time, servo twin, dynamic
// IK, the deployment's timeouts: the twin's 0.2 s command timeout, the planner's 0.5 s rig timeout, tt-ik's
// Health lease); and on the hardware path (bridge.json's processes, wall time), tt-bridge and
// tt-rig-emulator the same way. The oracle is what the rig and the planner say on the topics, read by the test:
//  - the rig ends faulted (or holding: a rig that holds after a stream ends at rest), never moving on;
//  - no command is applied after the rig reported the fault (RigState.last_command_seq stands still);
//  - the planner aborts the goal, with a reason (when the planner itself is the one that is gone, the rig alone
//    must catch it);
//  - the detection times (fault to the rig's fault, fault to the planner's abort) are measured and printed;
//  - then the operator's way back works: what was killed is started again, the rig reset and enabled, and the
//    eq. 31 circle succeeds again (the planner would refuse it, rig_moving, while a platform the fault caught
//    mid-motion still swings; the sim-time twin lets it settle as it faults). The time to acceptance is printed;
//  - with tt-bridge gone, the emulated controller's host watchdog must stop the plant: its truth
//    (tt/twin/truth, the test rig's) shows the actuators at rest.
// Each case its own DDS domain, 210..219, the bridge's on Modbus ports 15050..15053 (label dds).

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <csignal>

#include "child_process.hpp"
#include "external_cause.hpp"
#include "tt/dds/endpoint.hpp"
#include "tt/dds/participant.hpp"
#include "tt/dds/wait_loop.hpp"
#include "tt/msgs/GoalPubSubTypes.h"
#include "tt/msgs/GoalStatusPubSubTypes.h"
#include "tt/msgs/RigControlPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/TwinTruthPubSubTypes.h"
#include "tt/msgs/goal_refusal.hpp"
#include "tt/msgs/topics.hpp"

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using tt::test::ChildProcess;

enum class Rig { twin, bridge };
enum class Victim { planner, ik, twin, bridge, emulator };
enum class Fault { kill, stop_1s };

const char* name(Victim v) {
  switch (v) {
    case Victim::planner: return "tt-planner";
    case Victim::ik: return "tt-ik";
    case Victim::twin: return "tt-twin";
    case Victim::bridge: return "tt-bridge";
    case Victim::emulator: return "tt-rig-emulator";
  }
  return "?";
}
const char* name(Fault f) { return f == Fault::kill ? "SIGKILL" : "SIGSTOP 1 s"; }

double seconds_since(Clock::time_point t0, Clock::time_point t) { return std::chrono::duration<double>(t - t0).count(); }

// The paper's eq. 31 circle (1 Hz, radii 0.2 and 0.1 m, height 0.4 m) for `periods` periods.
tt::Goal eq31(unsigned periods) {
  tt::Goal goal;
  goal.kind(tt::GOAL_KIND_CIRCLE_EQ31);
  goal.radii({0.2, 0.1});
  goal.height(0.4);
  goal.period(1.0);
  goal.number_of_periods(periods);
  goal.centre_xy({0.0, 0.0});
  return goal;
}

class FaultMatrix : public ::testing::Test {
 protected:
  void start(int domain, Rig rig) {
    modbus_port_ = 15050 + (domain - 216);
    env_ = {{"TT_DDS_PROFILE_FILE", TT_LOCAL_PROFILE},
            {"TT_DDS_PROFILE", "tt_local"},
            {"TT_DOMAIN_ID", std::to_string(domain)},
            {"TT_TIME_BASE", rig == Rig::twin ? "sim" : "wall"},
            {"TT_MECHANISM_FILE", TT_MECHANISM_FILE}};
    participant_ = std::make_unique<tt::dds::Participant>(
        tt::dds::DdsOptions{.profile_file = TT_LOCAL_PROFILE, .profile = "tt_local", .domain_id = domain},
        "fault-matrix-test");
    states_.emplace(*participant_, std::string(tt::topics::kRigState));
    statuses_.emplace(*participant_, std::string(tt::topics::kGoalStatus));
    goals_.emplace(*participant_, std::string(tt::topics::kGoal));
    control_.emplace(*participant_, std::string(tt::topics::kRigControl));
    truths_.emplace(*participant_, std::string(tt::topics::kTwinTruth));
    loop_.emplace();
    loop_->on_data(*states_, [this] {
      states_->take_all([this](const tt::RigState& s, const auto&) {
        const auto now = Clock::now();
        if (s.mode() == tt::RIG_MODE_FAULT && !fault_seen_) {
          fault_seen_ = now;
          fault_text_ = s.fault_text();
          seq_at_fault_ = s.last_command_seq();
        }
        if (fault_seen_ && s.last_command_seq() != seq_at_fault_) applied_after_fault_ = true;
        last_state_ = s;
        last_state_at_ = now;
      });
    });
    loop_->on_data(*truths_, [this] {
      truths_->take_all([this](const tt::TwinTruth& t, const auto&) { last_truth_ = t; });
    });
    loop_->on_data(*statuses_, [this] {
      statuses_->take_all([this](const tt::GoalStatus& s, const auto&) {
        if (s.goal_id() != goal_id_) return;
        status_ = s;
        if (s.state() == tt::GOAL_STATE_ABORTED && !aborted_at_) aborted_at_ = Clock::now();
      });
    });
    // The deployments' processes with their options (main-job.json, bridge.json); the rig starts enabled.
    if (rig == Rig::twin) {
      respawn(Victim::twin);
    } else {
      for (Victim v : {Victim::emulator, Victim::bridge}) respawn(v);
    }
    for (Victim v : {Victim::ik, Victim::planner}) respawn(v);
    if (rig == Rig::bridge) {
      ASSERT_TRUE(until_mode(tt::RIG_REQUEST_ENABLE, tt::RIG_MODE_ENABLED)) << "the bridge did not enable\n" << logs();
    }
  }

  void respawn(Victim v) {
    const std::string again = process_(v) ? "-restarted" : "";
    const std::string port = std::to_string(modbus_port_);
    switch (v) {
      case Victim::twin:
        twin_ = spawn("twin" + again, {TT_TWIN, "--actuator", "servo", "--start", "0,0,0.5", "--enabled"});
        break;
      case Victim::ik: ik_ = spawn("ik" + again, {TT_IK, "--mode", "dynamic"}); break;
      case Victim::planner: planner_ = spawn("planner" + again, {TT_PLANNER}); break;
      case Victim::emulator:
        emulator_ = spawn("emulator" + again, {TT_RIG_EMULATOR, "--port", port, "--start", "0,0,0.5",
                                               "--following-error", "0.05", "--realtime", "20"});
        break;
      case Victim::bridge:
        bridge_ = spawn("bridge" + again, {TT_BRIDGE, "--controller", "127.0.0.1:" + port, "--heartbeat-timeout",
                                           "0.25", "--realtime", "10"});
        break;
    }
  }

  void request(tt::RigRequest r, const char* why) {
    tt::RigControl c;
    c.request(r);
    c.reason(why);
    c.header().writer_id("fault-matrix-test");
    control_->write(c);
  }

  // A restarted process is found by discovery a moment later, and until then what is written to it goes to
  // the dead one's stale match: the request is sent again until the rig's state shows it (requests are
  // idempotent).
  bool until_mode(tt::RigRequest r, tt::RigMode mode) {
    if (!control_->wait_for_readers(1, 20s)) return false;
    for (int i = 0; i < 40; ++i) {
      request(r, "fault matrix");
      if (loop_->run_until([&] { return last_state_ && last_state_->mode() == mode; }, 500ms)) return true;
    }
    return false;
  }

  std::vector<ChildProcess*> processes() {
    std::vector<ChildProcess*> all;
    for (auto* child : {&planner_, &ik_, &twin_, &bridge_, &emulator_})
      if (*child) all.push_back(child->get());
    return all;
  }

  std::unique_ptr<ChildProcess> spawn(const std::string& what, std::vector<std::string> args) {
    const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    return std::make_unique<ChildProcess>(std::move(args), env_,
                                          std::string(TT_TEST_OUTPUT_DIR) + "/" + test + "-" + what + ".log");
  }

  void TearDown() override { stop_all(); }

  void stop_all() {
    for (ChildProcess* child : processes()) child->signal(SIGCONT);
    loop_.reset();
    states_.reset();
    statuses_.reset();
    goals_.reset();
    control_.reset();
    truths_.reset();
    participant_.reset();
    for (ChildProcess* child : processes()) child->stop();
    planner_.reset();
    ik_.reset();
    twin_.reset();
    bridge_.reset();
    emulator_.reset();
    last_truth_.reset();
    status_.reset();
    last_state_.reset();
    last_state_at_.reset();
    fault_seen_.reset();
    aborted_at_.reset();
    fault_text_.clear();
    seq_at_fault_ = 0;
    applied_after_fault_ = false;
  }

  std::unique_ptr<ChildProcess>& process_(Victim v) {
    switch (v) {
      case Victim::planner: return planner_;
      case Victim::ik: return ik_;
      case Victim::twin: return twin_;
      case Victim::bridge: return bridge_;
      case Victim::emulator: return emulator_;
    }
    return twin_;
  }
  ChildProcess& process(Victim v) { return *process_(v); }

  std::string logs() {
    std::string out;
    for (Victim v : {Victim::planner, Victim::ik, Victim::twin, Victim::bridge, Victim::emulator})
      if (process_(v)) out += std::string("--- ") + name(v) + "\n" + process_(v)->output();
    return out;
  }

  /// Sends the eq. 31 circle (30 periods: longer than any case) until the planner takes it, and runs it to
  /// mid-goal. `early` says why not when the goal ended or the rig faulted before that.
  void start_goal(std::string& early) {
    tt::Goal goal = eq31(30);
    goal_id_ = "fault-matrix-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name());
    goal.goal_id(goal_id_);
    ASSERT_TRUE(goals_->wait_for_readers(1, 20s)) << logs();
    const auto give_up = Clock::now() + 30s;
    for (;;) {
      status_.reset();
      goals_->write(goal);
      ASSERT_TRUE(loop_->run_until([this] { return status_.has_value(); }, 10s)) << "no answer to the goal\n" << logs();
      if (!tt::msgs::refused_until_ready(*status_)) break;
      ASSERT_LT(Clock::now(), give_up) << "the loop was not ready: " << status_->reason() << "\n" << logs();
      loop_->run_until([] { return false; }, 200ms);
    }
    ASSERT_NE(status_->state(), tt::GOAL_STATE_REJECTED) << status_->reason();
    // Mid-goal at full speed: a tenth of the goal is past its lead-in and phase ramp (about 3 of its 30 periods).
    const bool mid_goal = loop_->run_until(
        [this] {
          return fault_seen_ || (status_ && status_->state() != tt::GOAL_STATE_EXECUTING &&
                                 status_->state() != tt::GOAL_STATE_ACCEPTED) ||
                 (status_ && status_->state() == tt::GOAL_STATE_EXECUTING && status_->progress() >= 0.1);
        },
        30s);
    if (fault_seen_) {
      early = "the rig faulted (" + fault_text_ + ")";
      return;
    }
    ASSERT_TRUE(mid_goal) << "the goal did not get a tenth of the way in 30 s\n" << logs();
    if (status_->state() != tt::GOAL_STATE_EXECUTING) {
      early = "the goal ended (" + status_->reason() + ")";
      return;
    }
    ASSERT_TRUE(last_state_ && last_state_->mode() == tt::RIG_MODE_ENABLED);
  }

  void run_case(int domain, Victim victim, Fault fault) {
    const Rig rig = victim == Victim::bridge || victim == Victim::emulator ? Rig::bridge : Rig::twin;
    // The loop must be mid-goal and sound when the fault is injected. Ending or faulting before that fails the
    // test, unless the test saw a cause outside the project meanwhile: the kernel dropped UDP datagrams, or one
    // of the processes waited longer than the rig's command timeout (0.2 s) for a CPU. Then, once, the case is
    // run again, saying so (`RETRY:`).
    for (int attempt = 1;; ++attempt) {
      ASSERT_NO_FATAL_FAILURE(start(domain, rig));
      std::vector<pid_t> pids{::getpid()};
      for (ChildProcess* child : processes()) pids.push_back(child->pid());
      const tt::test::ExternalCause cause(pids);
      std::string early;
      ASSERT_NO_FATAL_FAILURE(start_goal(early));
      if (early.empty()) break;
      const std::string evidence = cause.evidence(0.2);
      ASSERT_FALSE(evidence.empty() || attempt == 2)
          << early << " before the fault was injected, and no cause outside the project was seen"
          << (evidence.empty() ? "" : " (second attempt)") << ": " << evidence << "\n" << logs();
      std::printf("RETRY: %s before the fault was injected: %s\n", early.c_str(), evidence.c_str());
      stop_all();
    }
    const auto injected = Clock::now();
    ChildProcess& p = process(victim);
    if (fault == Fault::kill) {
      p.signal(SIGKILL);
    } else {
      p.signal(SIGSTOP);
      loop_->run_until([] { return false; }, 1s);
      p.signal(SIGCONT);
    }
    // Long enough for every timeout on the way (rig 0.2 s, planner 0.5 s, tt-ik's Health 3 x 2 s) and then some.
    const bool planner_gone = victim == Victim::planner && fault == Fault::kill;
    const bool rig_gone = (victim == Victim::twin || victim == Victim::bridge) && fault == Fault::kill;
    loop_->run_until([&] { return (planner_gone || aborted_at_) && (rig_gone || fault_seen_); }, 10s);
    // Anything the rig applies or moves on late shows in the next second.
    const std::optional<tt::RigState> settled = last_state_;
    loop_->run_until([] { return false; }, 1s);

    const double rig_s = fault_seen_ ? seconds_since(injected, *fault_seen_) : -1.0;
    const double abort_s = aborted_at_ ? seconds_since(injected, *aborted_at_) : -1.0;
    std::printf("FAULT MATRIX: %s %s mid-goal: rig fault after %.3f s (%s), planner abort after %.3f s (%s)\n",
                name(victim), name(fault), rig_s, fault_seen_ ? fault_text_.c_str() : "none",
                abort_s, aborted_at_ ? status_->reason().c_str() : "none");
    RecordProperty("rig_fault_s", std::to_string(rig_s));
    RecordProperty("planner_abort_s", std::to_string(abort_s));

    if (!planner_gone) {
      ASSERT_TRUE(aborted_at_) << "the planner did not abort the goal (last: "
                               << (status_ ? std::to_string(static_cast<int>(status_->state())) : "none") << ")\n"
                               << logs();
      EXPECT_FALSE(status_->reason().empty());
      // The abort says why as a code a client can act on: the rig left ENABLED or went silent, or tt-ik is gone.
      const tt::GoalReason code = status_->reason_code();
      EXPECT_TRUE(code == tt::GOAL_REASON_RIG_FAULT || code == tt::GOAL_REASON_RIG_SILENT ||
                  code == tt::GOAL_REASON_IK_LOST || code == tt::GOAL_REASON_LOOP_STALLED)
          << static_cast<int>(code) << ": " << status_->reason();
    }
    if (!rig_gone) {
      ASSERT_TRUE(last_state_) << logs();
      // The rig's state keeps coming (the twin answers at least its heartbeat) and it stands: faulted, or
      // holding still.
      EXPECT_LT(seconds_since(*last_state_at_, Clock::now()), 0.5) << "the rig went silent\n" << logs();
      // Holding: over that last second neither a new command nor a change of length (the twin's clock stands
      // still in sim time while no command comes, so a held rig's state does not change).
      const bool faulted = last_state_->mode() == tt::RIG_MODE_FAULT;
      ASSERT_TRUE(settled);
      double moved = 0.0;
      for (int i = 0; i < 3; ++i)
        moved = std::max(moved, std::abs(last_state_->length_measured()[i] - settled->length_measured()[i]));
      const bool held = last_state_->last_command_seq() == settled->last_command_seq() && moved < 1e-9;
      EXPECT_TRUE(faulted || held) << "the rig neither faulted nor holds: mode " << static_cast<int>(last_state_->mode())
                                   << ", moved " << moved << " m in the last second\n"
                                   << logs();
      EXPECT_FALSE(applied_after_fault_) << "a command was applied after the fault (seq " << seq_at_fault_ << " -> "
                                         << last_state_->last_command_seq() << ")";
    }
    if (planner_gone) {
      ASSERT_TRUE(fault_seen_) << "with the planner gone the rig must catch the stopped stream\n" << logs();
    }
    if (victim == Victim::bridge) {
      // Nothing drives the controller any more (killed) or for a second (stopped): its host watchdog (0.1 s)
      // must have held the axes. The test rig's truth says whether the actuators stand.
      ASSERT_TRUE(last_truth_) << "no truth from the emulator\n" << logs();
      double rate = 0.0;
      for (double r : last_truth_->actuator_length_rate()) rate = std::max(rate, std::abs(r));
      std::printf("FAULT MATRIX: %s %s: the plant's fastest actuator %.2g m/s afterwards\n", name(victim), name(fault), rate);
      EXPECT_LT(rate, 0.01) << "the controller kept moving the plant without its host\n" << logs();
    }
    ASSERT_NO_FATAL_FAILURE(recover(victim, fault));
  }

  // The operator's way back after the fault.
  void recover(Victim victim, Fault fault) {
    const auto t0 = Clock::now();
    if (fault == Fault::kill) respawn(victim);
    ASSERT_TRUE(until_mode(tt::RIG_REQUEST_RESET, tt::RIG_MODE_DISABLED)) << "the rig did not reset\n" << logs();
    ASSERT_TRUE(until_mode(tt::RIG_REQUEST_ENABLE, tt::RIG_MODE_ENABLED)) << "the rig did not enable\n" << logs();

    tt::Goal goal = eq31(2);
    // A platform a stopped stream caught at full speed settles over tens of seconds (the sim-time twin at once,
    // the emulator in wall time): 60 s is several times what it took here.
    const auto give_up = Clock::now() + 60s;
    std::optional<Clock::time_point> first_moving;
    for (int sent = 1;; ++sent) {
      // A new id for every send: an answer to an earlier one (the restarted planner not yet matched) is not
      // taken for this one's.
      goal_id_ = "fault-matrix-recovery-" + std::to_string(sent) + "-" +
                 ::testing::UnitTest::GetInstance()->current_test_info()->name();
      goal.goal_id(goal_id_);
      status_.reset();
      goals_->write(goal);
      if (!loop_->run_until([this] { return status_.has_value(); }, 2s)) {
        ASSERT_LT(Clock::now(), give_up) << "no answer to the goal\n" << logs();
        continue;
      }
      if (!tt::msgs::refused_until_ready(*status_)) break;
      if (status_->reason_code() == tt::GOAL_REASON_RIG_MOVING && !first_moving) first_moving = Clock::now();
      ASSERT_LT(Clock::now(), give_up) << "the loop was not ready again: " << status_->reason() << "\n" << logs();
      loop_->run_until([] { return false; }, 200ms);
    }
    const auto accepted = Clock::now();
    ASSERT_NE(status_->state(), tt::GOAL_STATE_REJECTED) << status_->reason() << "\n" << logs();
    ASSERT_TRUE(loop_->run_until(
        [this] {
          return status_->state() != tt::GOAL_STATE_EXECUTING && status_->state() != tt::GOAL_STATE_ACCEPTED;
        },
        60s))
        << "the goal after the recovery did not end\n" << logs();
    std::printf("FAULT MATRIX: %s %s: recovered, goal accepted %.1f s after the recovery began (%.1f s refused as "
                "rig_moving), eq. 31 %s%s%s\n",
                name(victim), name(fault), seconds_since(t0, accepted),
                first_moving ? seconds_since(*first_moving, accepted) : 0.0,
                status_->state() == tt::GOAL_STATE_SUCCEEDED ? "succeeded" : "did not succeed",
                status_->reason().empty() ? "" : ": ", status_->reason().c_str());
    EXPECT_EQ(status_->state(), tt::GOAL_STATE_SUCCEEDED) << status_->reason() << "\n" << logs();
    // The sim-time twin settles the held plant as it faults: the planner must not have refused for motion.
    // (The emulator's plant settles in wall time; its rows wait for it.)
    if (victim != Victim::bridge && victim != Victim::emulator) {
      EXPECT_FALSE(first_moving) << "the planner refused the goal as rig_moving after the twin's fault";
    }
  }

  std::map<std::string, std::string> env_;
  std::unique_ptr<ChildProcess> twin_, ik_, planner_, bridge_, emulator_;
  int modbus_port_{0};
  std::unique_ptr<tt::dds::Participant> participant_;
  std::optional<tt::dds::Reader<tt::RigStatePubSubType>> states_;
  std::optional<tt::dds::Reader<tt::GoalStatusPubSubType>> statuses_;
  std::optional<tt::dds::Writer<tt::GoalPubSubType>> goals_;
  std::optional<tt::dds::Writer<tt::RigControlPubSubType>> control_;
  std::optional<tt::dds::Reader<tt::TwinTruthPubSubType>> truths_;
  std::optional<tt::TwinTruth> last_truth_;
  std::optional<tt::dds::WaitLoop> loop_;
  std::string goal_id_;
  std::optional<tt::GoalStatus> status_;
  std::optional<tt::RigState> last_state_;
  std::optional<Clock::time_point> last_state_at_, fault_seen_, aborted_at_;
  std::string fault_text_;
  std::uint64_t seq_at_fault_{0};
  bool applied_after_fault_{false};
};

TEST_F(FaultMatrix, PlannerKilledMidGoal) { run_case(210, Victim::planner, Fault::kill); }
TEST_F(FaultMatrix, PlannerStoppedOneSecondMidGoal) { run_case(211, Victim::planner, Fault::stop_1s); }
TEST_F(FaultMatrix, IkKilledMidGoal) { run_case(212, Victim::ik, Fault::kill); }
TEST_F(FaultMatrix, IkStoppedOneSecondMidGoal) { run_case(213, Victim::ik, Fault::stop_1s); }
TEST_F(FaultMatrix, TwinKilledMidGoal) { run_case(214, Victim::twin, Fault::kill); }
TEST_F(FaultMatrix, TwinStoppedOneSecondMidGoal) { run_case(215, Victim::twin, Fault::stop_1s); }
TEST_F(FaultMatrix, BridgeKilledMidGoal) { run_case(216, Victim::bridge, Fault::kill); }
TEST_F(FaultMatrix, BridgeStoppedOneSecondMidGoal) { run_case(217, Victim::bridge, Fault::stop_1s); }
TEST_F(FaultMatrix, EmulatorKilledMidGoal) { run_case(218, Victim::emulator, Fault::kill); }
// The emulator's plant, frozen by SIGSTOP, swings on after SIGCONT, while the bridge's estimator restarts after
// the gap and reports the quasi-static pose (velocity 0 by construction) until it converges: the planner must
// not read that as rest, or the recovery goal starts on a swinging platform (and aborts on a force mismatch).
TEST_F(FaultMatrix, EmulatorStoppedOneSecondMidGoal) { run_case(219, Victim::emulator, Fault::stop_1s); }

}  // namespace
