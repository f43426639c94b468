#include "tt/core/statics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include "tt/core/statics_jacobian.hpp"

namespace tt {
namespace {

Mat3 skew(const Vec3& v) {
  Mat3 m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

// Everything the residuals and Jacobians need at one pose, computed once.
struct Geometry {
  Vec3 b[3];       // base nodes [m]
  Vec3 a[3];       // A U_i: platform node offsets from r, base frame [m]
  Vec3 s[3];       // actuator unit vectors, b_i -> p_{i+1}
  Mat3 P_over_l[3];  // (I - s s^T) / l_i: d s_i / d p_{i+1} [1/m]
  Vec3 length;     // actuator lengths [m]
};

Geometry geometry(const Mechanism& m, const Pose& pose) {
  Geometry g;
  for (int i = 0; i < 3; ++i) {
    g.b[i] = m.base_node(i);
    g.a[i] = pose.A_world_platform * m.platform_node_local(i);
  }
  for (int i = 0; i < 3; ++i) {
    const Vec3 v = pose.r_world + g.a[(i + 1) % 3] - g.b[i];
    g.length(i) = v.norm();
    g.s[i] = v / g.length(i);
    g.P_over_l[i] = (Mat3::Identity() - g.s[i] * g.s[i].transpose()) / g.length(i);
  }
  return g;
}

Vec6 wrench(const Mechanism& m, const Pose& pose, const Geometry& g, const Vec3& force, const Wrench& load) {
  Vec3 f_sum = load.force - 3.0 * m.k * pose.r_world;  // sum_i (p_i - b_i) = 3 r: sum U_i = sum b_i = 0
  Vec3 m_sum = load.moment;
  for (int i = 0; i < 3; ++i) {
    f_sum += force(i) * g.s[i];
    m_sum += force(i) * g.a[(i + 1) % 3].cross(g.s[i]) + m.k * g.a[i].cross(g.b[i]);
  }
  Vec6 out;
  out << f_sum, m_sum;
  return out;
}

Mat9 kkt_jacobian(const Mechanism& m, const Geometry& g, const Vec3& force) {
  Mat9 J = Mat9::Zero();
  Mat3 J_Fr = -3.0 * m.k * Mat3::Identity();
  Mat3 J_Fd = Mat3::Zero();
  Mat3 J_Mr = Mat3::Zero();
  Mat3 J_Md = Mat3::Zero();
  for (int i = 0; i < 3; ++i) {
    const Vec3& a_next = g.a[(i + 1) % 3];
    const Mat3 A_x = skew(a_next);
    const Mat3 fP = force(i) * g.P_over_l[i];
    J_Fr += fP;
    J_Fd -= fP * A_x;
    J_Mr += A_x * fP;
    J_Md += force(i) * skew(g.s[i]) * A_x - A_x * fP * A_x + m.k * skew(g.b[i]) * skew(g.a[i]);
    const Vec3 a_cross_s = a_next.cross(g.s[i]);
    J.block<3, 1>(0, 6 + i) = g.s[i];
    J.block<3, 1>(3, 6 + i) = a_cross_s;
    J.block<1, 3>(6 + i, 0) = g.s[i].transpose();
    J.block<1, 3>(6 + i, 3) = a_cross_s.transpose();
  }
  J.block<3, 3>(0, 0) = J_Fr;
  J.block<3, 3>(0, 3) = J_Fd;
  J.block<3, 3>(3, 0) = J_Mr;
  J.block<3, 3>(3, 3) = J_Md;
  return J;
}

Mat3 reduced_from(const Mat9& J) {
  // Hessian of the Lagrangian in (r, delta) is minus the symmetric part of d(wrench)/d(r, delta): the
  // antisymmetric part of a rotation-increment derivative is the first-order exp-map term, not stiffness.
  const Mat6 Jq = J.block<6, 6>(0, 0);
  const Mat6 H = -0.5 * (Jq + Jq.transpose());
  Mat3 G_r, G_d;
  for (int i = 0; i < 3; ++i) {
    G_r.row(i) = J.block<1, 3>(6 + i, 0);
    G_d.row(i) = J.block<1, 3>(6 + i, 3);
  }
  Eigen::Matrix<double, 6, 3> T;
  T.topRows<3>() = -G_r.partialPivLu().solve(G_d);  // r slaved: G_r dr + G_d ddelta = 0
  T.bottomRows<3>() = Mat3::Identity();
  return T.transpose() * H * T;
}

void rotate(Pose& pose, const Vec3& delta) {
  const double angle = delta.norm();
  if (angle > 0.0) {
    pose.A_world_platform = Eigen::AngleAxisd(angle, delta / angle).toRotationMatrix() * pose.A_world_platform;
  }
}

double force_scale(const Mechanism& m, const Wrench& load) {
  return 1.0 + m.k * m.D + load.force.norm() + load.moment.norm() / m.d;
}

Wrench scaled(const Wrench& load, double lambda) { return {lambda * load.force, lambda * load.moment}; }

struct State {
  Pose pose{};
  Vec3 force{Vec3::Zero()};
};

struct NewtonOutcome {
  bool converged{false};
  int iterations{0};
  double residual_norm{0.0};
};

constexpr double kMaxRotationStep = 0.3;  // rad per Newton step: keeps Newton on the branch it starts on
constexpr double kMaxBranchJump = 0.5;    // rad per accepted continuation step

// Newton on the inverse (6 unknowns) or forward (9 unknowns) system from `state`, in place.
NewtonOutcome newton(const Mechanism& m, State& state, const Wrench& load, const Vec3* length_target,
                     const StaticsOptions& options) {
  const double tolerance = options.tolerance * force_scale(m, load);
  NewtonOutcome out;
  double previous = std::numeric_limits<double>::infinity();
  int stalls = 0;
  for (int it = 0;; ++it) {
    const Geometry g = geometry(m, state.pose);
    const Vec6 w = wrench(m, state.pose, g, state.force, load);
    Vec9 residual;
    residual << w, (length_target != nullptr ? Vec3(g.length - *length_target) : Vec3::Zero());
    out.residual_norm = residual.norm();
    out.iterations = it;
    if (!std::isfinite(out.residual_norm)) return out;
    if (out.residual_norm <= tolerance) {
      out.converged = true;
      return out;
    }
    // Rounding can leave the residual a little above a tight tolerance; stop once it no longer falls.
    stalls = out.residual_norm < 0.5 * previous ? 0 : stalls + 1;
    if (it >= options.max_iterations || stalls >= 3) {
      out.converged = out.residual_norm <= 1e3 * tolerance;
      return out;
    }
    previous = std::min(previous, out.residual_norm);
    const Mat9 J = kkt_jacobian(m, g, state.force);
    Vec3 dr = Vec3::Zero();
    Vec3 ddelta;
    Vec3 dforce;
    if (length_target != nullptr) {
      const Eigen::PartialPivLU<Mat9> lu(J);
      const Vec9 step = lu.solve(-residual);
      dr = step.segment<3>(0);
      ddelta = step.segment<3>(3);
      dforce = step.segment<3>(6);
    } else {
      Mat6 Ji;
      Ji << J.block<6, 3>(0, 3), J.block<6, 3>(0, 6);
      const Vec6 step = Ji.partialPivLu().solve(-w);
      ddelta = step.head<3>();
      dforce = step.tail<3>();
    }
    if (!dr.allFinite() || !ddelta.allFinite() || !dforce.allFinite()) return out;
    const double rotation = ddelta.norm();
    const double damp = rotation > kMaxRotationStep ? kMaxRotationStep / rotation : 1.0;
    state.pose.r_world += damp * dr;
    rotate(state.pose, damp * ddelta);
    state.force += damp * dforce;
  }
}

double rotation_between(const Mat3& A, const Mat3& B) {
  return Eigen::AngleAxisd(Mat3(A.transpose() * B)).angle();
}

bool positive_definite(const Mat3& K) {
  return Eigen::SelfAdjointEigenSolver<Mat3>(K, Eigen::EigenvaluesOnly).eigenvalues().minCoeff() > 0.0;
}

// Apply the load from the unloaded state in steps, halving a step that fails to converge, leaves the stable
// branch (forward statics) or jumps to a far-away orientation; doubling it after a success.
NewtonOutcome continue_load(const Mechanism& m, State& state, const Wrench& load, const Vec3* length_target,
                            const StaticsOptions& options) {
  NewtonOutcome total;
  double lambda = 0.0;
  double step = 1.0;
  while (lambda < 1.0) {
    const double lambda_try = std::min(1.0, lambda + step);
    State trial = state;
    const NewtonOutcome o = newton(m, trial, scaled(load, lambda_try), length_target, options);
    total.iterations += o.iterations;
    total.residual_norm = o.residual_norm;
    bool accept = o.converged &&
                  rotation_between(state.pose.A_world_platform, trial.pose.A_world_platform) <= kMaxBranchJump;
    if (accept && length_target != nullptr) {
      accept = positive_definite(reduced_from(kkt_jacobian(m, geometry(m, trial.pose), trial.force)));
    }
    if (accept) {
      state = trial;
      lambda = lambda_try;
      step = std::min(1.0, 2.0 * step);
    } else {
      step *= 0.5;
      if (step < options.continuation_step_min) {
        total.converged = false;
        return total;
      }
    }
  }
  total.converged = true;
  return total;
}

StaticsResult finish(const Mechanism& m, const State& state, const Wrench& load, const NewtonOutcome& outcome) {
  StaticsResult out;
  out.pose = state.pose;
  out.converged = outcome.converged;
  out.exists = outcome.converged;
  out.iterations = outcome.iterations;
  out.residual_norm = outcome.residual_norm;
  const Geometry g = geometry(m, state.pose);
  out.loading.length = g.length;
  out.loading.force = state.force;
  out.loading.tension = cable_tensions(m, state.pose, state.force, load);
  const Mat3 K = reduced_from(kkt_jacobian(m, g, state.force));
  out.reduced_stiffness_eigenvalues = Eigen::SelfAdjointEigenSolver<Mat3>(K, Eigen::EigenvaluesOnly).eigenvalues();
  out.stable = out.exists && out.reduced_stiffness_eigenvalues.minCoeff() > 0.0;
  out.actuator_pulls = !(out.loading.force.minCoeff() > 0.0);
  out.cable_slack = !(out.loading.tension.minCoeff() > 0.0);
  return out;
}

bool finite(const Wrench& load) { return load.force.allFinite() && load.moment.allFinite(); }

}  // namespace

Vec6 wrench_residual(const Mechanism& mechanism, const Pose& pose, const Vec3& force, const Wrench& load) {
  return wrench(mechanism, pose, geometry(mechanism, pose), force, load);
}

Mat6 inverse_statics_jacobian(const Mechanism& mechanism, const Pose& pose, const Vec3& force) {
  const Mat9 J = kkt_jacobian(mechanism, geometry(mechanism, pose), force);
  Mat6 out;
  out << J.block<6, 3>(0, 3), J.block<6, 3>(0, 6);
  return out;
}

Vec9 forward_statics_residual(const Mechanism& mechanism, const Pose& pose, const Vec3& force,
                              const Vec3& length, const Wrench& load) {
  const Geometry g = geometry(mechanism, pose);
  Vec9 out;
  out << wrench(mechanism, pose, g, force, load), g.length - length;
  return out;
}

Mat9 forward_statics_jacobian(const Mechanism& mechanism, const Pose& pose, const Vec3& force) {
  return kkt_jacobian(mechanism, geometry(mechanism, pose), force);
}

Mat3 actuator_jacobian(const Mechanism& mechanism, const Pose& pose) {
  const Geometry g = geometry(mechanism, pose);
  Mat3 J;
  for (int i = 0; i < 3; ++i) J.row(i) = g.s[i].transpose();
  return J;
}

Mat3 reduced_stiffness(const Mechanism& mechanism, const Pose& pose, const Vec3& force) {
  const Geometry g = geometry(mechanism, pose);
  return reduced_from(kkt_jacobian(mechanism, g, force));
}

StaticsResult unloaded_statics(const Mechanism& mechanism, const Vec3& r_world) {
  State state;
  state.pose.r_world = r_world;
  const Loading ik = inverse_kinematics(mechanism, r_world);
  state.force = ik.force;
  StaticsResult out = finish(mechanism, state, Wrench{}, NewtonOutcome{true, 0, 0.0});
  out.loading = ik;  // the closed forms, exact to rounding
  out.residual_norm = wrench_residual(mechanism, state.pose, ik.force, Wrench{}).norm();
  out.actuator_pulls = !(ik.force.minCoeff() > 0.0);
  out.cable_slack = !(ik.tension.minCoeff() > 0.0);
  return out;
}

StaticsResult inverse_statics(const Mechanism& mechanism, const Vec3& r_world, const Wrench& load,
                              const StaticsOptions& options) {
  if (!r_world.allFinite() || !finite(load)) return StaticsResult{};
  State state;
  state.pose.r_world = r_world;
  state.force = inverse_kinematics(mechanism, r_world).force;
  State direct = state;
  NewtonOutcome outcome = newton(mechanism, direct, load, nullptr, options);
  if (outcome.converged &&
      rotation_between(state.pose.A_world_platform, direct.pose.A_world_platform) <= kMaxBranchJump) {
    state = direct;
  } else {
    const int spent = outcome.iterations;
    outcome = continue_load(mechanism, state, load, nullptr, options);
    outcome.iterations += spent;
  }
  return finish(mechanism, state, load, outcome);
}

StaticsResult forward_statics(const Mechanism& mechanism, const Vec3& length, const Wrench& load,
                              const StaticsOptions& options) {
  if (!finite(load)) return StaticsResult{};
  const std::optional<Vec3> r_unloaded = forward_kinematics(mechanism, length);
  if (!r_unloaded) return StaticsResult{};
  State state;
  state.pose.r_world = *r_unloaded;
  state.force = mechanism.k * length;
  State direct = state;
  NewtonOutcome outcome = newton(mechanism, direct, load, &length, options);
  const bool direct_ok =
      outcome.converged &&
      rotation_between(state.pose.A_world_platform, direct.pose.A_world_platform) <= kMaxBranchJump &&
      positive_definite(reduced_stiffness(mechanism, direct.pose, direct.force));
  if (direct_ok) {
    state = direct;
  } else {
    const int spent = outcome.iterations;
    outcome = continue_load(mechanism, state, load, &length, options);
    outcome.iterations += spent;
  }
  StaticsResult out = finish(mechanism, state, load, outcome);
  return out;
}

Vec3 cable_tensions(const Mechanism& mechanism, const Pose& pose, const Vec3& actuator_force, const Wrench& load) {
  Vec3 p[3];
  Vec3 a[3];
  for (int i = 0; i < 3; ++i) {
    a[i] = pose.A_world_platform * mechanism.platform_node_local(i);
    p[i] = pose.r_world + a[i];
  }
  // Minimum-norm node forces carrying the moment: phi_i = c x a_i with (sum |a_i|^2 I - sum a_i a_i^T) c = M.
  Mat3 J = Mat3::Zero();
  for (const Vec3& ai : a) J += ai.squaredNorm() * Mat3::Identity() - ai * ai.transpose();
  const Vec3 c = J.partialPivLu().solve(load.moment);

  Eigen::Matrix<double, 9, 3> C = Eigen::Matrix<double, 9, 3>::Zero();
  Vec9 rhs;
  Vec3 e[3];
  for (int j = 0; j < 3; ++j) e[j] = (p[(j + 1) % 3] - p[j]).normalized();
  for (int j = 0; j < 3; ++j) {
    const int prev = (j + 2) % 3;
    const Vec3 s_prev = (p[j] - mechanism.base_node(prev)).normalized();  // actuator prev ends at p_j
    // Node j: -k (p_j - b_j) + f_{j-1} s_{j-1} + T_j e_j - T_{j-1} e_{j-1} + F/3 + phi_j = 0.
    C.block<3, 1>(3 * j, j) += e[j];
    C.block<3, 1>(3 * j, prev) -= e[prev];
    rhs.segment<3>(3 * j) = mechanism.k * (p[j] - mechanism.base_node(j)) - actuator_force(prev) * s_prev -
                            load.force / 3.0 - c.cross(a[j]);
  }
  return (C.transpose() * C).ldlt().solve(C.transpose() * rhs);
}

}  // namespace tt
