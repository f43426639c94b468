#pragma once
// The oracle of the estimator's tests: tt::dynamics' CVODE Simulator (servo or hydraulic), driven along the
// paper's eq. 31 or eq. 32 at full speed by tt::feedforward's exact feed-forward (periodic orientation motion,
// as tests/feedforward/twin_test.cpp drives it), sampled at 500 Hz (the twin's and the bridge's rate). Each
// sample holds what the sensors report, with Gaussian noise of a fixed seed, and the plant's true state.

#include <memory>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "tt/dynamics/simulator.hpp"
#include "tt/estimation/pose_estimator.hpp"
#include "tt/feedforward/feedforward.hpp"
#include "tt/feedforward/periodic.hpp"

namespace tt::estimation::oracle {

struct Noise {
  double length{0.0};       ///< standard deviation [m]
  double force{0.0};        ///< [N]
  double length_rate{0.0};  ///< [m/s]
};

struct PlantSample {
  Measurement measurement;
  dynamics::Sample truth;
};

enum class Rig { servo, hydraulic };

/// The feed-forward as a function of any time (CVODE asks for times out of order): orientation states on a
/// fine grid, each query integrated from the grid point below.
class DenseFeedForward {
 public:
  DenseFeedForward(feedforward::FeedForwardModel model, feedforward::CentroidPath path,
                   const feedforward::OrientationState& start, double t_end)
      : model_(std::move(model)), path_(std::move(path)), t0_(start.time) {
    feedforward::OrientationState s = start;
    grid_.push_back(s);
    while (s.time < t_end) {
      s = feedforward::advance_along(model_, s, path_, s.time + kGrid, kGrid);
      grid_.push_back(s);
    }
  }

  [[nodiscard]] feedforward::Evaluation at(double t) const {
    const double u = std::max(0.0, (t - t0_) / kGrid);
    const auto i = std::min(static_cast<std::size_t>(u), grid_.size() - 1);
    const feedforward::OrientationState s =
        feedforward::advance_along(model_, grid_[i], path_, std::max(t, grid_[i].time), kGrid);
    return feedforward::evaluate(model_, s, path_(s.time));
  }

 private:
  static constexpr double kGrid = 1e-4;  // [s]
  feedforward::FeedForwardModel model_;
  feedforward::CentroidPath path_;
  double t0_;
  std::vector<feedforward::OrientationState> grid_;
};

inline feedforward::FeedForwardModel feedforward_model(Rig rig) {
  feedforward::FeedForwardModel model = feedforward::paper_servo_model();
  if (rig == Rig::hydraulic) {
    model.actuator.kind = ActuatorKind::hydraulic;
    // The twin's and the emulator's valve (tt::dynamics' default): eq. 31 needs up to 1.56 m/s.
    model.actuator.hydraulic.no_load_speed = 3.0;
    model.actuator.hydraulic.feedforward_gain = 1.0 / 3.0;
    model.friction_reversal_speed = 0.0;
  }
  return model;
}

inline dynamics::Model plant_model(Rig, const feedforward::FeedForwardModel& ff) {
  dynamics::Model twin;
  twin.mechanism = ff.mechanism;
  twin.actuator = ff.actuator;  // the plant the feed-forward inverts
  return twin;
}

/// The estimator's model of the same rig: what its force sensors see (a hydraulic cylinder's chamber force
/// carries the friction) and the sensor noise of the run.
inline EstimatorModel estimator_model(Rig rig, const dynamics::Model& plant, const Noise& noise) {
  EstimatorModel m;
  m.mechanism = plant.mechanism;
  m.payload_mass = plant.payload_mass;
  m.gravity = plant.gravity;
  m.gravity_acceleration = plant.gravity_acceleration;
  if (rig == Rig::hydraulic) {
    m.force_sensing.includes_cylinder_friction = true;
    m.force_sensing.viscous_friction = plant.actuator.hydraulic.viscous_friction;
    m.force_sensing.coulomb_friction = plant.actuator.hydraulic.coulomb_friction;
    m.force_sensing.coulomb_speed = plant.actuator.hydraulic.coulomb_speed;
  }
  if (noise.length > 0) m.noise.length = noise.length;
  if (noise.force > 0) m.noise.force = noise.force;
  return m;
}

/// What the sensors report at a plant sample: lengths and rates, and the force (servo: on the platform;
/// hydraulic: from the chamber pressures, friction included, as tt-twin and tt-bridge measure it).
inline Measurement sense(Rig rig, const dynamics::Model& plant, const dynamics::Sample& s, const Noise& noise,
                         std::mt19937_64& rng) {
  Measurement m;
  m.t = s.t;
  m.length = s.length;
  m.length_rate = s.length_rate;
  m.force = s.force;
  if (rig == Rig::hydraulic)
    m.force = s.pressure_a * plant.actuator.hydraulic.area_a() - s.pressure_b * plant.actuator.hydraulic.area_b();
  std::normal_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 3; ++i) {
    m.length[i] += noise.length * unit(rng);
    m.force[i] += noise.force * unit(rng);
    m.length_rate[i] += noise.length_rate * unit(rng);
  }
  return m;
}

/// Runs the plant along `path` (starting on its periodic motion at t = 0) for `duration`, sampled every
/// `period`.
inline std::vector<PlantSample> run_plant(Rig rig, const feedforward::CentroidPath& path, const Noise& noise,
                                          double duration = 3.0, double period = 0.002, unsigned seed = 31) {
  const feedforward::FeedForwardModel ff = feedforward_model(rig);
  const feedforward::PeriodicResult periodic =
      feedforward::find_periodic_orientation(ff, path, 0.0, 1.0, feedforward::OrientationState{});
  EXPECT_TRUE(periodic.converged);
  const feedforward::OrientationState start = feedforward::consistent_hydraulics(ff, periodic.state, path(0.0));
  const auto dense = std::make_shared<DenseFeedForward>(ff, path, start, duration + 0.1);
  const dynamics::Model plant = plant_model(rig, ff);

  dynamics::State initial;
  const feedforward::PathPoint p0 = path(0.0);
  initial.r_world = p0.centroid.position;
  initial.v_world = p0.centroid.velocity;
  initial.q_world_platform = start.q_world_platform;
  initial.omega_body = start.omega_platform;
  const feedforward::Evaluation e0 = feedforward::evaluate(ff, start, p0);
  initial.pressure_a = e0.pressure_a;
  initial.pressure_b = e0.pressure_b;
  initial.spool = e0.spool;
  const auto command = [dense](double t) {
    const feedforward::Evaluation e = dense->at(t);
    dynamics::CommandSample c;
    c.length = e.length_commanded;
    c.rate = e.length_commanded_rate;
    return c;
  };
  dynamics::Simulator sim(plant, initial, dynamics::CommandSchedule::function(command));
  std::mt19937_64 rng(seed);
  std::vector<PlantSample> out;
  const auto n = static_cast<int>(std::lround(duration / period));
  for (int k = 0; k <= n; ++k) {
    if (k > 0) {
      const dynamics::AdvanceResult r = sim.advance_to(k * period);
      EXPECT_TRUE(r.ok()) << r.message;
      if (!r.ok()) break;
    }
    const dynamics::Sample s = sim.sample();
    out.push_back({sense(rig, plant, s, noise, rng), s});
  }
  return out;
}

}  // namespace tt::estimation::oracle
