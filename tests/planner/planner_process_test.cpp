// tt-planner as a real process over the `local` profile, in wall time, each test in a DDS domain of its own
// (171..175, 177, 178): it accepts a goal only while an IK service reports RUNNING on tt/health, names what is missing when
// it refuses one, and aborts a running goal when the IK service is lost. The test plays the rig: a RigDescription
// and a RigState every 20 ms, enabled, at rest at the home centroid, whatever the setpoints say (so a goal
// aborted here was aborted for the IK service, never for the rig). tt-ik is the real process, or, where the test
// needs a mode the real one shows only for an instant, a Health writer of the test named tt-ik.

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <sys/wait.h>

#include "child_process.hpp"
#include "tt/convert/dynamics_model.hpp"
#include "tt/dds/clock.hpp"
#include "tt/dds/endpoint.hpp"
#include "tt/dds/participant.hpp"
#include "tt/dds/wait_loop.hpp"
#include "tt/msgs/GoalPubSubTypes.h"
#include "tt/msgs/GoalStatusPubSubTypes.h"
#include "tt/msgs/HealthPubSubTypes.h"
#include "tt/msgs/RigDescriptionPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/topics.hpp"

namespace {

using namespace std::chrono_literals;
using tt::test::ChildProcess;

tt::RigDescription servo_paper_rig() {
  return tt::convert::describe_rig(tt::dynamics::Model{}, tt::convert::Backend::twin, "planner-test", 0.25);
}

/// The same rig, but hydraulic without valve or cylinder parameters: the planner needs only the mechanism and
/// takes it; tt-ik cannot compensate such an actuator and refuses it.
tt::RigDescription description_tt_ik_refuses() {
  tt::RigDescription d = servo_paper_rig();
  d.actuator_model(tt::ACTUATOR_MODEL_HYDRAULIC);
  d.hydraulic().valve_gain(0.0);
  return d;
}

tt::Goal hold(const std::string& id, double duration) {
  tt::Goal g;
  g.goal_id(id);
  g.kind(tt::GOAL_KIND_HOLD);
  g.duration(duration);
  return g;
}

bool starts_with(const std::string& text, const std::string& prefix) { return text.rfind(prefix, 0) == 0; }

class PlannerIkGate : public ::testing::Test {
 protected:
  void start(int domain, std::vector<std::string> planner_args = {}) {
    domain_ = domain;
    env_ = {{"TT_DDS_PROFILE_FILE", TT_LOCAL_PROFILE},
            {"TT_DDS_PROFILE", "tt_local"},
            {"TT_DOMAIN_ID", std::to_string(domain)},
            {"TT_TIME_BASE", "wall"}};
    std::vector<std::string> args{TT_PLANNER};
    args.insert(args.end(), planner_args.begin(), planner_args.end());
    planner_ = spawn("planner", std::move(args));

    participant_ = std::make_unique<tt::dds::Participant>(
        tt::dds::DdsOptions{.profile_file = TT_LOCAL_PROFILE, .profile = "tt_local", .domain_id = domain},
        "planner-test");
    descriptions_.emplace(*participant_, std::string(tt::topics::kRigDescription));
    states_.emplace(*participant_, std::string(tt::topics::kRigState));
    goals_.emplace(*participant_, std::string(tt::topics::kGoal));
    statuses_.emplace(*participant_, std::string(tt::topics::kGoalStatus));
    loop_.emplace();
    loop_->on_data(*statuses_, [this] {
      statuses_->take_all(
          [this](const tt::GoalStatus& s, const auto&) { statuses_by_goal_[s.goal_id()].push_back(s); });
    });
    // The rig: enabled, at rest at home, a state every 20 ms (well inside the planner's 0.5 s rig timeout).
    loop_->every(20ms, [this] {
      // The fake tt-ik, when there is one, says the same again every 0.2 s, as the real one does every 0.25 s.
      if (fake_health_ && ++ticks_ % 10 == 0) fake_health_->write(fake_health_sample_);
      tt::RigState s;
      s.header().stamp_ns(tt::dds::wall_now_ns());
      s.mode(tt::RIG_MODE_ENABLED);
      s.pose_valid(true);
      s.pose_estimate_kind(pose_kind_);
      s.position_estimate_base({0.0, 0.0, 0.5});
      s.velocity_estimate_base(velocity_);
      states_->write(s);
    });
    ASSERT_TRUE(goals_->wait_for_readers(1, 20000ms)) << "no planner: " << planner_->output();
    ASSERT_TRUE(statuses_->wait_for_writers(1, 5000ms)) << planner_->output();
  }

