// Small-oscillation frequencies of refdata/modes.json recovered from free-vibration runs of the twin.
// The run starts at an equilibrium with a small generic velocity kick (all modes excited), damping off.
// The frequencies come from the sampled trajectory alone: a dynamic-mode decomposition fits the linear map
// x_{n+1} = Phi x_n to the deviations from equilibrium, and the eigenvalues mu of Phi give
// f = |arg mu| / (2 pi dt). No linearisation of the model is used.

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>
#include <Eigen/Dense>
#include <gtest/gtest.h>
#include "refdata_helpers.hpp"
#include "tt/core/kinematics.hpp"
#include "tt/core/trajectory.hpp"
#include "tt/dynamics/simulator.hpp"

namespace tt::dynamics {
namespace {

using testing::load_refdata;
using testing::vec3;

// Deviation coordinates: dr, rotation vector of q0^-1 q, v, omega (12).
Eigen::Matrix<double, 12, 1> deviation(const State& s, const State& eq) {
  Eigen::Matrix<double, 12, 1> x;
  const Eigen::AngleAxisd turn(eq.q_world_platform.conjugate() * s.q_world_platform);
  x << s.r_world - eq.r_world, turn.angle() * turn.axis(), s.v_world, s.omega_body;
  return x;
}

std::vector<double> free_vibration_frequencies(const Model& model, const State& equilibrium, const Vec3& command,
                                               double dt, int samples) {
  // One run per velocity direction: a single run sees a degenerate pair (the 4.18 Hz tilts) as one mode.
  const int runs = 6;
  Eigen::MatrixXd X0(12, runs * samples);
  Eigen::MatrixXd X1(12, runs * samples);
  for (int run = 0; run < runs; ++run) {
    State start = equilibrium;
    Eigen::Matrix<double, 6, 1> kick = Eigen::Matrix<double, 6, 1>::Constant(0.2);
    kick[run] = 1.0;
    start.v_world = kick.head<3>() * 1e-5;
    start.omega_body = kick.tail<3>() * 1e-4;
    Simulator sim(model, start, CommandSchedule::constant(command));
    Eigen::Matrix<double, 12, 1> previous = deviation(sim.state(), equilibrium);
    for (int n = 1; n <= samples; ++n) {
      EXPECT_TRUE(sim.advance_to(n * dt).ok());
      const Eigen::Matrix<double, 12, 1> x = deviation(sim.state(), equilibrium);
      X0.col(run * samples + n - 1) = previous;
      X1.col(run * samples + n - 1) = x;
      previous = x;
    }
  }
  Eigen::BDCSVD<Eigen::MatrixXd> svd(X0, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& sv = svd.singularValues();
  int rank = 0;
  while (rank < sv.size() && sv[rank] > 1e-6 * sv[0]) ++rank;
  const Eigen::MatrixXd U = svd.matrixU().leftCols(rank);
  const Eigen::MatrixXd V = svd.matrixV().leftCols(rank);
  const Eigen::MatrixXd reduced =
      U.transpose() * X1 * V * sv.head(rank).cwiseInverse().asDiagonal();
  const Eigen::EigenSolver<Eigen::MatrixXd> eig(reduced);
  std::vector<double> f;
  for (int i = 0; i < rank; ++i) {
    const std::complex<double> mu = eig.eigenvalues()[i];
    if (mu.imag() > 0.0) f.push_back(std::arg(mu) / (2.0 * std::numbers::pi * dt));
  }
  std::sort(f.begin(), f.end());
  return f;
}

void expect_frequencies(const std::vector<double>& measured, const std::vector<double>& expected) {
  ASSERT_EQ(measured.size(), expected.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_NEAR(measured[i], expected[i], 0.005 * expected[i]) << "mode " << i;
    worst = std::max(worst, std::abs(measured[i] / expected[i] - 1.0));
  }
  std::printf("modes: %zu frequencies, worst relative deviation %.1e\n", expected.size(), worst);
}

std::vector<double> freqs(const nlohmann::json& j) { return j.get<std::vector<double>>(); }

Model base_model(const nlohmann::json& params, ActuatorKind kind) {
  Model m{};
  m.mechanism.d = params.at("d");
  m.mechanism.D = params.at("D");
  m.mechanism.k = params.at("k");
  m.mechanism.platform.mass = params.at("m");
  m.mechanism.platform.inertia_body = testing::mat3(params.at("Ib"));
  m.mechanism.spring_damping = 0.0;
  m.actuator.kind = kind;
  m.actuator.servo.c_a = 0.0;
  m.integrator.relative_tolerance = 1e-11;
  m.integrator.absolute_tolerance_position = 1e-15;
  m.integrator.absolute_tolerance_velocity = 1e-13;
  return m;
}

std::vector<double> rigid_frequencies_at(const Model& model, const Vec3& r) {
  const State eq = equilibrium_state(model, r);
  return free_vibration_frequencies(model, eq, holding_command(model, eq, Vec3::Zero()), 0.004, 250);
}

TEST(Modes, RigidActuatorsUnloadedAtCentreMatchRefdata) {
  const auto ref = load_refdata("modes.json");
  const auto& c = ref.at("lamina_r_0_0_0p4");
  expect_frequencies(rigid_frequencies_at(base_model(ref.at("params"), ActuatorKind::rigid), vec3(c.at("r"))),
                     freqs(c.at("freqs_Hz")));
}

TEST(Modes, PointMassPlatformMatchesRefdata) {
  const auto ref = load_refdata("modes.json");
  Model model = base_model(ref.at("params"), ActuatorKind::rigid);
  const double md2 = model.mechanism.platform.mass * model.mechanism.d * model.mechanism.d;
  model.mechanism.platform.inertia_body = Vec3(md2 / 2.0, md2 / 2.0, md2).asDiagonal();
  const auto& c = ref.at("pointmass_nodes_r_0_0_0p4");
  expect_frequencies(rigid_frequencies_at(model, vec3(c.at("r"))), freqs(c.at("freqs_Hz")));
}

TEST(Modes, RigidActuatorsOverHeightScanMatchRefdata) {
  const auto ref = load_refdata("modes.json");
  const Model model = base_model(ref.at("params"), ActuatorKind::rigid);
  for (const auto& c : ref.at("lamina_z_scan")) {
    SCOPED_TRACE(c.at("z").get<double>());
    expect_frequencies(rigid_frequencies_at(model, Vec3(0.0, 0.0, c.at("z").get<double>())), freqs(c.at("freqs_Hz")));
  }
}

TEST(Modes, RigidActuatorsAlongEq31MatchRefdata) {
  const auto ref = load_refdata("modes.json");
  const Model model = base_model(ref.at("params"), ActuatorKind::rigid);
  for (const auto& c : ref.at("lamina_traj31")) {
    const double t = c.at("t");
    SCOPED_TRACE(t);
    expect_frequencies(rigid_frequencies_at(model, paper_eq31(t).position), freqs(c.at("freqs_Hz")));
  }
}

TEST(Modes, RigidActuatorsUnderGravityMatchRefdata) {
  const auto ref = load_refdata("modes.json");
  Model model = base_model(ref.at("params"), ActuatorKind::rigid);
  model.gravity = true;
  model.gravity_acceleration = ref.at("units").at("g");
  const auto& c = ref.at("lamina_gravity_m2_r_0_0_0p4");
  const State eq = equilibrium_state(model, vec3(c.at("r")));
  // The statics of the core puts the twist where the reference has it.
  ASSERT_NEAR(euler_zyx(eq.q_world_platform.toRotationMatrix())[0], c.at("euler").at(0).get<double>(), 1e-9);
  expect_frequencies(free_vibration_frequencies(model, eq, holding_command(model, eq, Vec3::Zero()), 0.004, 250),
                     freqs(c.at("freqs_Hz")));
}

TEST(Modes, ServoActuatorsSixModesMatchRefdata) {
  const auto ref = load_refdata("modes.json");
  for (const auto& c : ref.at("servo_6dof_r_0_0_0p4")) {
    const double k_a = c.at("k_a");
    SCOPED_TRACE(k_a);
    Model model = base_model(ref.at("params"), ActuatorKind::servo);
    model.actuator.servo.k_a = k_a;
    Vec3 force;
    const State eq = equilibrium_state(model, Vec3(0.0, 0.0, 0.4), &force);
    const auto f = free_vibration_frequencies(model, eq, holding_command(model, eq, force), 0.0005, 1000);
    expect_frequencies(f, freqs(c.at("freqs_Hz")));
  }
}

}  // namespace
}  // namespace tt::dynamics
