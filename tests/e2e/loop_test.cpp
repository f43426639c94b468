// The control loop through the real processes (tt-planner, tt-ik, tt-twin) over the `local` profile in sim
// time, each test in a DDS domain of its own: a goal outside the workspace is refused before any setpoint, a
// dead IK service makes the rig hold and fault and the planner abort, and after a restart and a reset a new goal
// succeeds.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>

#include "child_process.hpp"
#include "tt/dds/endpoint.hpp"
#include "tt/dds/participant.hpp"
#include "tt/dds/wait_loop.hpp"
#include "tt/msgs/ActuatorCommandPubSubTypes.h"
#include "tt/msgs/GoalPubSubTypes.h"
#include "tt/msgs/GoalStatusPubSubTypes.h"
#include "tt/msgs/RigControlPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/SetpointPubSubTypes.h"
#include "tt/msgs/topics.hpp"

namespace {

using namespace std::chrono_literals;
using tt::test::ChildProcess;

class ControlLoop : public ::testing::Test {
 protected:
  void start(int domain_id) {
    domain_ = domain_id;
    env_ = {{"TT_DDS_PROFILE_FILE", TT_LOCAL_PROFILE},
            {"TT_DDS_PROFILE", "tt_local"},
            {"TT_DOMAIN_ID", std::to_string(domain_id)},
            {"TT_TIME_BASE", "sim"},
            {"TT_MECHANISM_FILE", TT_MECHANISM_FILE}};
    twin_ = spawn("twin", {TT_TWIN, "--actuator", "servo", "--start", "0,0,0.5", "--command-timeout", "0.3"});
    ik_ = spawn("ik", {TT_IK});
    planner_ = spawn("planner", {TT_PLANNER, "--rig-timeout", "0.6"});

    tt::dds::DdsOptions options;
    options.profile_file = TT_LOCAL_PROFILE;
    options.domain_id = domain_id;
    participant_ = std::make_unique<tt::dds::Participant>(options, "loop-test");
    goals_.emplace(*participant_, std::string(tt::topics::kGoal));
    control_.emplace(*participant_, std::string(tt::topics::kRigControl));
    statuses_.emplace(*participant_, std::string(tt::topics::kGoalStatus));
    states_.emplace(*participant_, std::string(tt::topics::kRigState));
    setpoints_.emplace(*participant_, std::string(tt::topics::kSetpoint));
    commands_.emplace(*participant_, std::string(tt::topics::kActuatorCommand));
    loop_.emplace();
    loop_->on_data(*statuses_, [this] {
      statuses_->take_all([this](const tt::GoalStatus& s, const auto&) {
        if (s.goal_id() == goal_id_) last_status_ = s;
      });
    });
    loop_->on_data(*states_, [this] { states_->take_all([this](const tt::RigState& s, const auto&) { state_ = s; }); });
    loop_->on_data(*setpoints_, [this] {
      setpoints_->take_all([this](const tt::Setpoint& s, const auto&) {
        if (s.goal_id() == goal_id_) ++setpoints_seen_;
      });
    });
    loop_->on_data(*commands_, [this] { commands_->take_all([this](const tt::ActuatorCommand&, const auto&) { ++commands_seen_; }); });
    ASSERT_TRUE(loop_->run_until([this] { return state_.has_value(); }, 20s)) << "the twin never published a state";
    ASSERT_TRUE(goals_->wait_for_readers(1, 10000ms)) << "no planner";
  }

  std::unique_ptr<ChildProcess> spawn(const std::string& name, std::vector<std::string> args) {
    const std::string log = std::string(TT_TEST_OUTPUT_DIR) + "/" + test_name() + "-" + name + ".log";
    return std::make_unique<ChildProcess>(std::move(args), env_, log);
  }

  static std::string test_name() { return ::testing::UnitTest::GetInstance()->current_test_info()->name(); }

  bool request(tt::RigRequest request, tt::RigMode expected) {
    tt::RigControl c;
    c.request(request);
    c.reason("loop-test");
    control_->wait_for_readers(1, 5000ms);
    control_->write(c);
    return loop_->run_until([&] { return state_ && state_->mode() == expected; }, 10s);
  }

