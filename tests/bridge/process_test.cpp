// tt-bridge against tt-rig-emulator as processes, with a fake command writer (label dds). Each test its own
// DDS domain (101..106) and Modbus port (15031..15036). Detection bounds are those of REGISTER_MAP.md plus
// process and scheduling slack.
#include <gtest/gtest.h>

#include <atomic>
#include <csignal>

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
