// tt-bridge against tt-rig-emulator as processes, with a fake command writer (label dds). Each test its own
// DDS domain (101..106) and Modbus port (15031..15036). Detection bounds are those of REGISTER_MAP.md plus
// process and scheduling slack.
#include <gtest/gtest.h>

#include <atomic>
#include <algorithm>
#include <csignal>
#include <vector>

#include "tt/dds/clock.hpp"

#include <spdlog/spdlog.h>

#include "rig_peer.hpp"

using namespace std::chrono_literals;
using tt::test::RigPeer;

namespace {

bool has_fault(const tt::RigState& s, std::uint32_t bit) {
  return s.mode() == tt::RIG_MODE_FAULT && (s.fault_flags() & bit) != 0;
}

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

TEST(BridgeProcess, DescribesItselfAsHardwareAndStartsDisabled) {
  auto emulator = tt::test::start_emulator("describe-emulator", 15031);
  auto bridge = tt::test::start_bridge("describe-bridge", 101, 15031);
  RigPeer peer(101);
  const auto d = peer.description(10s);
  ASSERT_TRUE(d) << bridge->output();
  EXPECT_EQ(d->backend(), tt::BACKEND_HARDWARE);
  EXPECT_EQ(d->actuator_model(), tt::ACTUATOR_MODEL_HYDRAULIC);
  const auto s = peer.wait_for([](const tt::RigState&) { return true; }, 10s);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->mode(), tt::RIG_MODE_DISABLED);
  EXPECT_TRUE(s->pose_valid());
  EXPECT_NEAR(s->position_estimate_base()[2], 0.5, 1e-4);
  // Commands while DISABLED are refused: never applied, never written.
  ASSERT_TRUE(peer.commands_reach_the_rig(10s)) << bridge->output();
  peer.stream({0.85, 0.85, 0.85}, 0.0, 200ms);
  const auto later = peer.wait_for([](const tt::RigState&) { return true; }, 2s);
  ASSERT_TRUE(later);
  EXPECT_EQ(later->last_command_seq(), 0U);
  EXPECT_EQ(emulator->output().find("enabled"), std::string::npos);
}

TEST(BridgeProcess, EmulatorKilledWhileMovingFaultsWritesNothingMoreAndNeedsAReset) {
  auto emulator = tt::test::start_emulator("kill-emulator-1", 15032);
  auto bridge = tt::test::start_bridge("kill-bridge", 102, 15032);
  RigPeer peer(102);
  const auto start = peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_DISABLED; }, 10s);
  ASSERT_TRUE(start) << bridge->output();
  peer.request(tt::RIG_REQUEST_ENABLE);
  ASSERT_TRUE(peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_ENABLED; }, 5s));

  // Move slowly; kill the controller in the middle.
  std::atomic<bool> kill_now{false};
  std::thread killer([&] {
    std::this_thread::sleep_for(500ms);
    emulator->signal(SIGKILL);
    kill_now = true;
  });
  const std::array<double, 3> l0 = start->length_measured();
  peer.stream(l0, 0.01, 1000ms);
  killer.join();
  const auto fault = peer.wait_for([](const tt::RigState& s) { return has_fault(s, tt::RIG_FAULT_COMMUNICATION); }, 2s);
  ASSERT_TRUE(fault) << bridge->output();
  EXPECT_FALSE(fault->pose_valid());
  const std::uint64_t seq_at_fault = fault->last_command_seq();
  EXPECT_GT(seq_at_fault, 0U);
  peer.stream(l0, 0.0, 300ms);  // commands after the fault are refused
  EXPECT_EQ(peer.latest()->last_command_seq(), seq_at_fault);

  // The controller comes back: the bridge reconnects, publishes measurements again, and stays in FAULT.
  emulator = tt::test::start_emulator("kill-emulator-2", 15032);
  const auto back = peer.wait_for([](const tt::RigState& s) { return s.pose_valid(); }, 5s);
  ASSERT_TRUE(back) << bridge->output();
  EXPECT_EQ(back->mode(), tt::RIG_MODE_FAULT);
  peer.request(tt::RIG_REQUEST_ENABLE);  // refused: a fault needs a reset
  peer.stream(back->length_measured(), 0.0, 500ms);
  const auto still = peer.latest();
  EXPECT_EQ(still->mode(), tt::RIG_MODE_FAULT);
  EXPECT_EQ(still->last_command_seq(), seq_at_fault);
  EXPECT_EQ(emulator->output().find("enabled"), std::string::npos) << "no axis enabled before the reset";

  peer.request(tt::RIG_REQUEST_RESET);
  ASSERT_TRUE(peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_DISABLED; }, 3s));
  peer.request(tt::RIG_REQUEST_ENABLE);
  const auto enabled = peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_ENABLED; }, 3s);
  ASSERT_TRUE(enabled);
  const std::uint64_t last = peer.stream(enabled->length_measured(), 0.0, 300ms);
  const auto applied = peer.wait_for([&](const tt::RigState& s) { return s.last_command_seq() == last; }, 2s);
  EXPECT_TRUE(applied);
  EXPECT_TRUE(tt::test::wait_for_log(*emulator, "controller axis 0: enabled", 2s));
}

