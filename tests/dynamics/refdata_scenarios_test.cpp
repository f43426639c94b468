// Every scenario of refdata/dynamics_cases.json (integrated there with Radau to 1e-10) reproduced at its
// sampled times within the file's tolerances.

#include <cmath>
#include <string>
#include <gtest/gtest.h>
#include "refdata_helpers.hpp"
#include "tt/core/trajectory.hpp"
#include "tt/dynamics/simulator.hpp"

namespace tt::dynamics {
namespace {

using testing::load_refdata;
using testing::vec3;

// C2 quintic smooth step sigma(s) = 10 s^3 - 15 s^4 + 6 s^5 over `duration`, clipped, with derivatives.
CommandSchedule smooth_step(const Vec3& base, const Vec3& step, double duration) {
  return CommandSchedule::function(
      [=](double t) {
        const double s = std::clamp(t / duration, 0.0, 1.0);
        const bool inside = t > 0.0 && t < duration;
        const double sigma = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
        const double dsigma = inside ? 30.0 * s * s * (1.0 - s) * (1.0 - s) / duration : 0.0;
        const double ddsigma = inside ? 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / (duration * duration) : 0.0;
        return CommandSample{base + step * sigma, step * dsigma, step * ddsigma};
      },
      {0.0, duration});
}

struct Case {
  Model model;
  CommandSchedule commands;
};

Case build_case(const nlohmann::json& sc) {
  const std::string name = sc.at("name");
  const bool servo = sc.at("model").get<std::string>().rfind("servo", 0) == 0;
  Case c{testing::model_from(sc.at("params"), servo ? ActuatorKind::servo : ActuatorKind::rigid), {}};
  c.model.integrator.relative_tolerance = 1e-13;
  c.model.integrator.absolute_tolerance_position = 1e-15;
  c.model.integrator.absolute_tolerance_velocity = 1e-13;
  const auto& cmd = sc.at("commanded_lengths");
  const double scale = servo ? 1.0 + c.model.mechanism.k / c.model.actuator.servo.k_a : 1.0;
  const Mechanism mech = c.model.mechanism;
  if (name == "S1_servo_sharp_step") {
    c.commands = CommandSchedule::constant(vec3(cmd.at("Lc0")) + Vec3(0.02, 0.0, 0.0));
  } else if (name == "S2a_servo_smooth_step" || name == "S2b_constraint_smooth_step") {
    c.commands = smooth_step(vec3(cmd.at("Lbase")), Vec3(0.02, 0.0, 0.0), 0.2);
  } else if (name == "S3a_constraint_traj31" || name == "S3b_servo_traj31") {
    c.commands = ik_command_schedule(mech, [](double t) { return paper_eq31(t, 1.0); }, scale);
  } else if (name == "S3c_constraint_traj31_slow") {
    c.commands = ik_command_schedule(mech, [](double t) { return paper_eq31(t, 10.0); }, scale);
  } else if (name == "S4_constraint_traj32") {
    c.commands = ik_command_schedule(mech, [](double t) { return paper_eq32(t, 1.0); }, scale);
  } else if (name == "S5_servo_gravity_hold" || name == "S6_constraint_gravity_drop") {
    c.commands = CommandSchedule::constant(vec3(cmd.at("Lcmd_const")));
  } else {
    throw std::runtime_error("unknown scenario " + name);
  }
  return c;
}

double quaternion_distance(const Quat& a, const Quat& b) {
  return std::min((a.coeffs() - b.coeffs()).cwiseAbs().maxCoeff(), (a.coeffs() + b.coeffs()).cwiseAbs().maxCoeff());
}

class DynamicsCases : public ::testing::TestWithParam<int> {};

TEST_P(DynamicsCases, ReproducesReferenceStatesAtSampledTimes) {
  const auto refdata = load_refdata("dynamics_cases.json");
  const auto& sc = refdata.at("scenarios").at(static_cast<std::size_t>(GetParam()));
  SCOPED_TRACE(sc.at("name").get<std::string>());
  Case c = build_case(sc);
  const auto& tol = sc.at("tolerance");
  const double tol_r = tol.at("r"), tol_q = tol.at("quat"), tol_v = tol.at("v"), tol_w = tol.at("omega");
  Simulator sim(c.model, testing::state_from(sc.at("initial_state")), c.commands);
  double err_r = 0, err_q = 0, err_v = 0, err_w = 0;
  for (const auto& ref : sc.at("states")) {
    const double t = ref.at("t");
    const AdvanceResult result = sim.advance_to(t);
    ASSERT_TRUE(result.ok()) << result.message;
    const State& s = sim.state();
    err_r = std::max(err_r, (s.r_world - vec3(ref.at("r"))).cwiseAbs().maxCoeff());
    err_q = std::max(err_q, quaternion_distance(s.q_world_platform, testing::quat_wxyz(ref.at("quat_wxyz"))));
    err_v = std::max(err_v, (s.v_world - vec3(ref.at("v"))).cwiseAbs().maxCoeff());
    err_w = std::max(err_w, (s.omega_body - vec3(ref.at("omega_body"))).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(err_r, tol_r);
  EXPECT_LE(err_q, tol_q);
  EXPECT_LE(err_v, tol_v);
  EXPECT_LE(err_w, tol_w);
  RecordProperty("max_error_r", std::to_string(err_r));
  std::printf("%s: max |dr| %.2e  |dq| %.2e  |dv| %.2e  |dw| %.2e  steps %ld\n", sc.at("name").get<std::string>().c_str(),
              err_r, err_q, err_v, err_w, sim.statistics().steps);
}

INSTANTIATE_TEST_SUITE_P(AllScenarios, DynamicsCases, ::testing::Range(0, 9));

}  // namespace
}  // namespace tt::dynamics
