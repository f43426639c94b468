// The test rig's truth (label dds, domain 145, Modbus port 15045): tt-rig-emulator publishes its plant's true
// state as tt::TwinTruth on tt/twin/truth, and that truth is the plant the bridge measures. Oracles: the bridge's
// measured lengths (the same plant through the register map and its 1 um transducer dither), the closed-form
// forward kinematics and the unloaded statics f = k l of the core (at rest), the wall clock (stamps).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>

#include "rig_peer.hpp"
#include "tt/core/kinematics.hpp"
#include "tt/core/mechanism.hpp"
#include "tt/msgs/TwinTruthPubSubTypes.h"

using namespace std::chrono_literals;
using tt::test::RigPeer;

namespace {

constexpr int kDomain = 145;
constexpr int kPort = 15045;

tt::Vec3 vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

/// Truth samples by stamp, drained from the reader.
class TruthLog {
 public:
  explicit TruthLog(tt::dds::Participant& participant) : reader_(participant, std::string(tt::topics::kTwinTruth)) {}
  void drain() {
    reader_.take_all([this](const tt::TwinTruth& t, const auto&) {
      writer_ids_.push_back(t.header().writer_id());
      samples_[t.header().stamp_ns()] = t;
    });
  }
  [[nodiscard]] const std::map<std::int64_t, tt::TwinTruth>& samples() const { return samples_; }
  [[nodiscard]] const std::vector<std::string>& writer_ids() const { return writer_ids_; }
  /// The true actuator lengths at `stamp_ns`, linear between the two samples around it (nullopt outside, or
  /// when they are more than 5 ms apart).
  [[nodiscard]] std::optional<tt::Vec3> length_at(std::int64_t stamp_ns) const {
    const auto after = samples_.lower_bound(stamp_ns);
    if (after == samples_.end() || after == samples_.begin()) return std::nullopt;
    const auto before = std::prev(after);
    const double span = static_cast<double>(after->first - before->first);
    if (span > 5e6) return std::nullopt;
    const double w = static_cast<double>(stamp_ns - before->first) / span;
    return (1.0 - w) * vec(before->second.actuator_length()) + w * vec(after->second.actuator_length());
  }

 private:
  tt::dds::Reader<tt::TwinTruthPubSubType> reader_;
  std::map<std::int64_t, tt::TwinTruth> samples_;
  std::vector<std::string> writer_ids_;
};

}  // namespace