  // Processes started together: the planner refuses goals ("no rig ...", "no IK service ready: ...") until it
  // has heard from the rig and tt-ik reports RUNNING, and a goal sent right after our enable can reach it
  // before the rig's enabled state ("the rig is disabled").
  void send_goal(tt::Goal goal, bool retry_disabled = true) {
    goal_id_ = goal.goal_id();
    setpoints_seen_ = 0;
    // Not rig_moving: the sim-time twin settles a held plant as it faults, so a goal after the reset must be
    // accepted at once; a refusal for motion fails here instead of being sent again.
    const auto give_up = std::chrono::steady_clock::now() + 10s;
    while (std::chrono::steady_clock::now() < give_up) {
      last_status_.reset();
      goals_->write(goal);
      if (!loop_->run_until([this] { return last_status_.has_value(); }, 5s)) return;
      const tt::GoalReason why = last_status_->reason_code();
      const bool not_ready = why == tt::GOAL_REASON_NO_RIG || why == tt::GOAL_REASON_NO_IK ||
                             (retry_disabled && why == tt::GOAL_REASON_RIG_DISABLED);
      if (last_status_->state() != tt::GOAL_STATE_REJECTED || !not_ready) return;
      loop_->run_until([] { return false; }, 200ms);
    }
  }

  bool wait_for(tt::GoalState state, std::chrono::seconds timeout) {
    return loop_->run_until([&] { return last_status_ && last_status_->state() == state; }, timeout);
  }

  static tt::Goal circle(const std::string& id, unsigned periods) {
    tt::Goal g;
    g.goal_id(id);
    g.kind(tt::GOAL_KIND_CIRCLE_EQ31);
    g.centre_xy({0.0, 0.0});
    g.radii({0.2, 0.1});
    g.height(0.4);
    g.period(1.0);
    g.number_of_periods(periods);
    return g;
  }

  void TearDown() override {
    loop_.reset();
    goals_.reset();
    control_.reset();
    statuses_.reset();
    states_.reset();
    setpoints_.reset();
    commands_.reset();
    participant_.reset();
    for (auto* child : {&planner_, &ik_, &twin_})
      if (*child) (*child)->stop();
  }