  void describe(tt::RigDescription d) {
    descriptions_->write(d);
    descriptions_->wait_for_acknowledgments(5s);
  }

  std::unique_ptr<ChildProcess> spawn(const std::string& name, std::vector<std::string> args) {
    const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    return std::make_unique<ChildProcess>(std::move(args), env_, "tt_planner_test_" + test + "-" + name + ".log");
  }

  /// The planner's first answer to `goal`, sent again while it is refused because the rig is not heard from yet
  /// (the rig's first state may reach the planner after our first goal); nullopt when none came in `timeout`.
  std::optional<tt::GoalStatus> answer(tt::Goal goal, std::chrono::seconds timeout = 10s) {
    const auto give_up = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      statuses_by_goal_.erase(goal.goal_id());
      goals_->write(goal);
      if (!loop_->run_until([&] { return statuses_by_goal_.contains(goal.goal_id()); }, 5s)) return std::nullopt;
      const tt::GoalStatus first = statuses_by_goal_.at(goal.goal_id()).front();
      if (first.state() != tt::GOAL_STATE_REJECTED || first.reason_code() != tt::GOAL_REASON_NO_RIG ||
          std::chrono::steady_clock::now() > give_up)
        return first;
      loop_->run_until([] { return false; }, 100ms);
    }
  }

  /// Sends `goal` until it is no longer refused as not ready (or `timeout`); its first other answer.
  std::optional<tt::GoalStatus> answer_once_ready(const tt::Goal& goal, std::chrono::seconds timeout) {
    const auto give_up = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      std::optional<tt::GoalStatus> s = answer(goal);
      if (!s || s->state() != tt::GOAL_STATE_REJECTED || s->reason_code() != tt::GOAL_REASON_NO_IK ||
          std::chrono::steady_clock::now() > give_up)
        return s;
      refusals_.push_back(s->reason());
      loop_->run_until([] { return false; }, 100ms);
    }
  }

  bool wait_for(const std::string& goal_id, tt::GoalState state, std::chrono::milliseconds timeout) {
    return loop_->run_until([&] { return last(goal_id) && last(goal_id)->state() == state; }, timeout);
  }
  std::optional<tt::GoalStatus> last(const std::string& goal_id) const {
    const auto it = statuses_by_goal_.find(goal_id);
    if (it == statuses_by_goal_.end() || it->second.empty()) return std::nullopt;
    return it->second.back();
  }

  /// A Health writer in the test that says it is tt-ik, in `mode`, with `last_error` (now and every 0.2 s).
  void fake_ik_health(tt::ProcessMode mode, const std::string& last_error, bool alive = true) {
    if (!fake_health_) fake_health_.emplace(*participant_, std::string(tt::topics::kHealth));
    tt::Health& h = fake_health_sample_;
    h.header().stamp_ns(tt::dds::wall_now_ns());
    h.process_name("tt-ik");
    h.alive(alive);
    h.mode(mode);
    h.last_error(last_error);
    ASSERT_TRUE(fake_health_->wait_for_readers(1, 10000ms));
    fake_health_->write(h);
    fake_health_->wait_for_acknowledgments(2s);
  }

  void TearDown() override {
    loop_.reset();
    fake_health_.reset();
    descriptions_.reset();
    states_.reset();
    goals_.reset();
    statuses_.reset();
    participant_.reset();
    for (auto* child : {&ik_, &planner_})
      if (*child) (*child)->stop();
  }

  int domain_{0};
  std::map<std::string, std::string> env_;
  std::unique_ptr<ChildProcess> planner_, ik_;
  std::unique_ptr<tt::dds::Participant> participant_;
  std::optional<tt::dds::Writer<tt::RigDescriptionPubSubType>> descriptions_;
  std::optional<tt::dds::Writer<tt::RigStatePubSubType>> states_;
  std::optional<tt::dds::Writer<tt::GoalPubSubType>> goals_;
  std::optional<tt::dds::Reader<tt::GoalStatusPubSubType>> statuses_;
  std::optional<tt::dds::Writer<tt::HealthPubSubType>> fake_health_;
  tt::Health fake_health_sample_;
  unsigned ticks_{0};
  tt::PoseEstimate pose_kind_{tt::POSE_ESTIMATE_DYNAMIC};  ///< the rig's estimate: converged, ...
  std::array<double, 3> velocity_{0.0, 0.0, 0.0};          ///< ... at rest
  std::optional<tt::dds::WaitLoop> loop_;
  std::map<std::string, std::vector<tt::GoalStatus>> statuses_by_goal_;
  std::vector<std::string> refusals_;  ///< reasons of the not-ready refusals answer_once_ready saw
};

