// The strongest oracle of the feed-forward: drive an independent integration of the full servo platform
// (servo_plant.hpp) with the commands and measure how far the centroid strays from the prescribed path.
// PHYSICS.md §5 table: exact feed-forward ~1e-13 m, quasi-static eq. 30 commands 26 mm (eq. 31) / 27 mm (eq. 32).

#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "servo_plant.hpp"
#include "tt/feedforward/feedforward.hpp"
#include "tt/feedforward/periodic.hpp"

namespace tt::feedforward {
namespace {

using tt::test::PlantParams;
using tt::test::PlantState;

std::string sci(double x) {
  std::ostringstream out;
  out << std::scientific << x;
  return out.str();
}

constexpr double kPlantStep = 1e-4;  // [s]; the servo's fast rotational modes need h < ~4e-4 for RK4

PlantState plant_start(const PathPoint& p0, const OrientationState& s0) {
  PlantState s;
  s.r = p0.centroid.position;
  s.v = p0.centroid.velocity;
  const Eigen::Quaterniond q = s0.q_world_platform.normalized();
  s.q = {q.w(), q.x(), q.y(), q.z()};
  s.w_world = q.toRotationMatrix() * s0.omega_platform;
  return s;
}

struct TrackingError {
  double max_error{0.0};  ///< max |r_plant - r_path| over the measuring window [m]
  double max_tilt{0.0};   ///< [rad]
};

/// Commands evaluated continuously: the feed-forward advances with the plant and is evaluated at every RK4
/// stage time, so what remains is the error of the feed-forward itself.
TrackingError track_continuous(const FeedForwardModel& model, const PlantParams& plant, const CentroidPath& path,
                               const OrientationState& start, double t_end, double t_measure) {
  OrientationState ff = start;
  PlantState s = plant_start(path(start.time), start);
  TrackingError err;
  Vec3 l_cmd0 = evaluate(model, ff, path(ff.time)).length_commanded;
  const auto n = static_cast<long>(std::llround((t_end - start.time) / kPlantStep));
  for (long i = 0; i < n; ++i) {
    const double t = start.time + static_cast<double>(i) * kPlantStep;
    const OrientationState ff_mid = advance_along(model, ff, path, t + 0.5 * kPlantStep, 0.5 * kPlantStep);
    const OrientationState ff_end = advance_along(model, ff_mid, path, t + kPlantStep, 0.5 * kPlantStep);
    const Evaluation e_mid = evaluate(model, ff_mid, path(ff_mid.time));
    const Evaluation e_end = evaluate(model, ff_end, path(ff_end.time));
    EXPECT_EQ(e_end.status, Status::ok);
    s = tt::test::plant_step(plant, s, kPlantStep, l_cmd0, e_mid.length_commanded, e_end.length_commanded);
    ff = ff_end;
    l_cmd0 = e_end.length_commanded;
    const double t1 = t + kPlantStep;
    if (t1 >= t_measure) {
      err.max_error = std::max(err.max_error, (s.r - path(t1).centroid.position).norm());
      err.max_tilt = std::max(err.max_tilt, e_end.tilt);
    }
  }
  return err;
}

/// As the IK service runs: setpoints (r, v, a) at 500 Hz, one step() per setpoint, and the rig interpolating
/// the commanded lengths between commands by cubic Hermite from (l_cmd, dl_cmd/dt) at both ends.
TrackingError track_setpoints(const FeedForwardModel& model, const PlantParams& plant, const CentroidPath& path,
                              const OrientationState& start, double t_end, double t_measure) {
  constexpr double kControlPeriod = 2e-3;
  constexpr int kSub = 20;  // plant steps per control period
  const auto setpoint = [&path](double t) {
    PathPoint p = path(t);
    p.jerk = Vec3::Zero();  // setpoints carry r, v, a only
    return p;
  };
  OrientationState ff = start;
  PathPoint prev = setpoint(start.time);
  Evaluation e0 = evaluate(model, ff, path(start.time));
  PlantState s = plant_start(prev, start);
  TrackingError err;
  const auto n = static_cast<long>(std::llround((t_end - start.time) / kControlPeriod));
  for (long i = 0; i < n; ++i) {
    const PathPoint next = setpoint(prev.time + kControlPeriod);
    const StepResult r = step(model, ff, prev, next);
    EXPECT_EQ(r.evaluation.status, Status::ok);
    const Evaluation& e1 = r.evaluation;
    const double H = kControlPeriod;
    const auto l_cmd = [&](double tau) {  // cubic Hermite on [0, H]
      const double u = tau / H;
      const double h00 = 2 * u * u * u - 3 * u * u + 1, h10 = u * u * u - 2 * u * u + u;
      const double h01 = -2 * u * u * u + 3 * u * u, h11 = u * u * u - u * u;
      return Vec3(h00 * e0.length_commanded + h10 * H * e0.length_commanded_rate + h01 * e1.length_commanded +
                  h11 * H * e1.length_commanded_rate);
    };
    const double h = H / kSub;
    for (int j = 0; j < kSub; ++j) {
      const double tau = j * h;
      s = tt::test::plant_step(plant, s, h, l_cmd(tau), l_cmd(tau + 0.5 * h), l_cmd(tau + h));
    }
    ff = r.state;
    e0 = e1;
    prev = next;
    if (next.time >= t_measure) {
      err.max_error = std::max(err.max_error, (s.r - path(next.time).centroid.position).norm());
      err.max_tilt = std::max(err.max_tilt, e1.tilt);
    }
  }
  return err;
}

/// Quasi-static commands (1 + k/k_a) eq30(r(t)) evaluated continuously; start on the path with A = I, at rest
/// in rotation (as dynamics_cases.json S3b).
double track_quasi_static(const FeedForwardModel& model, const PlantParams& plant, const CentroidPath& path,
                          double t_end, double t_measure) {
  PlantState s = plant_start(path(0.0), OrientationState{});
  double max_error = 0.0;
  const auto cmd = [&](double t) { return quasi_static(model, path(t)).length_commanded; };
  const auto n = static_cast<long>(std::llround(t_end / kPlantStep));
  for (long i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * kPlantStep;
    s = tt::test::plant_step(plant, s, kPlantStep, cmd(t), cmd(t + 0.5 * kPlantStep), cmd(t + kPlantStep));
    if (t + kPlantStep >= t_measure) {
      max_error = std::max(max_error, (s.r - path(t + kPlantStep).centroid.position).norm());
    }
  }
  return max_error;
}

OrientationState periodic_start(const FeedForwardModel& model, const CentroidPath& path) {
  const PeriodicResult periodic = find_periodic_orientation(model, path, 0.0, 1.0, OrientationState{});
  EXPECT_TRUE(periodic.converged);
  return periodic.state;
}

// The test's plant is itself checked against the reference integration (Radau, rtol 1e-10) of
// dynamics_cases.json S3b: servo platform on eq. 31 driven by the quasi-static commands.
TEST(ServoPlant, MatchesReferenceIntegrationOfQuasiStaticEq31) {
  std::ifstream file(std::string(TT_REFDATA_DIR) + "/dynamics_cases.json");
  ASSERT_TRUE(file.good()) << "refdata not found in " << TT_REFDATA_DIR;
  const nlohmann::json cases = nlohmann::json::parse(file);
  const nlohmann::json* scenario = nullptr;
  for (const auto& s : cases.at("scenarios")) {
    if (s.at("name") == "S3b_servo_traj31") scenario = &s;
  }
  ASSERT_NE(scenario, nullptr);
  const PlantParams plant;
  PlantState s;
  const auto& init = scenario->at("initial_state");
  for (int i = 0; i < 3; ++i) {
    s.r[i] = init.at("r")[i];
    s.v[i] = init.at("v")[i];
  }
  const auto cmd = [&](double t) {
    return Eigen::Vector3d((1.0 + plant.k / plant.ka) * tt::test::plant_eq30(plant, paper_eq31(t).position));
  };
  double t = 0.0;
  double max_dev = 0.0;
  for (const auto& ref : scenario->at("states")) {
    const double t_ref = ref.at("t");
    while (t < t_ref - 1e-12) {
      s = tt::test::plant_step(plant, s, kPlantStep, cmd(t), cmd(t + 0.5 * kPlantStep), cmd(t + kPlantStep));
      t += kPlantStep;
    }
    const Eigen::Vector3d r_ref(ref.at("r")[0], ref.at("r")[1], ref.at("r")[2]);
    max_dev = std::max(max_dev, (s.r - r_ref).norm());
  }
  RecordProperty("max_deviation_m", sci(max_dev));
  EXPECT_LT(max_dev, 1e-8) << "plant RK4 vs reference Radau";
}

TEST(FeedForwardTracking, ExactFeedForwardTracksEq31BelowMicrometre) {
  const FeedForwardModel model = paper_servo_model();
  const CentroidPath path = paper_eq31_path();
  const TrackingError err = track_continuous(model, PlantParams{}, path, periodic_start(model, path), 3.0, 1.0);
  RecordProperty("max_error_m", sci(err.max_error));
  EXPECT_LT(err.max_error, 1e-9);
  RecordProperty("max_tilt_rad", sci(err.max_tilt));
  EXPECT_GT(err.max_tilt, 0.03);  // the platform really does tilt: the test is not trivially satisfied
}

TEST(FeedForwardTracking, ExactFeedForwardTracksEq32BelowMicrometre) {
  const FeedForwardModel model = paper_servo_model();
  const CentroidPath path = paper_eq32_path();
  const TrackingError err = track_continuous(model, PlantParams{}, path, periodic_start(model, path), 3.0, 1.0);
  RecordProperty("max_error_m", sci(err.max_error));
  EXPECT_LT(err.max_error, 1e-9);
}

// Any consistent start tracks too: from rest at A = I the orientation oscillates (the plan says so), and the
// plant follows the plan, so the centroid still stays on the path.
TEST(FeedForwardTracking, NonPeriodicStartFromRestStillTracksEq31) {
  const FeedForwardModel model = paper_servo_model();
  const CentroidPath path = paper_eq31_path();
  const TrackingError err = track_continuous(model, PlantParams{}, path, OrientationState{}, 2.0, 0.0);
  RecordProperty("max_error_m", sci(err.max_error));
  EXPECT_LT(err.max_error, 1e-9);
}

TEST(FeedForwardTracking, SetpointsAt500HzWithCommandRateInterpolationTrackEq31) {
  const FeedForwardModel model = paper_servo_model();
  const CentroidPath path = paper_eq31_path();
  const TrackingError err = track_setpoints(model, PlantParams{}, path, periodic_start(model, path), 3.0, 1.0);
  RecordProperty("max_error_m", sci(err.max_error));
  EXPECT_LT(err.max_error, 1e-8);
}

TEST(FeedForwardTracking, SetpointsAt500HzWithCommandRateInterpolationTrackEq32) {
  const FeedForwardModel model = paper_servo_model();
  const CentroidPath path = paper_eq32_path();
  const TrackingError err = track_setpoints(model, PlantParams{}, path, periodic_start(model, path), 3.0, 1.0);
  RecordProperty("max_error_m", sci(err.max_error));
  EXPECT_LT(err.max_error, 1e-8);
}

TEST(QuasiStaticTracking, Eq31LeavesAbout26mm) {
  const double err = track_quasi_static(paper_servo_model(), PlantParams{}, paper_eq31_path(), 3.0, 1.0);
  RecordProperty("max_error_m", sci(err));
  EXPECT_NEAR(err, 0.026, 0.001);
}

TEST(QuasiStaticTracking, Eq32LeavesAbout27mm) {
  const double err = track_quasi_static(paper_servo_model(), PlantParams{}, paper_eq32_path(), 3.0, 1.0);
  RecordProperty("max_error_m", sci(err));
  EXPECT_NEAR(err, 0.027, 0.001);
}

}  // namespace
}  // namespace tt::feedforward