  int domain_{0};
  std::map<std::string, std::string> env_;
  std::unique_ptr<ChildProcess> twin_, ik_, planner_;
  std::unique_ptr<tt::dds::Participant> participant_;
  std::optional<tt::dds::Writer<tt::GoalPubSubType>> goals_;
  std::optional<tt::dds::Writer<tt::RigControlPubSubType>> control_;
  std::optional<tt::dds::Reader<tt::GoalStatusPubSubType>> statuses_;
  std::optional<tt::dds::Reader<tt::RigStatePubSubType>> states_;
  std::optional<tt::dds::Reader<tt::SetpointPubSubType>> setpoints_;
  std::optional<tt::dds::Reader<tt::ActuatorCommandPubSubType>> commands_;
  std::optional<tt::dds::WaitLoop> loop_;
  std::optional<tt::RigState> state_;
  std::optional<tt::GoalStatus> last_status_;
  std::string goal_id_;
  int setpoints_seen_{0};
  int commands_seen_{0};
};

TEST_F(ControlLoop, GoalOutsideTheWorkspaceIsRejectedWithItsReasonAndNoSetpoint) {
  start(91);
  ASSERT_TRUE(request(tt::RIG_REQUEST_ENABLE, tt::RIG_MODE_ENABLED));
  tt::Goal far;
  far.goal_id("too-high");
  far.kind(tt::GOAL_KIND_MOVE_TO);
  far.target_base({0.0, 0.0, 1.6});
  far.duration(4.0);
  send_goal(far);
  ASSERT_TRUE(wait_for(tt::GOAL_STATE_REJECTED, 10s)) << planner_->output();
  EXPECT_NE(last_status_->reason().find("stroke_max"), std::string::npos) << last_status_->reason();
  EXPECT_GT(last_status_->first_failing_time(), 0.0);
  loop_->run_until([] { return false; }, 500ms);
  // A zero from a reader that hears the planner's setpoint writer, not from one that hears nothing.
  ASSERT_TRUE(setpoints_->wait_for_writers(1, 10s)) << planner_->output();
  EXPECT_EQ(setpoints_seen_, 0);
}

TEST_F(ControlLoop, GoalOnADisabledRigIsRejected) {
  start(92);
  send_goal(circle("disabled", 1), /*retry_disabled=*/false);
  ASSERT_TRUE(wait_for(tt::GOAL_STATE_REJECTED, 10s));
  EXPECT_NE(last_status_->reason().find("disabled"), std::string::npos) << last_status_->reason();
}

TEST_F(ControlLoop, DeadIkMakesTheRigFaultAndThePlannerAbortThenARestartRecovers) {
  start(93);
  ASSERT_TRUE(request(tt::RIG_REQUEST_ENABLE, tt::RIG_MODE_ENABLED));
  send_goal(circle("first", 3));
  ASSERT_TRUE(wait_for(tt::GOAL_STATE_EXECUTING, 10s)) << planner_->output();
  // Well into the goal (the rig moving), kill the IK service without warning.
  ASSERT_TRUE(loop_->run_until([this] { return setpoints_seen_ > 600; }, 60s));
  ik_->signal(SIGKILL);
  ik_->wait(5000ms);
  // The rig holds and faults after its command timeout; the planner aborts the goal.
  ASSERT_TRUE(loop_->run_until([this] { return state_ && state_->mode() == tt::RIG_MODE_FAULT; }, 10s))
      << twin_->output();
  EXPECT_NE(state_->fault_flags() & tt::RIG_FAULT_COMMAND_TIMEOUT, 0u);
  ASSERT_TRUE(wait_for(tt::GOAL_STATE_ABORTED, 10s)) << planner_->output();
  // Nothing moves the rig while it is in fault: enable is refused until a reset.
  tt::RigControl enable;
  enable.request(tt::RIG_REQUEST_ENABLE);
  control_->write(enable);
  loop_->run_until([] { return false; }, 500ms);
  EXPECT_EQ(state_->mode(), tt::RIG_MODE_FAULT);

  ik_ = spawn("ik-restarted", {TT_IK});
  ASSERT_TRUE(request(tt::RIG_REQUEST_RESET, tt::RIG_MODE_DISABLED));
  ASSERT_TRUE(request(tt::RIG_REQUEST_ENABLE, tt::RIG_MODE_ENABLED));
  tt::Goal home;
  home.goal_id("home");
  home.kind(tt::GOAL_KIND_MOVE_TO);
  home.target_base({0.0, 0.0, 0.5});
  send_goal(home);
  ASSERT_TRUE(wait_for(tt::GOAL_STATE_SUCCEEDED, 60s)) << planner_->output() << ik_->output();
}

TEST_F(ControlLoop, CancelBringsTheRigToRestAndReportsCancelled) {
  start(94);
  ASSERT_TRUE(request(tt::RIG_REQUEST_ENABLE, tt::RIG_MODE_ENABLED));
  send_goal(circle("to-cancel", 3));
  ASSERT_TRUE(loop_->run_until([this] { return setpoints_seen_ > 800; }, 60s));
  tt::Goal cancel;
  cancel.goal_id("to-cancel");
  cancel.kind(tt::GOAL_KIND_CANCEL);
  goals_->write(cancel);
  ASSERT_TRUE(wait_for(tt::GOAL_STATE_CANCELLED, 30s)) << planner_->output();
  EXPECT_EQ(state_->mode(), tt::RIG_MODE_ENABLED);  // a stop, not a fault
  // At rest but for the platform's residual sway through the servos' compliance.
  for (double rate : state_->length_rate_measured()) EXPECT_LT(std::abs(rate), 1e-2);
}

}  // namespace