TEST(BridgeProcess, FrozenTransducerFaultsWithinItsStaleTime) {
  const auto t0 = std::chrono::steady_clock::now();
  auto emulator = tt::test::start_emulator("freeze-emulator", 15033, {"--fault", "freeze:1@2"});
  auto bridge = tt::test::start_bridge("freeze-bridge", 103, 15033);
  RigPeer peer(103);
  ASSERT_TRUE(peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_DISABLED; }, 10s));
  const auto fault = peer.wait_for([](const tt::RigState& s) { return has_fault(s, tt::RIG_FAULT_CONTROLLER); }, 5s);
  ASSERT_TRUE(fault) << bridge->output();
  const double detected = since(t0) - 2.0;
  spdlog::info("frozen transducer reported {:.3f} s after the fault (bound 0.2 s stale time)", detected);
  EXPECT_NE(fault->fault_text().find("axis 1 length transducer frozen"), std::string::npos) << fault->fault_text();
  EXPECT_GT(detected, 0.2);
  EXPECT_LT(detected, 0.2 + 0.5);
}

TEST(BridgeProcess, BrokenSpringFaultsAtRest) {
  const auto t0 = std::chrono::steady_clock::now();
  auto emulator = tt::test::start_emulator("spring-emulator", 15034, {"--fault", "break:0@2"});
  auto bridge = tt::test::start_bridge("spring-bridge", 104, 15034);
  RigPeer peer(104);
  ASSERT_TRUE(peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_DISABLED; }, 10s));
  const auto fault = peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_FAULT; }, 5s);
  ASSERT_TRUE(fault) << bridge->output();
  const double detected = since(t0) - 2.0;
  spdlog::info("broken spring reported {:.3f} s after the fault: {}", detected, fault->fault_text());
  EXPECT_EQ(fault->fault_flags(), tt::RIG_FAULT_FORCE_LIMIT) << fault->fault_text();
  EXPECT_GT(detected, 0.1);
  EXPECT_LT(detected, 1.0);
}

TEST(BridgeProcess, StaleControllerHeartbeatFaults) {
  const auto t0 = std::chrono::steady_clock::now();
  auto emulator = tt::test::start_emulator("hang-emulator", 15035, {"--fault", "hang@2"});
  // Heartbeat 0.1 s, shorter than the 0.2 s the frozen-transducer check needs (a hung controller also stops
  // its lengths).
  auto bridge = tt::test::start_bridge("hang-bridge", 105, 15035, {}, "0.1");
  RigPeer peer(105);
  ASSERT_TRUE(peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_DISABLED; }, 10s));
  const auto fault = peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_FAULT; }, 5s);
  ASSERT_TRUE(fault) << bridge->output();
  const double detected = since(t0) - 2.0;
  spdlog::info("stale heartbeat reported {:.3f} s after the controller hung (bound 0.1 s here)", detected);
  EXPECT_EQ(fault->fault_flags(), tt::RIG_FAULT_CONTROLLER);
  EXPECT_NE(fault->fault_text().find("heartbeat"), std::string::npos);
  EXPECT_GT(detected, 0.1);
  EXPECT_LT(detected, 0.1 + 0.4);
}

TEST(BridgeProcess, OutOfRangeRegisterValueIsRejectedAndTheAxesDisabled) {
  auto emulator = tt::test::start_emulator("corrupt-emulator", 15036, {"--fault", "corrupt:2@3"});
  auto bridge = tt::test::start_bridge("corrupt-bridge", 106, 15036);
  RigPeer peer(106);
  ASSERT_TRUE(peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_DISABLED; }, 10s));
  peer.request(tt::RIG_REQUEST_ENABLE);
  const auto enabled = peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_ENABLED; }, 3s);
  ASSERT_TRUE(enabled);
  std::thread writer([&] { peer.stream(enabled->length_measured(), 0.0, 3000ms); });
  // Waits for this cause (a starved process on a loaded host may have faulted the rig for another one first).
  const auto fault = peer.wait_for(
      [](const tt::RigState& s) {
        return s.mode() == tt::RIG_MODE_FAULT && s.fault_text().find("register value rejected") != std::string::npos;
      },
      6s);
  writer.join();
  ASSERT_TRUE(fault) << bridge->output();
  EXPECT_NE(fault->fault_flags() & tt::RIG_FAULT_CONTROLLER, 0U);
  EXPECT_NE(fault->fault_text().find("register value rejected: axis 2 measured length"), std::string::npos)
      << fault->fault_text();
  EXPECT_TRUE(tt::test::wait_for_log(*emulator, "controller axis 2: disabled", 2s)) << emulator->output();
}