TEST(EmulatorTruth, IsThePlantTheBridgeMeasuresAtRestAndMoving) {
  auto emulator = tt::test::start_emulator("truth-emulator", kPort,
                                           {"--truth-rate", "500", "--domain", std::to_string(kDomain),
                                            "--profile-file", TT_LOCAL_PROFILE});
  auto bridge = tt::test::start_bridge("truth-bridge", kDomain, kPort, {"--controller-period", "0.001"});
  RigPeer peer(kDomain);
  tt::dds::Participant participant(tt::test::dds_options(kDomain), "truth-test");
  TruthLog truth(participant);
  ASSERT_TRUE(peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_DISABLED; }, 10s))
      << bridge->output();
  EXPECT_TRUE(tt::test::wait_for_log(*emulator, "a test rig's truth for scoring, never read by the control path", 1s));

  // The truth reader matched: the emulator's first sample arrived.
  const auto matched_until = std::chrono::steady_clock::now() + 5s;
  while (truth.samples().empty() && std::chrono::steady_clock::now() < matched_until) {
    std::this_thread::sleep_for(10ms);
    truth.drain();
  }
  ASSERT_FALSE(truth.samples().empty()) << "no truth from the emulator: " << emulator->output();
  // At rest: half a second of states and truth.
  std::vector<tt::RigState> rest;
  const auto rest_until = std::chrono::steady_clock::now() + 500ms;
  while (std::chrono::steady_clock::now() < rest_until)
    (void)peer.wait_for([&](const tt::RigState& s) { rest.push_back(s); return false; }, 20ms);
  truth.drain();
  ASSERT_GT(truth.samples().size(), 200U) << "500 Hz for 0.5 s";
  for (const std::string& id : truth.writer_ids()) ASSERT_EQ(id, "tt-rig-emulator (test rig truth)");
  // Stamps on the run's wall clock, 2 ms apart (500 Hz from a 1 kHz controller cycle).
  const std::int64_t now = tt::dds::wall_now_ns();
  EXPECT_LT(std::abs(static_cast<double>(now - truth.samples().rbegin()->first)) * 1e-9, 0.2);
  std::vector<double> spacing;
  for (auto it = std::next(truth.samples().begin()); it != truth.samples().end(); ++it)
    spacing.push_back(static_cast<double>(it->first - std::prev(it)->first) * 1e-9);
  std::sort(spacing.begin(), spacing.end());
  EXPECT_NEAR(spacing[spacing.size() / 2], 0.002, 1e-6);

  const tt::Mechanism mechanism = tt::paper_mechanism();
  double worst_fk = 0.0;
  double worst_statics = 0.0;
  for (const auto& [stamp, t] : truth.samples()) {
    const tt::Vec3 l = vec(t.actuator_length());
    const std::optional<tt::Vec3> r = tt::forward_kinematics(mechanism, l);
    ASSERT_TRUE(r);
    worst_fk = std::max(worst_fk, (*r - vec(t.position_base())).norm());
    worst_statics = std::max(worst_statics, (vec(t.actuator_force()) - mechanism.k * l).cwiseAbs().maxCoeff());
    EXPECT_GT(vec(t.cable_tension()).minCoeff(), 0.0);
  }
  // Started at rest in equilibrium at (0, 0, 0.5): the closed forms hold to the integrator's tolerance.
  spdlog::info("at rest: truth vs forward kinematics of its lengths max {:.2e} m, forces vs k l max {:.2e} N",
               worst_fk, worst_statics);
  EXPECT_LT(worst_fk, 1e-6);
  EXPECT_LT(worst_statics, 0.05);
  EXPECT_NEAR(truth.samples().rbegin()->second.position_base()[2], 0.5, 1e-6);
  // The bridge measures the same lengths through the registers: 1 um counts with a +-1 count dither.
  ASSERT_GT(rest.size(), 100U);
  double worst_rest = 0.0;
  int compared_rest = 0;
  for (const tt::RigState& s : rest) {
    const std::optional<tt::Vec3> l = truth.length_at(s.header().stamp_ns());
    if (!l) continue;
    worst_rest = std::max(worst_rest, (vec(s.length_measured()) - *l).cwiseAbs().maxCoeff());
    ++compared_rest;
  }
  ASSERT_GT(compared_rest, 100);
  spdlog::info("at rest: bridge measurement vs truth over {} states: max {:.2f} um", compared_rest, worst_rest * 1e6);
  EXPECT_LT(worst_rest, 2.0e-6) << "one count of dither plus the count's rounding";

  // Moving: a 10 mm/s ramp of all three actuators for 1 s. Each measurement against the truth at its stamp.
  peer.request(tt::RIG_REQUEST_ENABLE);
  ASSERT_TRUE(peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_ENABLED; }, 5s));
  const tt::Vec3 l0 = vec(peer.latest()->length_measured());
  std::vector<tt::RigState> moving;
  std::atomic<bool> done{false};
  std::thread collect([&] {
    while (!done) (void)peer.wait_for([&](const tt::RigState& s) { moving.push_back(s); return false; }, 20ms);
  });
  constexpr double kRate = 0.01;
  peer.stream({l0[0], l0[1], l0[2]}, kRate, 1000ms, mechanism.k);
  done = true;
  collect.join();
  truth.drain();
  double worst_moving = 0.0;
  int compared_moving = 0;
  for (const tt::RigState& s : moving) {
    if (s.mode() != tt::RIG_MODE_ENABLED || vec(s.length_rate_measured()).cwiseAbs().minCoeff() < 0.5 * kRate) continue;
    const std::optional<tt::Vec3> l = truth.length_at(s.header().stamp_ns());
    if (!l) continue;
    worst_moving = std::max(worst_moving, (vec(s.length_measured()) - *l).cwiseAbs().maxCoeff());
    ++compared_moving;
  }
  ASSERT_GT(compared_moving, 200) << "500 Hz for most of the second (the ramp takes ~0.1 s to reach its rate)";
  // With --controller-period the bridge stamps a measurement at the controller cycle that took it (the heartbeat
  // counts cycles), not at its Modbus read (up to a 1 ms cycle later, more when that cycle runs late): measured
  // 2.3..6.3 um at 10 mm/s with it, 7.4..9.2 um without (stamped at the read), and 12.9 um once in a clean-clone
  // CI run. Bound: twice that worst figure.
  spdlog::info("moving at {} mm/s: bridge measurement vs truth at its stamp over {} states: max {:.1f} um", kRate * 1e3,
               compared_moving, worst_moving * 1e6);
  EXPECT_LT(worst_moving, 26e-6);
  EXPECT_EQ(peer.latest()->mode(), tt::RIG_MODE_ENABLED) << peer.latest()->fault_text();
}
