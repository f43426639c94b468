// The analytic Jacobians of the statics solvers against central finite differences, at poses that are not
// equilibria (so that every term of the Jacobian matters), and the reduced stiffness against a finite-
// difference Hessian of the energy on the fixed-length manifold.

#include <random>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include "tt/core/statics_jacobian.hpp"

namespace tt {
namespace {

Pose rotated(Pose pose, const Vec3& delta) {
  const double angle = delta.norm();
  if (angle > 0.0) {
    pose.A_world_platform = Eigen::AngleAxisd(angle, delta / angle).toRotationMatrix() * pose.A_world_platform;
  }
  return pose;
}

struct Sample {
  Mechanism mechanism;
  Pose pose;
  Vec3 force;
  Wrench load;
};

std::vector<Sample> samples() {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Sample> out;
  for (int n = 0; n < 20; ++n) {
    Sample s;
    s.mechanism = paper_mechanism();
    if (n % 2 == 1) {
      s.mechanism.d = 0.15;
      s.mechanism.D = 0.6;
      s.mechanism.k = 250.0;
    }
    s.pose.r_world = Vec3(0.2 * u(rng), 0.2 * u(rng), 0.5 + 0.2 * u(rng));
    s.pose.A_world_platform = Eigen::AngleAxisd(0.6 * u(rng), Vec3(u(rng), u(rng), 1.0).normalized()).toRotationMatrix();
    s.force = Vec3(80 + 40 * u(rng), 80 + 40 * u(rng), 80 + 40 * u(rng));
    s.load = Wrench{Vec3(20 * u(rng), 20 * u(rng), -20 + 20 * u(rng)), Vec3(u(rng), u(rng), u(rng))};
    out.push_back(s);
  }
  return out;
}

TEST(StaticsJacobian, InverseJacobianMatchesCentralDifferences) {
  const double h = 1e-6;
  for (const Sample& s : samples()) {
    const Mat6 J = inverse_statics_jacobian(s.mechanism, s.pose, s.force);
    Mat6 J_fd;
    for (int c = 0; c < 3; ++c) {
      const Vec3 dd = h * Vec3::Unit(c);
      J_fd.col(c) = (wrench_residual(s.mechanism, rotated(s.pose, dd), s.force, s.load) -
                     wrench_residual(s.mechanism, rotated(s.pose, -dd), s.force, s.load)) /
                    (2 * h);
      const Vec3 df = h * Vec3::Unit(c);
      J_fd.col(3 + c) = (wrench_residual(s.mechanism, s.pose, s.force + df, s.load) -
                         wrench_residual(s.mechanism, s.pose, s.force - df, s.load)) /
                        (2 * h);
    }
    EXPECT_LT((J - J_fd).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + J.cwiseAbs().maxCoeff())) << "\nJ=\n" << J << "\nfd=\n" << J_fd;
  }
}

TEST(StaticsJacobian, ForwardJacobianMatchesCentralDifferences) {
  const double h = 1e-6;
  for (const Sample& s : samples()) {
    const Vec3 target = actuator_lengths(s.mechanism, s.pose) + Vec3(0.01, -0.02, 0.005);
    const auto residual = [&](const Pose& p, const Vec3& f) {
      return forward_statics_residual(s.mechanism, p, f, target, s.load);
    };
    const Mat9 J = forward_statics_jacobian(s.mechanism, s.pose, s.force);
    Mat9 J_fd;
    for (int c = 0; c < 3; ++c) {
      const Vec3 e = h * Vec3::Unit(c);
      Pose plus = s.pose, minus = s.pose;
      plus.r_world += e;
      minus.r_world -= e;
      J_fd.col(c) = (residual(plus, s.force) - residual(minus, s.force)) / (2 * h);
      J_fd.col(3 + c) = (residual(rotated(s.pose, e), s.force) - residual(rotated(s.pose, -e), s.force)) / (2 * h);
      J_fd.col(6 + c) = (residual(s.pose, s.force + e) - residual(s.pose, s.force - e)) / (2 * h);
    }
    EXPECT_LT((J - J_fd).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + J.cwiseAbs().maxCoeff())) << "\nJ=\n" << J << "\nfd=\n" << J_fd;
  }
}

TEST(StaticsJacobian, ActuatorJacobianMatchesCentralDifferences) {
  const double h = 1e-6;
  for (const Sample& s : samples()) {
    const Mat3 J = actuator_jacobian(s.mechanism, s.pose);
    Mat3 J_fd;
    for (int c = 0; c < 3; ++c) {
      Pose plus = s.pose, minus = s.pose;
      plus.r_world(c) += h;
      minus.r_world(c) -= h;
      J_fd.col(c) = (actuator_lengths(s.mechanism, plus) - actuator_lengths(s.mechanism, minus)) / (2 * h);
    }
    EXPECT_LT((J - J_fd).cwiseAbs().maxCoeff(), 1e-8);
  }
}

// V - F.r with r slaved to keep the lengths: for each rotation increment delta, solve the three length
// constraints for r by Newton (a separate little solver), then evaluate the energy.
double manifold_energy(const Mechanism& m, const Pose& at, const Vec3& delta, const Wrench& load) {
  Pose p = rotated(at, delta);
  const Vec3 target = actuator_lengths(m, at);
  for (int it = 0; it < 30; ++it) {
    const Vec3 g = actuator_lengths(m, p) - target;
    if (g.norm() < 1e-15) break;
    p.r_world -= actuator_jacobian(m, p).partialPivLu().solve(g);
  }
  double V = 0.0;
  for (int i = 0; i < 3; ++i) V += 0.5 * m.k * (platform_node(m, p, i) - m.base_node(i)).squaredNorm();
  return V - load.force.dot(p.r_world);
}

TEST(StaticsJacobian, ReducedStiffnessIsTheEnergyHessianOnTheFixedLengthManifold) {
  // At an equilibrium (gravity and a lateral push, no moment), with the multipliers of that equilibrium.
  Mechanism m = paper_mechanism();
  const Wrench load{Vec3(12.0, -8.0, -30.0), Vec3::Zero()};
  const StaticsResult s = inverse_statics(m, Vec3(0.08, 0.05, 0.45), load);
  ASSERT_TRUE(s.converged);
  const Mat3 K = reduced_stiffness(m, s.pose, s.loading.force);
  const double h = 1e-4;
  Mat3 H_fd;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      const Vec3 ea = h * Vec3::Unit(a), eb = h * Vec3::Unit(b);
      // The mixed second difference along the exp-map chart (delta composed as one increment).
      H_fd(a, b) = (manifold_energy(m, s.pose, ea + eb, load) - manifold_energy(m, s.pose, ea - eb, load) -
                    manifold_energy(m, s.pose, -ea + eb, load) + manifold_energy(m, s.pose, -ea - eb, load)) /
                   (4 * h * h);
    }
  }
  EXPECT_LT((K - H_fd).cwiseAbs().maxCoeff(), 1e-4 * K.cwiseAbs().maxCoeff()) << "\nK=\n" << K << "\nfd=\n" << H_fd;
}

}  // namespace
}  // namespace tt