TEST_F(PlannerIkGate, WithNoIkServiceAGoalIsRejectedSayingSoAndNoSetpointIsPlanned) {
  start(171);
  describe(servo_paper_rig());
  const std::optional<tt::GoalStatus> s = answer(hold("no-ik", 1.0));
  ASSERT_TRUE(s) << planner_->output();
  EXPECT_EQ(s->state(), tt::GOAL_STATE_REJECTED);
  EXPECT_EQ(s->reason(), "no IK service ready: no tt/health received yet from tt-ik (is it running on this domain?)");
  EXPECT_EQ(s->reason_code(), tt::GOAL_REASON_NO_IK);
  EXPECT_EQ(s->start_stamp_ns(), 0);
}

TEST_F(PlannerIkGate, AGoalIsRejectedWhileTtIkIsStartingAndAcceptedOnceItRuns) {
  start(173);
  describe(servo_paper_rig());
  fake_ik_health(tt::PROCESS_MODE_STARTING, "waiting for the rig description");
  const std::optional<tt::GoalStatus> refused = answer(hold("while-starting", 1.0));
  ASSERT_TRUE(refused) << planner_->output();
  EXPECT_EQ(refused->state(), tt::GOAL_STATE_REJECTED);
  EXPECT_EQ(refused->reason(), "no IK service ready: tt-ik is starting (waiting for the rig description)");
  EXPECT_EQ(refused->reason_code(), tt::GOAL_REASON_NO_IK);

  fake_ik_health(tt::PROCESS_MODE_RUNNING, "");
  const std::optional<tt::GoalStatus> accepted = answer(hold("once-running", 0.5));
  ASSERT_TRUE(accepted) << planner_->output();
  EXPECT_EQ(accepted->state(), tt::GOAL_STATE_ACCEPTED) << accepted->reason();
  EXPECT_TRUE(wait_for("once-running", tt::GOAL_STATE_SUCCEEDED, 10s)) << planner_->output();

  // A tt-ik that says it stops (its last Health, alive = false) is not ready any more.
  fake_ik_health(tt::PROCESS_MODE_STOPPING, "", /*alive=*/false);
  const std::optional<tt::GoalStatus> after = answer(hold("after-stop", 0.5));
  ASSERT_TRUE(after);
  EXPECT_EQ(after->state(), tt::GOAL_STATE_REJECTED);
  EXPECT_EQ(after->reason(), "no IK service ready: tt-ik stopped");
  EXPECT_EQ(after->reason_code(), tt::GOAL_REASON_NO_IK);
}

TEST_F(PlannerIkGate, AnIkServiceWhoseHealthWriterGoesAwayAbortsTheRunningGoal) {
  start(174);
  describe(servo_paper_rig());
  fake_ik_health(tt::PROCESS_MODE_RUNNING, "");
  ASSERT_EQ(answer(hold("forever", 0.0))->state(), tt::GOAL_STATE_ACCEPTED);
  ASSERT_TRUE(wait_for("forever", tt::GOAL_STATE_EXECUTING, 5s));
  loop_->run_until([] { return false; }, 300ms);
  const auto deleted = std::chrono::steady_clock::now();
  fake_health_.reset();  // its DataWriter deleted: the planner's reader loses that writer's liveliness
  ASSERT_TRUE(wait_for("forever", tt::GOAL_STATE_ABORTED, 5s)) << planner_->output();
  EXPECT_EQ(last("forever")->reason(), "lost the IK service: tt-ik is gone (its liveliness on tt/health was lost)");
  // At once, not when the Health would have gone stale (3 s for a running goal).
  EXPECT_LT(std::chrono::steady_clock::now() - deleted, 1500ms);
}

