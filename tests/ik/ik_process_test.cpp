// tt-ik as a real process over the `local` profile, each test in its own domain (80..89, 170). The test plays planner
// and rig: it publishes a RigDescription (the servo paper rig) and Setpoints, and reads tt-ik's ActuatorCommands
// and IkStatuses. Commands are compared with the core's offline answer (tt::ik::SetpointIk on the same
// description). Every wait is bounded; the child is killed if a test ends early.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <sys/wait.h>

#include "child_process.hpp"
#include "exit_status.hpp"
#include "tt/convert/goal.hpp"
#include "tt/convert/dynamics_model.hpp"
#include "tt/convert/feedforward_model.hpp"
#include "tt/convert/vector.hpp"
#include "tt/dds/endpoint.hpp"
#include "tt/dds/participant.hpp"
#include "tt/ik/setpoint_ik.hpp"
#include "tt/msgs/ActuatorCommandPubSubTypes.h"
#include "tt/msgs/HealthPubSubTypes.h"
#include "tt/msgs/IkStatusPubSubTypes.h"
#include "tt/msgs/RigDescriptionPubSubTypes.h"
#include "tt/msgs/SetpointPubSubTypes.h"
#include "tt/msgs/topics.hpp"

namespace {

using namespace std::chrono_literals;
using SteadyClock = std::chrono::steady_clock;

constexpr std::int64_t kPeriodNs = 2'000'000;
constexpr std::int64_t kStartNs = 1'000'000'000;  // sim time, as the twin's clock starts

tt::RigDescription servo_paper_rig() {
  return tt::convert::describe_rig(tt::dynamics::Model{}, tt::convert::Backend::twin, "test", 0.25);
}

using tt::test::exited_with;

// tt-ik in `domain`, and this process's ends of its topics.
class IkUnderTest {
 public:
  explicit IkUnderTest(int domain, std::vector<std::string> extra_args = {})
      : child_(args(domain, std::move(extra_args)),
               {{"TT_DDS_PROFILE_FILE", TT_LOCAL_PROFILE}, {"TT_DDS_PROFILE", "tt_local"}, {"TT_LOG_LEVEL", "info"}},
               "tt_ik_test_" + std::to_string(domain) + ".log"),
        participant_({.profile_file = TT_LOCAL_PROFILE, .profile = "tt_local", .domain_id = domain}, "ik-test"),
        descriptions_(participant_, std::string(tt::topics::kRigDescription)),
        setpoints_(participant_, std::string(tt::topics::kSetpoint)),
        commands_(participant_, std::string(tt::topics::kActuatorCommand)),
        statuses_(participant_, std::string(tt::topics::kIkStatus)) {}

  // tt-ik's reader and writers are matched with ours.
  [[nodiscard]] bool connected() {
    return setpoints_.wait_for_readers(1, 20s) && descriptions_.wait_for_readers(1, 20s) &&
           commands_.wait_for_writers(1, 20s) && statuses_.wait_for_writers(1, 20s);
  }

  void describe(tt::RigDescription d) {
    descriptions_.write(d);
    descriptions_.wait_for_acknowledgments(5s);
  }

  // Writes a setpoint and returns its seq.
  std::uint64_t send(std::int64_t stamp_ns, const tt::CentroidSample& c, const std::string& goal = "g") {
    tt::Setpoint s;
    s.header().stamp_ns(stamp_ns);
    s.goal_id(goal);
    s.position_base(tt::convert::to_array(c.position));
    s.velocity_base(tt::convert::to_array(c.velocity));
    s.acceleration_base(tt::convert::to_array(c.acceleration));
    s.payload_mass(0.0);
    s.scored(true);
    EXPECT_TRUE(setpoints_.write(s));
    return setpoints_.last_seq();
  }

  // Collects commands and statuses until `done` holds or `timeout` passes; returns done().
  bool collect_until(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
    const auto deadline = SteadyClock::now() + timeout;
    for (;;) {
      commands_.take_all([this](const tt::ActuatorCommand& c, const auto&) { commands[c.setpoint_seq()] = c; });
      statuses_.take_all([this](const tt::IkStatus& s, const auto&) { statuses[s.setpoint_seq()] = s; });
      if (done()) return true;
      if (SteadyClock::now() >= deadline) return false;
      std::this_thread::sleep_for(200us);
    }
  }
  bool answered(std::uint64_t seq, std::chrono::milliseconds timeout = 5s) {
    return collect_until([&] { return commands.contains(seq) || statuses.contains(seq); }, timeout);
  }

