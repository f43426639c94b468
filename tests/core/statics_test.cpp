// Loaded statics (PHYSICS.md §4) against refdata/statics_load_cases.json and the closed-form facts.

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <tuple>

#include <gtest/gtest.h>

#include "refdata.hpp"
#include "tt/core/statics.hpp"
#include "tt/core/statics_jacobian.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>

namespace tt {
namespace {

using test::load_refdata;
using test::vec3;

constexpr double kG = 9.81;
constexpr double kDeg = std::numbers::pi / 180.0;

struct Tolerances {
  double pose, forces, wrench;
};

Tolerances tolerances(const nlohmann::json& file) {
  const auto& t = file.at("tolerance");
  return {t.at("pose").get<double>(), t.at("forces").get<double>(), t.at("wrench_residual_max").get<double>()};
}

Mechanism with_geometry(double d, double D, double k) {
  Mechanism m = paper_mechanism();
  m.d = d;
  m.D = D;
  m.k = k;
  return m;
}

TEST(InverseStatics, MatchesRefdataForEveryLoad) {
  const auto file = load_refdata("statics_load_cases.json");
  const Mechanism m = test::refdata_mechanism(file);
  const Tolerances tol = tolerances(file);
  ASSERT_EQ(file.at("inverse").size(), 66u);
  for (const auto& c : file.at("inverse")) {
    const std::string label = c.at("load").get<std::string>() + " r=" + c.at("r").dump();
    const StaticsResult s = inverse_statics(m, vec3(c.at("r")), Wrench{vec3(c.at("F")), vec3(c.at("M"))});
    ASSERT_TRUE(s.converged) << label;
    EXPECT_TRUE(s.exists) << label;
    EXPECT_LT((euler_zyx(s.pose.A_world_platform) - vec3(c.at("euler"))).cwiseAbs().maxCoeff(), tol.pose) << label;
    EXPECT_LT((s.loading.length - vec3(c.at("l_p"))).cwiseAbs().maxCoeff(), tol.pose) << label;
    EXPECT_LT((s.loading.force - vec3(c.at("f_act"))).cwiseAbs().maxCoeff(), tol.forces) << label;
    EXPECT_LT(wrench_residual(m, s.pose, s.loading.force, Wrench{vec3(c.at("F")), vec3(c.at("M"))}).norm(),
              tol.wrench)
        << label;
    if (!c.at("T_cable").is_null()) {
      EXPECT_LT((s.loading.tension - vec3(c.at("T_cable"))).cwiseAbs().maxCoeff(), tol.forces) << label;
    }
    if (!c.at("stable").is_null()) {
      EXPECT_EQ(s.stable, c.at("stable").get<bool>()) << label;
      // The refdata eigenvalues carry about 1e-8 relative error of their own.
      EXPECT_LT((s.reduced_stiffness_eigenvalues - vec3(c.at("reduced_stiffness_eigs"))).cwiseAbs().maxCoeff(), 1e-6)
          << label;
    }
  }
}

TEST(ForwardStatics, MatchesRefdataForEveryLoad) {
  const auto file = load_refdata("statics_load_cases.json");
  const Mechanism m = test::refdata_mechanism(file);
  const Tolerances tol = tolerances(file);
  int non_converged = 0;
  for (const auto& c : file.at("forward")) {
    const std::string label = c.at("load").get<std::string>() + " r_unloaded=" + c.at("r_unloaded").dump();
    const Wrench load{vec3(c.at("F")), vec3(c.at("M"))};
    const StaticsResult s = forward_statics(m, vec3(c.at("l_p")), load);
    if (!c.at("converged").get<bool>()) {
      // Past the fold of the branch continued from the unloaded pose: no equilibrium to report.
      ++non_converged;
      EXPECT_FALSE(s.converged) << label;
      EXPECT_FALSE(s.exists) << label;
      EXPECT_FALSE(s.stable) << label;
      continue;
    }
    ASSERT_TRUE(s.converged) << label;
    EXPECT_LT((s.pose.r_world - vec3(c.at("r"))).cwiseAbs().maxCoeff(), tol.pose) << label;
    EXPECT_LT((euler_zyx(s.pose.A_world_platform) - vec3(c.at("euler"))).cwiseAbs().maxCoeff(), tol.pose) << label;
    EXPECT_LT((s.loading.force - vec3(c.at("f_act"))).cwiseAbs().maxCoeff(), tol.forces) << label;
    EXPECT_LT((s.loading.length - vec3(c.at("l_p"))).cwiseAbs().maxCoeff(), 1e-12) << label;
    EXPECT_LT(wrench_residual(m, s.pose, s.loading.force, load).norm(), tol.wrench) << label;
    if (!c.at("T_cable").is_null()) {
      EXPECT_LT((s.loading.tension - vec3(c.at("T_cable"))).cwiseAbs().maxCoeff(), tol.forces) << label;
    }
    if (!c.at("stable").is_null()) {
      EXPECT_EQ(s.stable, c.at("stable").get<bool>()) << label;
      EXPECT_LT((s.reduced_stiffness_eigenvalues - vec3(c.at("reduced_stiffness_eigs"))).cwiseAbs().maxCoeff(), 1e-6)
          << label;
    }
  }
  EXPECT_EQ(non_converged, 1);
}

Vec3 direction_of(const std::string& name) {
  if (name == "up +z") return Vec3::UnitZ();
  if (name == "down -z") return -Vec3::UnitZ();
  if (name == "+x") return Vec3::UnitX();
  if (name == "-x") return -Vec3::UnitX();
  if (name == "+y") return Vec3::UnitY();
  return -Vec3::UnitY();
}

TEST(InverseStatics, LimitCasesCarryTheRefdataFlags) {
  const auto file = load_refdata("statics_load_cases.json");
  const Mechanism m = test::refdata_mechanism(file);
  int checked = 0;
  for (const auto& [name, cases] : file.at("limits_inverse_r_0_0_0p4").items()) {
    if (name == "forward_statics_vertical_fold") continue;
    for (const auto& c : cases) {
      const std::string label = name + " |F|=" + c.at("F_mag").dump();
      const StaticsResult s =
          inverse_statics(m, Vec3(0, 0, 0.4), Wrench{c.at("F_mag").get<double>() * direction_of(name), Vec3::Zero()});
      const auto& flags = c.at("flags_fpos_Tpos_stable_converged");
      ASSERT_TRUE(s.converged) << label;
      EXPECT_EQ(s.converged, flags.at(3).get<bool>()) << label;
      EXPECT_EQ(s.stable, flags.at(2).get<bool>()) << label;
      EXPECT_LT((euler_zyx(s.pose.A_world_platform) / kDeg - vec3(c.at("euler_deg"))).cwiseAbs().maxCoeff(), 1e-6)
          << label;
      EXPECT_LT((s.loading.force - vec3(c.at("f"))).cwiseAbs().maxCoeff(), 1e-6) << label;
      EXPECT_LT((s.loading.tension - vec3(c.at("T"))).cwiseAbs().maxCoeff(), 1e-6) << label;
      EXPECT_LT((s.reduced_stiffness_eigenvalues - vec3(c.at("eigK"))).cwiseAbs().maxCoeff(), 1e-6) << label;
      // The "up" case sits exactly on f = 0, where the sign flag is rounding; elsewhere it must agree.
      if (vec3(c.at("f")).cwiseAbs().minCoeff() > 1e-9) {
        EXPECT_EQ(!s.actuator_pulls, flags.at(0).get<bool>()) << label;
      }
      if (vec3(c.at("T")).cwiseAbs().minCoeff() > 1e-9) {
        EXPECT_EQ(!s.cable_slack, flags.at(1).get<bool>()) << label;
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 7);
}

TEST(Statics, TranslationIsEquilibriumForAnyCentroid) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const Mechanism& m : {paper_mechanism(), with_geometry(0.15, 0.6, 250.0)}) {
    for (int n = 0; n < 50; ++n) {
      const Vec3 r(0.3 * u(rng), 0.3 * u(rng), 0.45 + 0.35 * u(rng));
      const Loading ik = inverse_kinematics(m, r);
      EXPECT_LT(wrench_residual(m, Pose{r, Mat3::Identity()}, ik.force, Wrench{}).norm(), 1e-11);
      const StaticsResult s = inverse_statics(m, r, Wrench{});
      ASSERT_TRUE(s.converged);
      EXPECT_LT((s.pose.A_world_platform - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((s.loading.force - ik.force).cwiseAbs().maxCoeff(), 1e-9);
      const StaticsResult f = forward_statics(m, ik.length, Wrench{});
      ASSERT_TRUE(f.converged);
      EXPECT_LT((f.pose.r_world - r).norm(), 1e-12);
      EXPECT_TRUE(f.stable);
    }
  }
}

TEST(Statics, RotationalStiffnessIsThreeHalvesSqrt3KdDForAnyCentroid) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const auto& [d, D, k] : {std::tuple{0.2, 0.5, 100.0}, std::tuple{0.15, 0.6, 250.0}, std::tuple{0.3, 0.3, 40.0}}) {
    const Mechanism m = with_geometry(d, D, k);
    const double expected = 1.5 * std::sqrt(3.0) * k * d * D;  // 25.98 N m/rad on the paper's rig
    for (int n = 0; n < 20; ++n) {
      const Vec3 r(0.2 * u(rng), 0.2 * u(rng), 0.5 + 0.3 * u(rng));
      const StaticsResult s = unloaded_statics(m, r);
      EXPECT_NEAR(s.reduced_stiffness_eigenvalues(0), expected, 1e-9 * expected);
      EXPECT_NEAR(s.reduced_stiffness_eigenvalues(1), expected, 1e-9 * expected);
      EXPECT_NEAR(s.reduced_stiffness_eigenvalues(2), 2.0 * expected, 1e-9 * expected);
      EXPECT_TRUE(s.stable);
    }
  }
}

TEST(Statics, AxialGravityMakesAPureTwistOfTheClosedForm) {
  for (const auto& [d, D, k] : {std::tuple{0.2, 0.5, 100.0}, std::tuple{0.15, 0.6, 250.0}}) {
    const Mechanism m = with_geometry(d, D, k);
    for (double mass : {0.5, 1.0, 5.0, 20.0}) {
      for (double z : {0.3, 0.4, 0.7}) {
        const StaticsResult s = inverse_statics(m, Vec3(0, 0, z), Wrench{Vec3(0, 0, -mass * kG), Vec3::Zero()});
        ASSERT_TRUE(s.converged);
        const Vec3 e = euler_zyx(s.pose.A_world_platform);
        const double psi = std::atan(mass * kG / (6.0 * std::sqrt(3.0) * k * z + std::sqrt(3.0) * mass * kG));
        EXPECT_NEAR(e(0), psi, 1e-10) << "m=" << mass << " z=" << z;
        EXPECT_NEAR(e(1), 0.0, 1e-12);
        EXPECT_NEAR(e(2), 0.0, 1e-12);
      }
    }
  }
  // PHYSICS.md quotes 1.30 deg for 1 kg at z = 0.4 on the paper's rig.
  const StaticsResult s = inverse_statics(paper_mechanism(), Vec3(0, 0, 0.4), Wrench{Vec3(0, 0, -kG), Vec3::Zero()});
  EXPECT_NEAR(euler_zyx(s.pose.A_world_platform)(0) / kDeg, 1.30, 0.005);
}

TEST(Statics, OffAxisGravityAlsoTilts) {
  const StaticsResult s =
      inverse_statics(paper_mechanism(), Vec3(0.1, 0.1, 0.4), Wrench{Vec3(0, 0, -10.0 * kG), Vec3::Zero()});
  ASSERT_TRUE(s.converged);
  const Vec3 e = euler_zyx(s.pose.A_world_platform) / kDeg;
  EXPECT_NEAR(e(0), 9.0, 0.05);
  EXPECT_NEAR(e(1), 6.1, 0.05);
  EXPECT_NEAR(e(2), -2.7, 0.05);
}

TEST(Statics, ActuatorForceVanishesUnderUpwardLoadThreeKZ) {
  for (const auto& [d, D, k] : {std::tuple{0.2, 0.5, 100.0}, std::tuple{0.15, 0.6, 250.0}}) {
    const Mechanism m = with_geometry(d, D, k);
    for (double z : {0.3, 0.4, 0.6}) {
      const double F_zero = 3.0 * k * z;  // 120 N at z = 0.4 on the paper's rig
      const StaticsResult at = inverse_statics(m, Vec3(0, 0, z), Wrench{Vec3(0, 0, F_zero), Vec3::Zero()});
      ASSERT_TRUE(at.converged);
      EXPECT_LT(at.loading.force.cwiseAbs().maxCoeff(), 1e-9);
      const StaticsResult below =
          inverse_statics(m, Vec3(0, 0, z), Wrench{Vec3(0, 0, 0.999 * F_zero), Vec3::Zero()});
      const StaticsResult above =
          inverse_statics(m, Vec3(0, 0, z), Wrench{Vec3(0, 0, 1.001 * F_zero), Vec3::Zero()});
      EXPECT_FALSE(below.actuator_pulls);
      EXPECT_TRUE(above.actuator_pulls);
    }
  }
}

TEST(ForwardStatics, InvertsInverseStaticsUnderLoad) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const Mechanism& m : {paper_mechanism(), with_geometry(0.15, 0.6, 250.0)}) {
    for (int n = 0; n < 30; ++n) {
      const Vec3 r(0.15 * u(rng), 0.15 * u(rng), 0.5 + 0.2 * u(rng));
      const Wrench load{Vec3(10 * u(rng), 10 * u(rng), -20 + 10 * u(rng)), Vec3(0.5 * u(rng), 0.5 * u(rng), u(rng))};
      const StaticsResult inv = inverse_statics(m, r, load);
      ASSERT_TRUE(inv.converged);
      const StaticsResult fwd = forward_statics(m, inv.loading.length, load);
      ASSERT_TRUE(fwd.converged);
      EXPECT_LT((fwd.pose.r_world - r).norm(), 1e-10);
      EXPECT_LT((fwd.pose.A_world_platform - inv.pose.A_world_platform).cwiseAbs().maxCoeff(), 1e-10);
      EXPECT_LT((fwd.loading.force - inv.loading.force).cwiseAbs().maxCoeff(), 1e-8);
    }
  }
}