// A restarted tt-ik is a new Health writer; until the old one's liveliness lapses (seconds after a kill) both are
// known. The newest decides: a goal sent right after a restart waits for the new instance's RUNNING.
TEST_F(PlannerIkGate, TheNewestIkInstanceDecidesSoARestartedOneMustBeRunningFirst) {
  start(178);
  describe(servo_paper_rig());
  fake_ik_health(tt::PROCESS_MODE_RUNNING, "");  // the old instance, still alive as far as DDS knows
  ASSERT_EQ(answer(hold("before-restart", 0.2))->state(), tt::GOAL_STATE_ACCEPTED);
  ASSERT_TRUE(wait_for("before-restart", tt::GOAL_STATE_SUCCEEDED, 10s));

  tt::dds::Writer<tt::HealthPubSubType> restarted(*participant_, std::string(tt::topics::kHealth));
  tt::Health h;
  h.process_name("tt-ik");
  h.alive(true);
  h.mode(tt::PROCESS_MODE_STARTING);
  h.last_error("waiting for the rig description");
  ASSERT_TRUE(restarted.wait_for_readers(1, 10000ms));
  restarted.write(h);
  restarted.wait_for_acknowledgments(2s);
  const std::optional<tt::GoalStatus> refused = answer(hold("right-after-restart", 0.2));
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->state(), tt::GOAL_STATE_REJECTED);
  EXPECT_EQ(refused->reason(), "no IK service ready: tt-ik is starting (waiting for the rig description)");
  EXPECT_EQ(refused->reason_code(), tt::GOAL_REASON_NO_IK);

  h.mode(tt::PROCESS_MODE_RUNNING);
  h.last_error("");
  restarted.write(h);
  restarted.wait_for_acknowledgments(2s);
  EXPECT_EQ(answer(hold("once-restarted", 0.2))->state(), tt::GOAL_STATE_ACCEPTED);
}

// The real tt-ik: the rig's description is one it refuses, so it stays STARTING (alive, but unable to serve) and
// the planner, which can plan on that mechanism, refuses goals naming why; once the rig publishes a description
// tt-ik takes, the same goal is accepted and runs. Then tt-ik is killed mid-goal: the (fake) rig stays enabled,
// so only the planner's watch on tt-ik's liveliness can end the goal, and it does, saying so.
TEST_F(PlannerIkGate, RealTtIkRefusedThenReadyThenKilledMidGoal) {
  start(172);
  describe(description_tt_ik_refuses());
  ik_ = spawn("ik", {TT_IK});
  // Until tt-ik's Health reaches the planner it is "not seen"; then "starting", first "waiting for the rig
  // description" (its Health can come before the description reaches it), then with why it refused that one.
  std::optional<tt::GoalStatus> s;
  for (int attempt = 0; attempt < 100; ++attempt) {
    s = answer(hold("refused-description", 1.0));
    ASSERT_TRUE(s) << planner_->output();
    if (s->reason().find("the rig description was refused") != std::string::npos) break;
    loop_->run_until([] { return false; }, 100ms);
  }
  EXPECT_EQ(s->state(), tt::GOAL_STATE_REJECTED);
  EXPECT_TRUE(starts_with(s->reason(), "no IK service ready: tt-ik is starting (the rig description was refused: "))
      << s->reason() << "\n" << ik_->output();

  describe(servo_paper_rig());
  const std::optional<tt::GoalStatus> accepted = answer_once_ready(hold("described", 0.0), 10s);
  ASSERT_TRUE(accepted) << planner_->output();
  ASSERT_EQ(accepted->state(), tt::GOAL_STATE_ACCEPTED) << accepted->reason() << "\n" << ik_->output();
  for (const std::string& why : refusals_)
    EXPECT_NE(why.find("tt-ik is starting"), std::string::npos) << "refused for another reason: " << why;
  ASSERT_TRUE(wait_for("described", tt::GOAL_STATE_EXECUTING, 5s));

  loop_->run_until([] { return false; }, 500ms);
  const auto killed = std::chrono::steady_clock::now();
  ik_->signal(SIGKILL);
  ik_->wait(5000ms);
  // Liveliness lapses about 3 s after a kill (participant lease); the goal ends then, well before its Health
  // would count as stale for a running goal (3 x 2 s).
  ASSERT_TRUE(wait_for("described", tt::GOAL_STATE_ABORTED, 8s)) << planner_->output();
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  EXPECT_EQ(last("described")->reason(), "lost the IK service: tt-ik is gone (its liveliness on tt/health was lost)");
  std::printf("goal aborted %.2f s after tt-ik was killed\n", took);
}

