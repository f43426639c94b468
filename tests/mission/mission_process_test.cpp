// tt-mission against the real loop in wall time (tt-twin, tt-planner, tt-ik; `local` profile; domains 176, 177),
// started before tt-ik, as a launcher or a slow secure handshake can make it: the planner refuses its goal ("no
// IK service ready") and tt-mission sends it again until tt-ik is up, then the goal runs. The oracle is the
// planner's GoalStatus and the rig's own state: the goal succeeds and the rig never faults (no command timeout,
// no slack cable). Without any tt-ik, tt-mission gives up after --ready-timeout with exit 5, saying why.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <sys/wait.h>

#include "child_process.hpp"
#include "exit_status.hpp"
#include "tt/dds/endpoint.hpp"
#include "tt/dds/participant.hpp"
#include "tt/dds/wait_loop.hpp"
#include "tt/msgs/GoalStatusPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/topics.hpp"

namespace {

using namespace std::chrono_literals;
using tt::test::ChildProcess;

using tt::test::exited_with;

class MissionBeforeIk : public ::testing::Test {
 protected:
  void start(int domain) {
    env_ = {{"TT_DDS_PROFILE_FILE", TT_LOCAL_PROFILE},
            {"TT_DDS_PROFILE", "tt_local"},
            {"TT_DOMAIN_ID", std::to_string(domain)},
            {"TT_TIME_BASE", "wall"},
            {"TT_MECHANISM_FILE", TT_MECHANISM_FILE}};
    participant_ = std::make_unique<tt::dds::Participant>(
        tt::dds::DdsOptions{.profile_file = TT_LOCAL_PROFILE, .profile = "tt_local", .domain_id = domain},
        "mission-test");
    states_.emplace(*participant_, std::string(tt::topics::kRigState));
    statuses_.emplace(*participant_, std::string(tt::topics::kGoalStatus));
    loop_.emplace();
    loop_->on_data(*states_, [this] {
      states_->take_all([this](const tt::RigState& s, const auto&) {
        ++states_seen_;
        if (s.mode() == tt::RIG_MODE_FAULT && fault_.empty())
          fault_ = s.fault_text().empty() ? "fault" : s.fault_text();
      });
    });
    loop_->on_data(*statuses_, [this] {
      statuses_->take_all([this](const tt::GoalStatus& s, const auto&) { history_.push_back(s); });
    });
    // 200 Hz and a 1 s command timeout: on a loaded test machine (2 cores, several builds) a 500 Hz loop with the
    // deployment's 0.2 s timeout faults on a stalled scheduler, which is not what these tests are about.
    twin_ = spawn("twin",
                  {TT_TWIN, "--actuator", "servo", "--start", "0,0,0.5", "--rate", "200", "--command-timeout", "1.0"});
    planner_ = spawn("planner", {TT_PLANNER, "--rate", "200", "--rig-timeout", "1.0"});
  }

  std::unique_ptr<ChildProcess> spawn(const std::string& name, std::vector<std::string> args) {
    const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    return std::make_unique<ChildProcess>(std::move(args), env_,
                                          std::string(TT_TEST_OUTPUT_DIR) + "/" + test + "-" + name + ".log");
  }

  void TearDown() override {
    loop_.reset();
    states_.reset();
    statuses_.reset();
    participant_.reset();
    for (auto* child : {&mission_, &ik_, &planner_, &twin_})
      if (*child) (*child)->stop();
  }

  std::map<std::string, std::string> env_;
  std::unique_ptr<ChildProcess> twin_, planner_, ik_, mission_;
  std::unique_ptr<tt::dds::Participant> participant_;
  std::optional<tt::dds::Reader<tt::RigStatePubSubType>> states_;
  std::optional<tt::dds::Reader<tt::GoalStatusPubSubType>> statuses_;
  std::optional<tt::dds::WaitLoop> loop_;
  std::vector<tt::GoalStatus> history_;  ///< every GoalStatus the planner wrote, in order
  std::string fault_;                    ///< the first fault the rig reported; empty while none
  long states_seen_{0};

  [[nodiscard]] bool refused_as_not_ready() const {
    for (const tt::GoalStatus& s : history_)
      if (s.state() == tt::GOAL_STATE_REJECTED && s.reason_code() == tt::GOAL_REASON_NO_IK) return true;
    return false;
  }
  [[nodiscard]] std::optional<tt::GoalStatus> final_status() const {
    for (auto it = history_.rbegin(); it != history_.rend(); ++it)
      if (it->state() != tt::GOAL_STATE_REJECTED && it->state() != tt::GOAL_STATE_ACCEPTED &&
          it->state() != tt::GOAL_STATE_EXECUTING)
        return *it;
    return std::nullopt;
  }
  /// Runs the test's loop (rig states, goal statuses) until the mission exits or `timeout`; its exit status.
  std::optional<int> follow_mission(std::chrono::seconds timeout) {
    const auto give_up = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < give_up) {
      loop_->run_until([] { return false; }, 100ms);
      if (const std::optional<int> status = mission_->wait(0ms)) return status;
    }
    return std::nullopt;
  }
};

TEST_F(MissionBeforeIk, MissionStartedBeforeTtIkRunsItsGoalOnceTtIkIsUpAndTheRigNeverFaults) {
  start(176);
  // A slow circle (2 s period): the test is about when the goal starts, not tracking on a loaded machine.
  mission_ = spawn("mission", {TT_MISSION, "--goals", "eq31", "--periods", "1", "--period", "2", "--ready-timeout",
                               "60", "--out", std::string(TT_TEST_OUTPUT_DIR) + "/mission-before-ik-summary.json"});
  // Only once the planner has refused the mission's goal for want of an IK service does tt-ik start.
  ASSERT_TRUE(loop_->run_until([this] { return refused_as_not_ready(); }, 40s))
      << planner_->output() << mission_->output();
  ik_ = spawn("ik", {TT_IK, "--mode", "dynamic"});
  const std::optional<int> status = follow_mission(120s);
  loop_->run_until([] { return false; }, 300ms);  // the rig's last states
  EXPECT_TRUE(exited_with(status, 0)) << mission_->output();
  const std::optional<tt::GoalStatus> end = final_status();
  ASSERT_TRUE(end) << planner_->output();
  EXPECT_EQ(end->state(), tt::GOAL_STATE_SUCCEEDED) << end->reason();
  EXPECT_GT(states_seen_, 100);
  EXPECT_EQ(fault_, "") << twin_->output();
  EXPECT_NE(mission_->output().find("refused for now, sending it again: no IK service ready"), std::string::npos)
      << mission_->output();
}

TEST_F(MissionBeforeIk, WithoutAnyTtIkTheMissionGivesUpAfterItsReadyTimeoutWithExit5) {
  start(177);
  const auto started = std::chrono::steady_clock::now();
  mission_ = spawn("mission", {TT_MISSION, "--goals", "eq31", "--periods", "1", "--ready-timeout", "3", "--out",
                               std::string(TT_TEST_OUTPUT_DIR) + "/mission-no-ik-summary.json"});
  const std::optional<int> status = follow_mission(60s);
  EXPECT_TRUE(exited_with(status, 5)) << mission_->output();
  EXPECT_NE(mission_->output().find("the loop was not ready within --ready-timeout 3 s: no IK service ready"),
            std::string::npos)
      << mission_->output();
  EXPECT_LT(std::chrono::steady_clock::now() - started, 45s);
  EXPECT_TRUE(refused_as_not_ready()) << planner_->output();
  EXPECT_EQ(fault_, "");  // nothing was sent to the rig, so nothing can have made it fault
}

}  // namespace