// min (V - F.r) at fixed lengths: E(L). By the envelope theorem dE/dL_i is the multiplier f_i.
double constrained_energy(const Mechanism& m, const Vec3& length, const Wrench& load) {
  const StaticsResult s = forward_statics(m, length, load);
  EXPECT_TRUE(s.converged);
  double V = 0.0;
  for (int i = 0; i < 3; ++i) V += 0.5 * m.k * (platform_node(m, s.pose, i) - m.base_node(i)).squaredNorm();
  return V - load.force.dot(s.pose.r_world);
}

TEST(ForwardStatics, ActuatorForcesAreTheEnergyGradientInTheLengths) {
  const Mechanism m = paper_mechanism();
  const Wrench load{Vec3(15.0, -5.0, -40.0), Vec3::Zero()};
  const Vec3 length = inverse_kinematics(m, Vec3(0.05, 0.1, 0.5)).length;
  const StaticsResult s = forward_statics(m, length, load);
  ASSERT_TRUE(s.converged);
  const double h = 1e-5;
  for (int i = 0; i < 3; ++i) {
    const Vec3 dl = h * Vec3::Unit(i);
    const double dE = (constrained_energy(m, length + dl, load) - constrained_energy(m, length - dl, load)) / (2 * h);
    EXPECT_NEAR(dE, s.loading.force(i), 1e-5 * s.loading.force(i));
  }
}

