// The estimate tt-bridge publishes, end to end without a network: BridgeCore (the bridge's cycle, whose
// estimate_pose calls tt::estimation) against tt-rig-emulator's Controller (the CVODE hydraulic plant behind
// the register map: lengths in 1 um counts with a +-1 count dither, rates in 1 um/s counts, pressures in Pa)
// in one 500 Hz loop. The bridge follows the exact feed-forward of eq. 31 / eq. 32 at full speed from rest
// (the start is a jolt the plant and the filter both ride out); the RigState's estimate is scored against the
// emulated plant's true centroid at the instant of the measurement over periods 3-4.

#include <algorithm>
#include <cstdio>
#include <limits>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "tt/bridge/bridge_core.hpp"
#include "tt/rig_emulator/controller.hpp"
#include "plant_run.hpp"

namespace tt::estimation {
namespace {

namespace mm = tt::modbus_map;
using oracle::Rig;

struct BridgeScore {
  int samples{0};
  int dynamic_samples{0};
  double error_max{0.0};
  double error_p50{0.0};
};

BridgeScore run_bridge(const feedforward::CentroidPath& path) {
  const feedforward::FeedForwardModel ff = oracle::feedforward_model(Rig::hydraulic);
  const dynamics::Model plant = oracle::plant_model(Rig::hydraulic, ff);
  const feedforward::PeriodicResult periodic =
      feedforward::find_periodic_orientation(ff, path, 0.0, 1.0, feedforward::OrientationState{});
  EXPECT_TRUE(periodic.converged);
  const feedforward::OrientationState start = feedforward::consistent_hydraulics(ff, periodic.state, path(0.0));
  const oracle::DenseFeedForward dense(ff, path, start, 4.2);

  rig_emulator::ControllerOptions co;
  co.model = plant;
  co.r_start_world = path(0.0).centroid.position;
  co.following_error_max = 1.0;  // the jolt of the start is not a fault here
  rig_emulator::Controller controller(co);

  bridge::BridgeConfig bc;
  bc.mechanism = plant.mechanism;
  bc.hydraulic = plant.actuator.hydraulic;
  bc.force_mismatch_max = 0.0;
  bc.force_mismatch_moving_max = 0.0;
  bc.following_error_max = 0.0;
  bc.round_trip_max = 0.0;
  bridge::BridgeCore core(bc);

  constexpr double kPeriod = 0.002;
  mm::HoldingImage holding{};
  bool have_holding = false;
  BridgeScore score;
  std::vector<double> errors;
  for (int k = 0; k <= 2000; ++k) {
    const double t = k * kPeriod;
    const auto t_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
    const mm::InputImage input = controller.step(t, have_holding ? std::span<const std::uint16_t>(holding)
                                                                 : std::span<const std::uint16_t>());
    const Vec3 truth = controller.simulator().state().r_world;
    if (k == 1) {
      EXPECT_EQ(core.on_request(tt::RIG_REQUEST_ENABLE, t_ns), "");
    }
    if (k >= 2) {
      const feedforward::Evaluation e = dense.at(t);
      tt::ActuatorCommand c;
      c.header().seq(static_cast<std::uint64_t>(k));
      c.header().stamp_ns(t_ns);
      c.length_commanded({e.length_commanded[0], e.length_commanded[1], e.length_commanded[2]});
      c.length_rate_commanded({e.length_commanded_rate[0], e.length_commanded_rate[1], e.length_commanded_rate[2]});
      c.force_feedforward({e.force[0], e.force[1], e.force[2]});
      core.on_command(c, t_ns, 0);
    }
    const bridge::CycleOutput out = core.cycle(t_ns, t_ns, mm::decode_status(input, core.range()));
    if (out.write) {
      holding = *out.write;
      have_holding = true;
    }
    if (!out.state || t < 2.0 - 1e-9) continue;
    EXPECT_EQ(out.state->mode(), tt::RIG_MODE_ENABLED) << out.state->fault_text();
    ++score.samples;
    if (out.state->pose_estimate_kind() == tt::POSE_ESTIMATE_DYNAMIC) ++score.dynamic_samples;
    const Vec3 r(out.state->position_estimate_base()[0], out.state->position_estimate_base()[1],
                 out.state->position_estimate_base()[2]);
    const double error = (r - truth).norm();
    errors.push_back(error);
    score.error_max = std::max(score.error_max, error);
  }
  std::sort(errors.begin(), errors.end());
  if (!errors.empty()) score.error_p50 = errors[errors.size() / 2];
  std::printf("bridge + emulator: %d samples (dynamic %d): error p50 %.4f mm, max %.4f mm\n", score.samples,
              score.dynamic_samples, score.error_p50 * 1e3, score.error_max * 1e3);
  return score;
}

// Measured over periods 3-4 (BridgeCore's default controller_cycle 1 ms as the stamps' uncertainty): eq. 31
// p50 0.044 mm, max 0.132 mm; eq. 32 p50 0.018 mm, max 0.054 mm. Bound: the 0.2 mm target.
TEST(BridgePathEstimate, HydraulicEmulatorEq31) {
  const BridgeScore s = run_bridge(feedforward::paper_eq31_path());
  EXPECT_EQ(s.samples, 1001);
  EXPECT_EQ(s.dynamic_samples, s.samples);
  EXPECT_LT(s.error_max, 2e-4);
}

TEST(BridgePathEstimate, HydraulicEmulatorEq32) {
  const BridgeScore s = run_bridge(feedforward::paper_eq32_path());
  EXPECT_EQ(s.samples, 1001);
  EXPECT_EQ(s.dynamic_samples, s.samples);
  EXPECT_LT(s.error_max, 2e-4);
}

}  // namespace
}  // namespace tt::estimation