TEST_F(PlannerIkGate, WithRequireIkNoAGoalRunsWithoutAnyIkService) {
  start(175, {"--require-ik", "no"});
  describe(servo_paper_rig());
  const std::optional<tt::GoalStatus> s = answer(hold("no-ik-needed", 0.5));
  ASSERT_TRUE(s) << planner_->output();
  EXPECT_EQ(s->state(), tt::GOAL_STATE_ACCEPTED) << s->reason();
  EXPECT_TRUE(wait_for("no-ik-needed", tt::GOAL_STATE_SUCCEEDED, 10s)) << planner_->output();
}

// Every goal is planned from rest: a rig whose estimate says it moves, or cannot say (a quasi-static estimate
// has velocity 0 by construction, e.g. while the rig's estimator restarts after a gap), is refused with a code
// clients send again on, until its estimate says rest.
TEST_F(PlannerIkGate, AGoalIsRefusedAsRigMovingUntilTheRigsEstimateSaysRest) {
  start(177, {"--require-ik", "no"});
  describe(servo_paper_rig());
  pose_kind_ = tt::POSE_ESTIMATE_QUASI_STATIC;
  const std::optional<tt::GoalStatus> unknown = answer(hold("velocity-unknown", 0.5));
  ASSERT_TRUE(unknown) << planner_->output();
  EXPECT_EQ(unknown->state(), tt::GOAL_STATE_REJECTED);
  EXPECT_EQ(unknown->reason_code(), tt::GOAL_REASON_RIG_MOVING) << unknown->reason();
  EXPECT_NE(unknown->reason().find("not estimated"), std::string::npos) << unknown->reason();

  pose_kind_ = tt::POSE_ESTIMATE_DYNAMIC;
  velocity_ = {0.03, 0.0, 0.0};  // over the planner's rest speed, 0.02 m/s
  loop_->run_until([] { return false; }, 200ms);  // the planner has heard the new state
  const std::optional<tt::GoalStatus> moving = answer(hold("moving", 0.5));
  ASSERT_TRUE(moving) << planner_->output();
  EXPECT_EQ(moving->state(), tt::GOAL_STATE_REJECTED);
  EXPECT_EQ(moving->reason_code(), tt::GOAL_REASON_RIG_MOVING) << moving->reason();

  velocity_ = {0.01, 0.0, 0.0};
  loop_->run_until([] { return false; }, 200ms);
  const std::optional<tt::GoalStatus> at_rest = answer(hold("at-rest", 0.5));
  ASSERT_TRUE(at_rest) << planner_->output();
  EXPECT_EQ(at_rest->state(), tt::GOAL_STATE_ACCEPTED) << at_rest->reason();
  EXPECT_TRUE(wait_for("at-rest", tt::GOAL_STATE_SUCCEEDED, 10s)) << planner_->output();
}

TEST(PlannerOptions, RequireIkTakesOnlyYesOrNo) {
  ChildProcess bad({TT_PLANNER, "--require-ik", "maybe", "--domain", "175"}, {}, "tt_planner_test_bad_option.log");
  const std::optional<int> status = bad.wait(15000ms);
  ASSERT_TRUE(status);
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 1) << bad.output();
  EXPECT_NE(bad.output().find("--require-ik: 'maybe' is neither yes nor no"), std::string::npos) << bad.output();
}

}  // namespace
