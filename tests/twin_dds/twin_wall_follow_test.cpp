// tt-twin in wall-clock time follows the command stream as tt-bridge does (tt::rig::CommandFollower): a late
// stream is extrapolated from the instant its commands are for along their parabola, then its tangent, until the
// command timeout faults the rig. Rigid actuators, so the true actuator lengths on TwinTruth are the followed
// target; the oracle is the closed form of the extrapolation. Domain 180 (label dds).

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <sys/wait.h>

#include "child_process.hpp"
#include "external_cause.hpp"
#include "tt/convert/vector.hpp"
#include "tt/core/mechanism.hpp"
#include "tt/dds/clock.hpp"
#include "tt/dds/endpoint.hpp"
#include "tt/dds/participant.hpp"
#include "tt/msgs/ActuatorCommandPubSubTypes.h"
#include "tt/msgs/RigControlPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/TwinTruthPubSubTypes.h"
#include "tt/msgs/topics.hpp"

namespace {

using namespace std::chrono_literals;
using tt::Vec3;

constexpr int kDomain = 180;

tt::ActuatorCommand command(std::int64_t stamp_ns, const Vec3& length, const Vec3& rate) {
  tt::ActuatorCommand c;
  c.header().stamp_ns(stamp_ns);
  c.length_commanded(tt::convert::to_array(length));
  c.length_rate_commanded(tt::convert::to_array(rate));
  return c;
}

}  // namespace