  tt::test::ChildProcess& child() { return child_; }

  std::map<std::uint64_t, tt::ActuatorCommand> commands;  // by setpoint_seq
  std::map<std::uint64_t, tt::IkStatus> statuses;         // by setpoint_seq

 private:
  static std::vector<std::string> args(int domain, std::vector<std::string> extra) {
    std::vector<std::string> a{TT_IK_EXECUTABLE, "--domain", std::to_string(domain), "--time-base", "sim"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }

  tt::test::ChildProcess child_;
  tt::dds::Participant participant_;
  tt::dds::Writer<tt::RigDescriptionPubSubType> descriptions_;
  tt::dds::Writer<tt::SetpointPubSubType> setpoints_;
  tt::dds::Reader<tt::ActuatorCommandPubSubType> commands_;
  tt::dds::Reader<tt::IkStatusPubSubType> statuses_;
};

tt::CentroidSample rest(const Eigen::Vector3d& r) { return {r, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}; }

const Eigen::Vector3d kHome{0.0, 0.0, 0.5};

// Minimum-jerk move from rest at r0 to rest at r1 (C2, so a goal can start on it at rest).
tt::CentroidSample move(const Eigen::Vector3d& r0, const Eigen::Vector3d& r1, double duration, double t) {
  const double u = std::clamp(t / duration, 0.0, 1.0);
  const double s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
  const double ds = 30.0 * u * u * (1.0 - u) * (1.0 - u) / duration;
  const double dds = 60.0 * u * (1.0 - 3.0 * u + 2.0 * u * u) / (duration * duration);
  return {r0 + s * (r1 - r0), ds * (r1 - r0), dds * (r1 - r0)};
}

TEST(IkProcess, NanAndOutOfStrokeSetpointsGetTheirReasonAndNoCommand) {
  IkUnderTest ik{80};
  ASSERT_TRUE(ik.connected()) << ik.child().output();
  ik.describe(servo_paper_rig());
  // A valid setpoint first: once it is answered with a command, tt-ik has the description.
  const std::uint64_t first = ik.send(kStartNs, rest(kHome));
  ASSERT_TRUE(ik.collect_until([&] { return ik.commands.contains(first); }, 10s)) << ik.child().output();

  tt::CentroidSample nan = rest(kHome);
  nan.position.x() = std::numeric_limits<double>::quiet_NaN();
  const std::uint64_t nan_seq = ik.send(kStartNs + kPeriodNs, nan);
  const std::uint64_t far_seq = ik.send(kStartNs + 2 * kPeriodNs, rest({0.0, 0.0, 1.3}));
  const std::uint64_t back_seq = ik.send(kStartNs + 3 * kPeriodNs, rest(kHome));
  // The command and the status of a setpoint travel on two topics: wait for both.
  ASSERT_TRUE(ik.collect_until([&] {
    return ik.commands.contains(back_seq) && ik.statuses.contains(far_seq) && ik.statuses.contains(back_seq);
  }, 10s)) << ik.child().output();

  ASSERT_TRUE(ik.statuses.contains(nan_seq));
  EXPECT_FALSE(ik.statuses[nan_seq].accepted());
  EXPECT_EQ(ik.statuses[nan_seq].reason(), tt::IK_REASON_NOT_FINITE) << ik.statuses[nan_seq].reason_text();
  EXPECT_EQ(ik.statuses[nan_seq].setpoint_stamp_ns(), kStartNs + kPeriodNs);
  EXPECT_FALSE(ik.statuses[far_seq].accepted());
  EXPECT_EQ(ik.statuses[far_seq].reason(), tt::IK_REASON_OUT_OF_STROKE) << ik.statuses[far_seq].reason_text();
  EXPECT_NE(ik.statuses[far_seq].reason_text().find("length_max"), std::string::npos);
  EXPECT_FALSE(ik.commands.contains(nan_seq));
  EXPECT_FALSE(ik.commands.contains(far_seq));
  // The setpoint after the rejections is served again, starting at rest (reported: a start).
  ASSERT_TRUE(ik.statuses.contains(back_seq));
  EXPECT_TRUE(ik.statuses[back_seq].accepted());
  EXPECT_TRUE(exited_with(ik.child().stop(), 0)) << ik.child().output();
}

TEST(IkProcess, CommandsAlongASmoothPathEqualTheCoresOfflineAnswer) {
  IkUnderTest ik{81};
  ASSERT_TRUE(ik.connected()) << ik.child().output();
  const tt::RigDescription description = servo_paper_rig();
  ik.describe(description);
  tt::ik::SetpointIk offline{tt::convert::feedforward_model_from(description, 0.0)};

  // The description may still be on its way when the first setpoint is: start once a setpoint is served.
  std::int64_t stamp = kStartNs;
  for (int attempt = 0;; ++attempt) {
    ASSERT_LT(attempt, 50) << "no command for a valid setpoint: " << ik.child().output();
    const std::uint64_t seq = ik.send(stamp, rest(kHome), "warm-up");
    ASSERT_TRUE(ik.answered(seq)) << ik.child().output();
    stamp += kPeriodNs;
    if (ik.commands.contains(seq)) break;
    std::this_thread::sleep_for(50ms);
  }

  // A goal of its own, in lockstep as in sim time: each setpoint once the previous one is answered.
  const Eigen::Vector3d r1{0.12, -0.08, 0.6};
  int compared = 0;
  for (int k = 0; k < 300; ++k) {
    const tt::CentroidSample c = move(kHome, r1, 0.5, k * 2e-3);
    const std::int64_t t = stamp + k * kPeriodNs;
    const std::uint64_t seq = ik.send(t, c, "smooth");
    ASSERT_TRUE(ik.answered(seq)) << k << ": " << ik.child().output();
    const tt::ik::SetpointAnswer expected =
        offline.on_setpoint({.goal_id = "smooth", .stamp_ns = t, .centroid = c, .payload_mass = 0.0});
    ASSERT_TRUE(expected.accepted()) << expected.reason_text;
    ASSERT_TRUE(ik.commands.contains(seq)) << k << ": " << ik.statuses[seq].reason_text();
    const tt::ActuatorCommand& got = ik.commands[seq];
    EXPECT_EQ(got.setpoint_seq(), seq);
    EXPECT_EQ(got.setpoint_stamp_ns(), t);
    EXPECT_EQ(got.header().stamp_ns(), t);
    for (int i = 0; i < 3; ++i) {
      const auto u = static_cast<std::size_t>(i);
      EXPECT_NEAR(got.length_commanded()[u], expected.command->length_commanded[i], 1e-9) << k;
      EXPECT_NEAR(got.length_rate_commanded()[u], expected.command->length_rate_commanded[i], 1e-9) << k;
      EXPECT_NEAR(got.force_feedforward()[u], expected.command->force_feedforward[i], 1e-9) << k;
    }
    ++compared;
  }
  EXPECT_EQ(compared, 300);
  // Acceptances are reported sparsely: the start of the goal and every 0.2 s of stamps, not 300 times.
  int reported = 0;
  for (const auto& [seq, s] : ik.statuses) reported += s.accepted() ? 1 : 0;
  EXPECT_GE(reported, 1) << "not even the start of the goal was reported";
  EXPECT_LE(reported, 10);
  EXPECT_TRUE(exited_with(ik.child().stop(), 0)) << ik.child().output();
}

TEST(IkProcess, BeforeAnyRigDescriptionEverySetpointIsAnsweredNoDescription) {
  IkUnderTest ik{82};
  ASSERT_TRUE(ik.connected()) << ik.child().output();
  std::vector<std::uint64_t> seqs;
  for (int k = 0; k < 3; ++k) seqs.push_back(ik.send(kStartNs + k * kPeriodNs, rest(kHome)));
  ASSERT_TRUE(ik.collect_until([&] { return ik.statuses.contains(seqs.back()); }, 10s)) << ik.child().output();
  for (const std::uint64_t seq : seqs) {
    ASSERT_TRUE(ik.statuses.contains(seq)) << seq;
    EXPECT_FALSE(ik.statuses[seq].accepted());
    EXPECT_EQ(ik.statuses[seq].reason(), tt::IK_REASON_NO_DESCRIPTION);
  }
  // Give a stray command the time to arrive before concluding there is none.
  ik.collect_until([] { return false; }, 300ms);
  EXPECT_TRUE(ik.commands.empty());
  EXPECT_TRUE(exited_with(ik.child().stop(), 0)) << ik.child().output();
}

// tt-planner accepts goals only while tt-ik says RUNNING on tt/health: so tt-ik must not say it before it can
// serve a setpoint. A description it refuses leaves it STARTING, saying why; a valid one makes it RUNNING.
TEST(IkProcess, HealthSaysStartingUntilAValidRigDescriptionThenRunning) {
  IkUnderTest ik{170};
  tt::dds::Participant watcher({.profile_file = TT_LOCAL_PROFILE, .profile = "tt_local", .domain_id = 170},
                               "ik-health-watcher");
  tt::dds::Reader<tt::HealthPubSubType> health(watcher, std::string(tt::topics::kHealth));
  std::vector<tt::Health> samples;
  const auto watch_for = [&](const std::function<bool(const tt::Health&)>& done, std::chrono::milliseconds timeout) {
    const auto deadline = SteadyClock::now() + timeout;
    for (;;) {
      bool hit = false;
      health.take_all([&](const tt::Health& h, const auto&) {
        if (h.process_name() != "tt-ik") return;
        samples.push_back(h);
        hit = hit || done(h);
      });
      if (hit) return true;
      if (SteadyClock::now() >= deadline) return false;
      std::this_thread::sleep_for(5ms);
    }
  };
  ASSERT_TRUE(ik.connected()) << ik.child().output();
  // Health comes every 0.25 s: 2.5 s without a description, every sample STARTING and saying why.
  watch_for([](const tt::Health&) { return false; }, 2500ms);
  ASSERT_GE(samples.size(), 5u) << ik.child().output();
  for (const tt::Health& h : samples) {
    EXPECT_TRUE(h.alive());
    EXPECT_EQ(h.mode(), tt::PROCESS_MODE_STARTING);
    EXPECT_EQ(h.last_error(), "waiting for the rig description");
  }

  // A hydraulic rig without valve and cylinder parameters: tt-ik refuses it and stays STARTING, saying so.
  tt::RigDescription refused = servo_paper_rig();
  refused.actuator_model(tt::ACTUATOR_MODEL_HYDRAULIC);
  refused.hydraulic().valve_gain(0.0);
  ik.describe(refused);
  ASSERT_TRUE(watch_for([](const tt::Health& h) { return h.last_error().find("refused") != std::string::npos; }, 3s))
      << ik.child().output();
  EXPECT_EQ(samples.back().mode(), tt::PROCESS_MODE_STARTING);
  EXPECT_NE(samples.back().last_error().find("valve_gain"), std::string::npos) << samples.back().last_error();

  // A valid description: RUNNING at once (a change of mode is published when it happens), no error left.
  const auto described = SteadyClock::now();
  ik.describe(servo_paper_rig());
  ASSERT_TRUE(watch_for([](const tt::Health& h) { return h.mode() == tt::PROCESS_MODE_RUNNING; }, 3s))
      << ik.child().output();
  EXPECT_LT(SteadyClock::now() - described, 900ms) << "RUNNING came with the periodic Health, not at once";
  EXPECT_EQ(samples.back().last_error(), "");
  // And it serves setpoints now.
  const std::uint64_t seq = ik.send(kStartNs, rest(kHome));
  ASSERT_TRUE(ik.answered(seq)) << ik.child().output();
  EXPECT_TRUE(ik.commands.contains(seq));
  EXPECT_TRUE(exited_with(ik.child().stop(), 0)) << ik.child().output();
}

TEST(IkProcess, SigtermStopsItPromptlyWithStatusZero) {
  IkUnderTest ik{83};
  ASSERT_TRUE(ik.connected()) << ik.child().output();
  ik.describe(servo_paper_rig());
  std::this_thread::sleep_for(200ms);  // inside its wait loop by now
  const auto sent = SteadyClock::now();
  ik.child().signal(SIGTERM);
  const auto status = ik.child().wait(5s);
  const auto took = std::chrono::duration_cast<std::chrono::milliseconds>(SteadyClock::now() - sent);
  EXPECT_TRUE(exited_with(status, 0)) << ik.child().output();
  EXPECT_LT(took.count(), 2000) << "took " << took.count() << " ms to stop";
}

TEST(IkProcess, BadOptionsExitWithStatusOne) {
  tt::test::ChildProcess bad_mode({TT_IK_EXECUTABLE, "--mode", "static", "--domain", "84"}, {}, "tt_ik_test_84.log");
  EXPECT_TRUE(exited_with(bad_mode.wait(15s), 1)) << bad_mode.output();
  EXPECT_NE(bad_mode.output().find("quasi-static"), std::string::npos) << bad_mode.output();
  tt::test::ChildProcess unknown({TT_IK_EXECUTABLE, "--payloud", "1", "--domain", "84"}, {}, "tt_ik_test_84b.log");
  EXPECT_TRUE(exited_with(unknown.wait(15s), 1)) << unknown.output();
}

}  // namespace