TEST(BridgeProcess, RefusedDroppedAndSlowConnectionsFaultAndAreRetried) {
  const auto t0 = std::chrono::steady_clock::now();
  auto emulator = tt::test::start_emulator("conn-emulator", 15037,
                                           {"--fault", "refuse@0+1.5", "--fault", "drop@3", "--fault", "latency:60@5"});
  auto bridge = tt::test::start_bridge("conn-bridge", 107, 15037);
  RigPeer peer(107);
  // Refused for 1.5 s: unconfigured (nothing published), retried with backoff of at most 2 s.
  const auto s = peer.wait_for([](const tt::RigState& x) { return x.mode() == tt::RIG_MODE_DISABLED; }, 10s);
  ASSERT_TRUE(s) << bridge->output();
  const double connected = since(t0);
  EXPECT_GT(connected, 1.5);
  EXPECT_LT(connected, 1.5 + 2.0 + 1.0);
  // Dropped at 3 s: FAULT, reconnected, still FAULT.
  const auto dropped = peer.wait_for([](const tt::RigState& x) { return has_fault(x, tt::RIG_FAULT_COMMUNICATION); }, 4s);
  ASSERT_TRUE(dropped) << bridge->output();
  EXPECT_GT(since(t0), 3.0);
  const auto back = peer.wait_for([](const tt::RigState& x) { return x.pose_valid(); }, 3s);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->mode(), tt::RIG_MODE_FAULT);
  peer.request(tt::RIG_REQUEST_RESET);
  ASSERT_TRUE(peer.wait_for([](const tt::RigState& x) { return x.mode() == tt::RIG_MODE_DISABLED; }, 2s));
  // Replies 60 ms late from 5 s on, beyond the bridge's 20 ms response timeout: FAULT again.
  const auto slow = peer.wait_for([](const tt::RigState& x) { return has_fault(x, tt::RIG_FAULT_COMMUNICATION); }, 6s);
  ASSERT_TRUE(slow) << bridge->output();
  EXPECT_GT(since(t0), 5.0);
}

// ---- End to end through both processes: stuck valve, late replies, a spring breaking while moving (domains
// 140..143, Modbus ports 15040..15043). ----

namespace {

/// Median of `x` (copied).
double median(std::vector<double> x) {
  if (x.empty()) return 0.0;
  std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2), x.end());
  return x[x.size() / 2];
}

/// Enables the rig and streams a move of all three axes at `rate` from the measured lengths (the feed-forward
/// the unloaded statics' k l) on a thread until `stop` or `duration`; returns the steady time the stream
/// started.
struct Mover {
  std::atomic<bool> stop{false};
  std::chrono::system_clock::time_point started{};
  std::thread thread{};
  Mover(RigPeer& peer, double rate, std::chrono::milliseconds duration) {
    const auto enabled = peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_ENABLED; }, 5s);
    if (!enabled) throw std::runtime_error("the rig did not enable");
    started = std::chrono::system_clock::now();
    const std::array<double, 3> l0 = enabled->length_measured();
    thread = std::thread([this, &peer, l0, rate, duration] { peer.stream(l0, rate, duration, 100.0, &stop); });
  }
  ~Mover() {
    stop = true;
    if (thread.joinable()) thread.join();
  }
  Mover(const Mover&) = delete;
  Mover& operator=(const Mover&) = delete;
};

}  // namespace