TEST(TwinWallClock, ALateStreamIsFollowedAlongItsParabolaThenItsTangentUntilTheTimeoutFaults) {
  tt::test::ChildProcess twin({TT_TWIN_EXECUTABLE, "--domain", std::to_string(kDomain), "--time-base", "wall",
                               "--actuator", "rigid", "--enabled", "--command-timeout", "0.2"},
                              {{"TT_DDS_PROFILE_FILE", TT_LOCAL_PROFILE},
                               {"TT_DDS_PROFILE", "tt_local"},
                               {"TT_LOG_LEVEL", "info"},
                               {"TT_MECHANISM_FILE", ""}},
                              "tt_twin_wall_follow_test.log");
  tt::dds::Participant participant({.profile_file = TT_LOCAL_PROFILE, .profile = "tt_local", .domain_id = kDomain},
                                   "twin-wall-test");
  tt::dds::Writer<tt::ActuatorCommandPubSubType> commands(participant, std::string(tt::topics::kActuatorCommand));
  tt::dds::Writer<tt::RigControlPubSubType> control(participant, std::string(tt::topics::kRigControl));
  tt::dds::Reader<tt::RigStatePubSubType> states(participant, std::string(tt::topics::kRigState));
  tt::dds::Reader<tt::TwinTruthPubSubType> truths(participant, std::string(tt::topics::kTwinTruth));
  ASSERT_TRUE(commands.wait_for_readers(1, 20s) && control.wait_for_readers(1, 20s) && truths.wait_for_writers(1, 20s))
      << twin.output();

  std::map<std::int64_t, Vec3> length_true;  // TwinTruth.actuator_length by stamp (wall clock) [m]
  auto collect = [&](std::chrono::milliseconds duration, std::size_t enough) {
    // (TwinTruth is best effort with a short history: taken as it comes.)
    for (const auto until = std::chrono::steady_clock::now() + duration;
         length_true.size() < enough && std::chrono::steady_clock::now() < until;) {
      truths.take_all([&](const tt::TwinTruth& t, const auto&) {
        length_true[t.header().stamp_ns()] = tt::convert::to_eigen(t.actuator_length());
      });
      std::this_thread::sleep_for(1ms);
    }
  };

  // The closed form from the instant the second command is for, tau after it: the parabola for 50 ms
  // (kAccelerationHold), then its tangent, until the command timeout (0.2 s) faults the rig, which then holds.
  // Checked once the 30 ms blend of the second command's arrival (a few um) has passed. A first-order hold from
  // the stamp would be 3.75 mm short at tau = 0.1 s and 8.0 mm at tau = 0.185 s.
  const double a = 1.0;  // [m/s^2]
  const double r0 = 0.004, r1 = r0 + a * 2e-3, l1_offset = 0.5 * (r0 + r1) * 2e-3;
  auto expected = [&](double tau) {
    const double s = std::min(tau, 0.05);
    return l1_offset + r1 * tau + a * s * (tau - 0.5 * s);
  };

  // Too few truth samples to judge (fewer than 30 of the 70 the twin's 500 Hz gives in the 140 ms window) is a
  // failure, unless the test saw a cause outside the project while it measured: the kernel dropped UDP
  // datagrams, or tt-twin or this test waited more than 50 ms for a CPU (25 ticks). Then the attempt is run once
  // more from where the rig holds, saying so (`RETRY:`).
  bool judged = false;
  for (int attempt = 1; attempt <= 2 && !judged; ++attempt) {
    if (attempt > 1) {  // the attempt before ended in the command-timeout fault
      for (const tt::RigRequest r : {tt::RIG_REQUEST_RESET, tt::RIG_REQUEST_ENABLE}) {
        tt::RigControl c;
        c.request(r);
        c.reason("twin_wall_follow_test: next attempt");
        ASSERT_TRUE(control.write(c));
        std::this_thread::sleep_for(100ms);
      }
    }
    length_true.clear();
    collect(10s, 20);  // the truth flows
    ASSERT_FALSE(length_true.empty()) << twin.output();
    const Vec3 l_rest = length_true.rbegin()->second;  // where the rigid actuators stand (held)
    length_true.clear();

    // Two commands on l(t) = l_rest + r0 (t - t0) + a (t - t0)^2 / 2, 2 ms apart, both already late when sent
    // (the second by 4 ms), then nothing.
    const tt::test::ExternalCause cause({twin.pid(), ::getpid()});
    const std::int64_t t1 = tt::dds::wall_now_ns() - 4'000'000, t0 = t1 - 2'000'000;
    tt::ActuatorCommand c0 = command(t0, l_rest, Vec3::Constant(r0));
    tt::ActuatorCommand c1 = command(t1, l_rest + Vec3::Constant(l1_offset), Vec3::Constant(r1));
    ASSERT_TRUE(commands.write(c0));
    ASSERT_TRUE(commands.write(c1));
    collect(600ms, std::numeric_limits<std::size_t>::max());

    int checked = 0;
    double error_max = 0.0;
    for (const auto& [stamp, length] : length_true) {
      const double tau = static_cast<double>(stamp - t1) * 1e-9;
      if (tau < 0.045 || tau > 0.185) continue;
      for (int i = 0; i < 3; ++i) error_max = std::max(error_max, std::abs(length[i] - l_rest[i] - expected(tau)));
      ++checked;
    }
    if (checked < 30) {
      const std::string evidence = cause.evidence(0.05);
      ASSERT_FALSE(evidence.empty() || attempt == 2)
          << checked << " TwinTruth samples from 45 to 185 ms after the command (" << length_true.size()
          << " in all), and no cause outside the project seen" << (evidence.empty() ? "" : " (second attempt)")
          << ": " << evidence << "\n" << twin.output();
      std::printf("RETRY: %d TwinTruth samples from 45 to 185 ms after the command: %s\n", checked, evidence.c_str());
      continue;
    }
    judged = true;
    std::printf("parabola then tangent: max deviation %.3g m over %d TwinTruth samples\n", error_max, checked);
    // Measured 5.2e-9 .. 6.8e-9 m (3 runs, load average 7, 2 cores), and 5.6e-5 m once in a clean-clone CI run
    // on the quiet machine (cause not found yet: a tick whose instant and stamp differ by ~1 ms at < 0.06 m/s).
    // Bound: about three times that worst figure; an extrapolation error shows in millimetres (a first-order
    // hold: 3.75 mm).
    EXPECT_LT(error_max, 1.5e-4) << "largest deviation from the parabola, then tangent [m], " << checked << " samples";
  }
  ASSERT_TRUE(judged);

  std::optional<tt::RigState> last;
  states.take_all([&](const tt::RigState& s, const auto&) { last = s; });
  ASSERT_TRUE(last);
  // The stream stopped while moving: the command-timeout fault.
  EXPECT_EQ(last->mode(), tt::RIG_MODE_FAULT) << last->fault_text();
  EXPECT_NE(last->fault_flags() & tt::RIG_FAULT_COMMAND_TIMEOUT, 0u) << last->fault_text();
  const int status = twin.stop();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << twin.output();
}