TEST(ForwardStatics, NoUnloadedSolutionMeansNoEquilibrium) {
  const StaticsResult s = forward_statics(paper_mechanism(), Vec3(0.3, 0.3, 0.3), Wrench{Vec3(0, 0, -10), Vec3::Zero()});
  EXPECT_FALSE(s.exists);
  EXPECT_FALSE(s.converged);
  EXPECT_FALSE(s.stable);
}

TEST(Statics, NonFiniteInputIsNoEquilibrium) {
  const Mechanism m = paper_mechanism();
  EXPECT_FALSE(inverse_statics(m, Vec3(0, 0, NAN), Wrench{}).converged);
  EXPECT_FALSE(inverse_statics(m, Vec3(0, 0, 0.4), Wrench{Vec3(0, 0, INFINITY), Vec3::Zero()}).converged);
  EXPECT_FALSE(forward_statics(m, Vec3(0.8, 0.8, 0.8), Wrench{Vec3::Zero(), Vec3(NAN, 0, 0)}).converged);
}

TEST(CableTensions, NodeBalancesCloseAtLoadedEquilibria) {
  // Rebuild every node balance independently of cable_tensions() and check that its answer closes them.
  const Mechanism m = paper_mechanism();
  for (const Wrench& load : {Wrench{Vec3(10, 15, -30), Vec3::Zero()}, Wrench{Vec3(0, 0, -19.62), Vec3(0.3, -0.2, 2.0)}}) {
    const StaticsResult s = inverse_statics(m, Vec3(0.1, -0.05, 0.45), load);
    ASSERT_TRUE(s.converged);
    Vec3 p[3], a[3];
    for (int i = 0; i < 3; ++i) {
      p[i] = platform_node(m, s.pose, i);
      a[i] = p[i] - s.pose.r_world;
    }
    // The moment is carried by minimum-norm node forces phi_j = c x a_j, sum a_j x phi_j = M.
    Mat3 J = Mat3::Zero();
    for (const Vec3& aj : a) J += aj.squaredNorm() * Mat3::Identity() - aj * aj.transpose();
    const Vec3 c = J.inverse() * load.moment;
    Vec3 node_force_sum = Vec3::Zero();
    Vec3 node_moment_sum = Vec3::Zero();
    for (int j = 0; j < 3; ++j) {
      const int prev = (j + 2) % 3;
      const Vec3 e_j = (p[(j + 1) % 3] - p[j]).normalized();
      const Vec3 e_prev = (p[j] - p[prev]).normalized();
      const Vec3 s_prev = (p[j] - m.base_node(prev)).normalized();
      // Everything at node j except the share of the moment; the moment shares must make up the rest.
      const Vec3 net = -m.k * (p[j] - m.base_node(j)) + s.loading.force(prev) * s_prev +
                       s.loading.tension(j) * e_j - s.loading.tension(prev) * e_prev + load.force / 3.0;
      node_force_sum += net;
      node_moment_sum += a[j].cross(net);
      EXPECT_LT((net + c.cross(a[j])).norm(), 1e-9) << "node " << j;
    }
    EXPECT_LT(node_force_sum.norm(), 1e-9);
    EXPECT_LT((node_moment_sum + load.moment).norm(), 1e-9);
  }
}

}  // namespace
}  // namespace tt