TEST(BridgeProcess, StuckValveTripsTheControllersFollowingErrorAndTheFaultCodeReachesRigState) {
  // The controller's own check (20 mm for 50 ms, the default) sees the stuck axis first; the bridge reports
  // the axis's fault code. At 50 mm/s the target leaves a stuck axis 20 mm behind 0.4 s after it sticks.
  auto emulator = tt::test::start_emulator("stick-emulator", 15040, {"--fault", "stick:0@4"});
  auto bridge = tt::test::start_bridge("stick-bridge", 140, 15040);
  RigPeer peer(140);
  ASSERT_TRUE(peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_DISABLED; }, 10s));
  peer.request(tt::RIG_REQUEST_ENABLE);
  Mover mover(peer, 0.05, 5500ms);
  const auto fault = peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_FAULT; }, 8s);
  const auto arrived = std::chrono::system_clock::now();
  ASSERT_TRUE(fault) << bridge->output() << emulator->output();
  const auto stuck = tt::test::logged_at(*emulator, "fault injected");
  ASSERT_TRUE(stuck) << emulator->output();
  const double detected = tt::test::seconds_between(std::max(*stuck, mover.started), arrived);
  spdlog::info("stuck valve (moving at 50 mm/s) reported {:.3f} s after it stuck: {}", detected, fault->fault_text());
  EXPECT_NE(fault->fault_flags() & tt::RIG_FAULT_CONTROLLER, 0U);
  EXPECT_NE(fault->fault_text().find("servo controller axis 0: following error"), std::string::npos)
      << fault->fault_text();
  EXPECT_GT(detected, 0.4 + 0.05 - 0.01);  // 20 mm at 50 mm/s, for 50 ms (less the log's 1 ms resolution)
  EXPECT_LT(detected, 0.4 + 0.05 + 0.5);
  EXPECT_TRUE(tt::test::wait_for_log(*emulator, "controller axis 1: disabled", 2s))
      << "the bridge disables the other axes: " << emulator->output();
}

TEST(BridgeProcess, StuckValveFaultsOnTheBridgesOwnFollowingErrorWhenTheControllersIsLoose) {
  // A controller whose own check is loose (0.5 m here): the bridge's check (30 mm for 0.1 s) catches the
  // stuck axis 0.6 s + 0.1 s after it sticks at 50 mm/s, and the controller never reports a fault.
  auto emulator = tt::test::start_emulator("stick-loose-emulator", 15041,
                                           {"--fault", "stick:0@4", "--following-error", "0.5"});
  auto bridge = tt::test::start_bridge("stick-loose-bridge", 141, 15041);
  RigPeer peer(141);
  ASSERT_TRUE(peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_DISABLED; }, 10s));
  peer.request(tt::RIG_REQUEST_ENABLE);
  Mover mover(peer, 0.05, 6000ms);
  const auto fault = peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_FAULT; }, 8s);
  const auto arrived = std::chrono::system_clock::now();
  ASSERT_TRUE(fault) << bridge->output() << emulator->output();
  const auto stuck = tt::test::logged_at(*emulator, "fault injected");
  ASSERT_TRUE(stuck) << emulator->output();
  const double detected = tt::test::seconds_between(std::max(*stuck, mover.started), arrived);
  spdlog::info("stuck valve, loose controller check: the bridge reported {:.3f} s after it stuck: {}", detected,
               fault->fault_text());
  EXPECT_EQ(fault->fault_flags(), tt::RIG_FAULT_CONTROLLER) << fault->fault_text();
  EXPECT_NE(fault->fault_text().find("axis 0 does not follow"), std::string::npos) << fault->fault_text();
  EXPECT_GT(detected, 0.6 + 0.1 - 0.01);
  EXPECT_LT(detected, 0.6 + 0.1 + 0.5);
  EXPECT_TRUE(tt::test::wait_for_log(*emulator, "controller axis 0: disabled", 2s)) << emulator->output();
  EXPECT_EQ(emulator->output().find("following error"), std::string::npos) << emulator->output();
}

