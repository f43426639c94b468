// Unloaded closed forms (PHYSICS.md §2) against refdata/ik_cases.json and refdata/fk_cases.json, and the
// paper's equations typed out independently.

#include <cmath>
#include <numbers>
#include <random>
#include <tuple>

#include <Eigen/Geometry>

#include <gtest/gtest.h>

#include "refdata.hpp"
#include "tt/core/kinematics.hpp"
#include "tt/core/statics.hpp"
#include "tt/core/trajectory.hpp"

namespace tt {
namespace {

using test::load_refdata;
using test::vec3;

// Paper eq. 30, expanded, as printed in PHYSICS.md §2: an implementation independent of the vector form.
Vec3 eq30_lengths(const Mechanism& m, const Vec3& r) {
  Vec3 l;
  for (int i = 0; i < 3; ++i) {
    const double gi = 2.0 * std::numbers::pi * i / 3.0;
    const double gn = 2.0 * std::numbers::pi * ((i + 1) % 3) / 3.0 + std::numbers::pi / 6.0;
    const double l2 = r.squaredNorm() + m.d * m.d + m.D * m.D + std::sqrt(3.0) * m.d * m.D +
                      2.0 * m.d * (r.x() * std::cos(gn) + r.y() * std::sin(gn)) -
                      2.0 * m.D * (r.x() * std::cos(gi) + r.y() * std::sin(gi));
    l(i) = std::sqrt(l2);
  }
  return l;
}

void expect_ik_matches(const nlohmann::json& file, const char* set) {
  const Mechanism m = test::refdata_mechanism(file);
  const auto& tol = file.at("tolerance");
  const double tol_l = tol.at("l_p").get<double>();
  const double tol_f = tol.at("f_act").get<double>();
  const double tol_T = tol.at("T_cable").get<double>();
  const auto& cases = file.at(set);
  ASSERT_FALSE(cases.empty());
  for (const auto& c : cases) {
    const Loading out = inverse_kinematics(m, vec3(c.at("r")));
    EXPECT_LT((out.length - vec3(c.at("l_p"))).cwiseAbs().maxCoeff(), tol_l) << set << " r=" << c.at("r");
    EXPECT_LT((out.force - vec3(c.at("f_act"))).cwiseAbs().maxCoeff(), tol_f) << set << " r=" << c.at("r");
    EXPECT_LT((out.tension - vec3(c.at("T_cable"))).cwiseAbs().maxCoeff(), tol_T) << set << " r=" << c.at("r");
  }
}

TEST(InverseKinematics, MatchesRefdataAtRandomCentroids) { expect_ik_matches(load_refdata("ik_cases.json"), "random"); }
TEST(InverseKinematics, MatchesRefdataAlongEq31) { expect_ik_matches(load_refdata("ik_cases.json"), "traj31"); }
TEST(InverseKinematics, MatchesRefdataAlongEq32) { expect_ik_matches(load_refdata("ik_cases.json"), "traj32"); }

TEST(Trajectory, PaperPathsAreTheRefdataCentroids) {
  const auto file = load_refdata("ik_cases.json");
  for (const auto& c : file.at("traj31")) {
    EXPECT_LT((paper_eq31(c.at("t").get<double>()).position - vec3(c.at("r"))).norm(), 1e-14);
  }
  for (const auto& c : file.at("traj32")) {
    EXPECT_LT((paper_eq32(c.at("t").get<double>()).position - vec3(c.at("r"))).norm(), 1e-14);
  }
}

TEST(Trajectory, VelocityAndAccelerationAreDerivativesOfPosition) {
  const double h = 1e-5;
  for (double period : {1.0, 2.5}) {
    for (double t = 0.0; t < 1.0; t += 0.137) {
      for (auto path : {&paper_eq31, &paper_eq32}) {
        const CentroidSample s = path(t, period);
        const Vec3 v_fd = (path(t + h, period).position - path(t - h, period).position) / (2 * h);
        const Vec3 a_fd = (path(t + h, period).velocity - path(t - h, period).velocity) / (2 * h);
        EXPECT_LT((s.velocity - v_fd).norm(), 1e-8);
        EXPECT_LT((s.acceleration - a_fd).norm(), 1e-7);
      }
    }
  }
}

TEST(InverseKinematics, AgreesWithExpandedEq30ForOtherGeometries) {
  std::mt19937 rng(20240611);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const auto& [d, D, k] : {std::tuple{0.15, 0.6, 250.0}, std::tuple{0.35, 0.4, 50.0}, std::tuple{0.05, 1.2, 1e4}}) {
    Mechanism m = paper_mechanism();
    m.d = d;
    m.D = D;
    m.k = k;
    for (int n = 0; n < 50; ++n) {
      const Vec3 r(0.3 * u(rng), 0.3 * u(rng), 0.5 + 0.4 * u(rng));
      const Loading out = inverse_kinematics(m, r);
      EXPECT_LT((out.length - eq30_lengths(m, r)).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((out.force - k * eq30_lengths(m, r)).cwiseAbs().maxCoeff(), 1e-12 * k);
    }
  }
}

TEST(InverseKinematics, CableTensionIsKDAtEveryCentroid) {
  // The closed form says T = k D; the node balances (an independent computation) must agree anywhere.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const auto& [d, D, k] : {std::tuple{0.2, 0.5, 100.0}, std::tuple{0.15, 0.6, 250.0}}) {
    Mechanism m = paper_mechanism();
    m.d = d;
    m.D = D;
    m.k = k;
    for (int n = 0; n < 30; ++n) {
      const Vec3 r(0.3 * u(rng), 0.3 * u(rng), 0.5 + 0.4 * u(rng));
      const Loading out = inverse_kinematics(m, r);
      EXPECT_EQ(out.tension, Vec3::Constant(k * D));
      const Vec3 from_nodes = cable_tensions(m, Pose{r, Mat3::Identity()}, out.force, Wrench{});
      EXPECT_LT((from_nodes - Vec3::Constant(k * D)).cwiseAbs().maxCoeff(), 1e-10 * k);
    }
  }
}

TEST(InverseKinematics, ActuatorLengthsOfThePoseAreTheClosedForm) {
  const Mechanism m = paper_mechanism();
  const Vec3 r(0.05, -0.12, 0.55);
  EXPECT_LT((actuator_lengths(m, Pose{r, Mat3::Identity()}) - inverse_kinematics(m, r).length).norm(), 1e-15);
}

TEST(ForwardKinematics, MatchesRefdataUpperSolution) {
  const auto file = load_refdata("fk_cases.json");
  const Mechanism m = test::refdata_mechanism(file);
  const double tol_r = file.at("tolerance").at("r").get<double>();
  ASSERT_FALSE(file.at("cases").empty());
  for (const auto& c : file.at("cases")) {
    const auto r = forward_kinematics(m, vec3(c.at("l_p")));
    ASSERT_TRUE(r.has_value()) << c.at("l_p");
    EXPECT_LT((*r - vec3(c.at("r"))).cwiseAbs().maxCoeff(), tol_r) << c.at("l_p");
    EXPECT_GT(r->z(), 0.0);
    // The refdata's mirror below the base is the other root, which FK must not return.
    EXPECT_GT((*r - vec3(c.at("mirror_solution_r"))).norm(), 1e-3);
  }
}

TEST(ForwardKinematics, ReportsNoSolutionForRefdataCases) {
  const auto file = load_refdata("fk_cases.json");
  const Mechanism m = test::refdata_mechanism(file);
  ASSERT_EQ(file.at("no_solution_cases").size(), 4u);
  for (const auto& c : file.at("no_solution_cases")) {
    EXPECT_FALSE(forward_kinematics(m, vec3(c.at("l_p"))).has_value()) << c.at("l_p");
  }
}

TEST(ForwardKinematics, RejectsNonFiniteAndNonPositiveLengths) {
  const Mechanism m = paper_mechanism();
  EXPECT_FALSE(forward_kinematics(m, Vec3(std::nan(""), 0.8, 0.8)).has_value());
  EXPECT_FALSE(forward_kinematics(m, Vec3(INFINITY, 0.8, 0.8)).has_value());
  EXPECT_FALSE(forward_kinematics(m, Vec3(-0.8, 0.8, 0.8)).has_value());
  EXPECT_FALSE(forward_kinematics(m, Vec3(0.0, 0.8, 0.8)).has_value());
}

TEST(ForwardKinematics, InvertsInverseKinematicsForOtherGeometries) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const auto& [d, D] : {std::pair{0.2, 0.5}, std::pair{0.15, 0.6}, std::pair{0.4, 0.3}}) {
    Mechanism m = paper_mechanism();
    m.d = d;
    m.D = D;
    for (int n = 0; n < 100; ++n) {
      const Vec3 r(0.3 * u(rng), 0.3 * u(rng), 0.45 + 0.35 * u(rng));
      const auto back = forward_kinematics(m, inverse_kinematics(m, r).length);
      ASSERT_TRUE(back.has_value());
      EXPECT_LT((*back - r).norm(), 1e-12);
    }
  }
}

TEST(EulerZyx, RoundTripsAndMatchesElementaryRotations) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < 200; ++n) {
    const Vec3 e(3.0 * u(rng), 1.5 * u(rng), 3.0 * u(rng));
    const Mat3 A = rotation_from_euler_zyx(e);
    const Mat3 expected = (Eigen::AngleAxisd(e(0), Vec3::UnitZ()) * Eigen::AngleAxisd(e(1), Vec3::UnitY()) *
                           Eigen::AngleAxisd(e(2), Vec3::UnitX()))
                              .toRotationMatrix();
    EXPECT_LT((A - expected).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((euler_zyx(A) - e).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(EulerZyx, MatchesRefdataRotationMatrices) {
  const auto file = load_refdata("statics_load_cases.json");
  for (const auto& c : file.at("inverse")) {
    EXPECT_LT((rotation_from_euler_zyx(vec3(c.at("euler"))) - test::mat3(c.at("A"))).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((euler_zyx(test::mat3(c.at("A"))) - vec3(c.at("euler"))).cwiseAbs().maxCoeff(), 1e-12);
  }
}

}  // namespace
}  // namespace tt
