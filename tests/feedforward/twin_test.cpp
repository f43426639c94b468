// The feed-forward drives the project's own CVODE twin (tt::dynamics, servo model): a third implementation of
// the platform dynamics, integrated with BDF at tight tolerances, must stay on the path too.

#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tt/dynamics/simulator.hpp"
#include "tt/feedforward/feedforward.hpp"
#include "tt/feedforward/periodic.hpp"

namespace tt::feedforward {
namespace {

std::string sci(double x) {
  std::ostringstream out;
  out << std::scientific << x;
  return out.str();
}

/// The feed-forward as a function of any time (CVODE asks for times out of order, also backwards while it
/// retries a step): orientation states stored on a fine grid, each query integrated from the grid point below.
class DenseFeedForward {
 public:
  DenseFeedForward(FeedForwardModel model, CentroidPath path, const OrientationState& start, double t_end)
      : model_(std::move(model)), path_(std::move(path)), t0_(start.time) {
    OrientationState s = start;
    grid_.push_back(s);
    while (s.time < t_end) {
      s = advance_along(model_, s, path_, s.time + kGrid, kGrid);
      grid_.push_back(s);
    }
  }

  [[nodiscard]] Evaluation at(double t) const {
    const double u = std::max(0.0, (t - t0_) / kGrid);
    const auto i = std::min(static_cast<std::size_t>(u), grid_.size() - 1);
    const OrientationState s = advance_along(model_, grid_[i], path_, std::max(t, grid_[i].time), kGrid);
    return evaluate(model_, s, path_(s.time));
  }

 private:
  static constexpr double kGrid = 1e-4;  // [s]
  FeedForwardModel model_;
  CentroidPath path_;
  double t0_;
  std::vector<OrientationState> grid_;
};

double track_with_cvode_twin(const CentroidPath& path, const FeedForwardModel& ff_model) {
  const PeriodicResult periodic = find_periodic_orientation(ff_model, path, 0.0, 1.0, OrientationState{});
  EXPECT_TRUE(periodic.converged);
  const OrientationState start = consistent_hydraulics(ff_model, periodic.state, path(0.0));
  const auto dense = std::make_shared<DenseFeedForward>(ff_model, path, start, 3.1);

  dynamics::Model twin;
  twin.mechanism = ff_model.mechanism;
  twin.actuator = ff_model.actuator;  // the plant the feed-forward inverts
  twin.integrator.relative_tolerance = 1e-11;
  twin.integrator.absolute_tolerance_position = 1e-13;
  twin.integrator.absolute_tolerance_velocity = 1e-11;

  dynamics::State initial;
  const PathPoint p0 = path(0.0);
  initial.t = 0.0;
  initial.r_world = p0.centroid.position;
  initial.v_world = p0.centroid.velocity;
  initial.q_world_platform = start.q_world_platform;
  initial.omega_body = start.omega_platform;
  const Evaluation e0 = evaluate(ff_model, start, p0);
  initial.pressure_a = e0.pressure_a;
  initial.pressure_b = e0.pressure_b;
  initial.spool = e0.spool;

  const auto command = [dense](double t) {
    const Evaluation e = dense->at(t);
    dynamics::CommandSample c;
    c.length = e.length_commanded;
    c.rate = e.length_commanded_rate;
    return c;
  };
  dynamics::Simulator sim(twin, initial, dynamics::CommandSchedule::function(command));
  double max_error = 0.0;
  for (int i = 1; i <= 300; ++i) {
    const double t = 0.01 * i;
    const dynamics::AdvanceResult r = sim.advance_to(t);
    EXPECT_TRUE(r.ok()) << r.message;
    if (!r.ok()) break;
    if (t >= 1.0) max_error = std::max(max_error, (sim.state().r_world - path(t).centroid.position).norm());
  }
  return max_error;
}

double track_with_cvode_twin(const CentroidPath& path) { return track_with_cvode_twin(path, paper_servo_model()); }

FeedForwardModel hydraulic_model(double no_load_speed = 1.5) {
  FeedForwardModel model = paper_servo_model();
  model.actuator.kind = ActuatorKind::hydraulic;
  model.actuator.hydraulic.no_load_speed = no_load_speed;
  // K_ff of the reference 1.5 m/s valve (PHYSICS.md §5) whatever the valve: the figures of
  // twin/feedforward/README.md are measured so.
  model.actuator.hydraulic.feedforward_gain = 1.0 / 1.5;
  // Commands evaluated continuously: the plant's own friction reversal is invertible exactly.
  model.friction_reversal_speed = 0.0;
  return model;
}

TEST(FeedForwardOnCvodeTwin, ExactFeedForwardKeepsServoTwinOnEq31) {
  const double err = track_with_cvode_twin(paper_eq31_path());
  RecordProperty("max_error_m", sci(err));
  EXPECT_LT(err, 1e-6);
}

TEST(FeedForwardOnCvodeTwin, ExactFeedForwardKeepsServoTwinOnEq32) {
  const double err = track_with_cvode_twin(paper_eq32_path());
  RecordProperty("max_error_m", sci(err));
  EXPECT_LT(err, 1e-6);
}

// The hydraulic inversion (chamber pressures, valve, spool lag, position loop) against the twin's hydraulic
// model: exact up to the integration tolerances.
TEST(FeedForwardOnCvodeTwin, HydraulicInversionKeepsHydraulicTwinOnEq32) {
  const double err = track_with_cvode_twin(paper_eq32_path(), hydraulic_model());
  RecordProperty("max_error_m", sci(err));
  EXPECT_LT(err, 1e-7);
}

// Eq. 31 at 1 Hz needs up to 1.56 m/s of actuator speed, beyond the reference valve's 1.5 m/s no-load speed
// (the feed-forward flags it as saturated, see HydraulicFeedForward tests); with a valve twice as fast the
// inversion tracks it as well.
TEST(FeedForwardOnCvodeTwin, HydraulicInversionWithFasterValveKeepsHydraulicTwinOnEq31) {
  const double err = track_with_cvode_twin(paper_eq31_path(), hydraulic_model(3.0));
  RecordProperty("max_error_m", sci(err));
  EXPECT_LT(err, 1e-5);
}

}  // namespace
}  // namespace tt::feedforward