TEST(BridgeProcess, LateRepliesShowInTheStateStampsAndFaultPastTheRoundTripBound) {
  // Replies 4 ms late from the start (under the 10 ms bound): the rig runs, but each cycle's read and write
  // both wait, so states are stamped at least 8 ms apart, and each is stamped at the middle of its read, so it
  // is at least 2 + 4 ms old when it is published after the write (a stamp taken when the reply arrived
  // would be 4 ms old: the minimum tells them apart; load only adds). From 5 s on, 14 ms late (over the
  // bound, under the 20 ms response timeout): FAULT (communication) 0.2 s later.
  const auto t0 = std::chrono::steady_clock::now();
  auto emulator = tt::test::start_emulator("late-emulator", 15042, {"--fault", "latency:4@0+5", "--fault", "latency:14@5"});
  auto bridge = tt::test::start_bridge("late-bridge", 142, 15042);
  RigPeer peer(142);
  ASSERT_TRUE(peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_DISABLED; }, 10s));
  std::vector<double> age_ms;
  std::vector<double> period_ms;
  std::int64_t previous_stamp = 0;
  const auto window_end = t0 + 4500ms;
  while (std::chrono::steady_clock::now() < window_end) {
    (void)peer.wait_for(
        [&](const tt::RigState& s) {
          age_ms.push_back(1e-6 * static_cast<double>(tt::dds::wall_now_ns() - s.header().stamp_ns()));
          // (A repeated measurement keeps its stamp: periods between distinct ones.)
          if (previous_stamp != 0 && s.header().stamp_ns() != previous_stamp)
            period_ms.push_back(1e-6 * static_cast<double>(s.header().stamp_ns() - previous_stamp));
          previous_stamp = s.header().stamp_ns();
          EXPECT_NE(s.mode(), tt::RIG_MODE_FAULT) << s.fault_text();
          return false;
        },
        50ms);
  }
  ASSERT_GT(age_ms.size(), 50U);
  const double age_min = *std::min_element(age_ms.begin(), age_ms.end());
  const double period_min = *std::min_element(period_ms.begin(), period_ms.end());
  spdlog::info("replies 4 ms late: {} states, age at arrival min {:.2f} ms, median {:.2f} ms; stamp period min "
               "{:.2f} ms, median {:.2f} ms",
               age_ms.size(), age_min, median(age_ms), period_min, median(period_ms));
  EXPECT_GE(age_min, 6.0 - 0.3);
  EXPECT_GE(period_min, 8.0 - 0.3);
  const auto fault = peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_FAULT; }, 5s);
  const auto arrived = std::chrono::system_clock::now();
  ASSERT_TRUE(fault) << bridge->output();
  // The server applies the latency from the first request after 5 s since its start ("serving" is logged
  // as it starts).
  const auto serving = tt::test::logged_at(*emulator, "serving the register map");
  ASSERT_TRUE(serving) << emulator->output();
  const double detected = tt::test::seconds_between(*serving, arrived) - 5.0;
  spdlog::info("replies 14 ms late reported {:.3f} s after they began: {}", detected, fault->fault_text());
  EXPECT_EQ(fault->fault_flags(), tt::RIG_FAULT_COMMUNICATION) << fault->fault_text();
  EXPECT_NE(fault->fault_text().find("replies late: Modbus round trip 1"), std::string::npos) << fault->fault_text();
  EXPECT_GT(detected, 0.2);
  EXPECT_LT(detected, 0.2 + 0.5);
}

TEST(BridgeProcess, BrokenSpringFaultsWhileMoving) {
  // Moving at 10 mm/s (twice the 5 mm/s rest speed: the at-rest check cannot see it) with the statics'
  // feed-forward; spring 0 breaks at 6 s: the measured forces leave the feed-forward, FAULT (force limit).
  const auto t0 = std::chrono::system_clock::now();
  constexpr double kBreakAt = 6.0;
  auto emulator = tt::test::start_emulator("spring-moving-emulator", 15043, {"--fault", "break:0@6"});
  auto bridge = tt::test::start_bridge("spring-moving-bridge", 143, 15043);
  RigPeer peer(143);
  ASSERT_TRUE(peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_DISABLED; }, 10s));
  peer.request(tt::RIG_REQUEST_ENABLE);
  Mover mover(peer, 0.01, 9000ms);
  ASSERT_LT(tt::test::seconds_between(t0, mover.started), kBreakAt - 0.5) << "start-up too slow";
  std::optional<tt::RigState> before;
  const auto fault = peer.wait_for(
      [&](const tt::RigState& s) {
        if (s.mode() != tt::RIG_MODE_FAULT) before = s;
        return s.mode() == tt::RIG_MODE_FAULT;
      },
      10s);
  const auto arrived = std::chrono::system_clock::now();
  ASSERT_TRUE(fault) << bridge->output();
  const auto broken = tt::test::logged_at(*emulator, "fault injected");
  ASSERT_TRUE(broken) << emulator->output();
  const double detected = tt::test::seconds_between(*broken, arrived);
  spdlog::info("spring broken at 10 mm/s reported {:.3f} s after it broke: {}", detected, fault->fault_text());
  EXPECT_EQ(fault->fault_flags(), tt::RIG_FAULT_FORCE_LIMIT) << fault->fault_text();
  EXPECT_NE(fault->fault_text().find("feed-forward while moving"), std::string::npos) << fault->fault_text();
  ASSERT_TRUE(before);
  for (int i = 0; i < 3; ++i)
    EXPECT_GT(std::abs(before->length_rate_measured()[static_cast<std::size_t>(i)]), 0.005) << "moving at the fault";
  EXPECT_GT(detected, 0.1 - 0.01);
  EXPECT_LT(detected, 0.1 + 0.5);
}
