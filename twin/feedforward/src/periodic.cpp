#include "tt/feedforward/periodic.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <spdlog/spdlog.h>

namespace tt::feedforward {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

/// Rotation vector of a unit quaternion (shortest rotation).
Vec3 log_map(Eigen::Quaterniond q) {
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Vec3 v = q.vec();
  const double s = v.norm();
  if (s < 1e-12) return 2.0 * v / q.w();
  return 2.0 * std::atan2(s, q.w()) * v / s;
}

Eigen::Quaterniond exp_map(const Vec3& theta) {
  const double angle = theta.norm();
  if (angle < 1e-12) return Eigen::Quaterniond(1.0, 0.5 * theta.x(), 0.5 * theta.y(), 0.5 * theta.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, theta / angle));
}

/// Period mismatch of a start: [rotation from start to end, in the platform frame; omega_end - omega_start].
struct Shot {
  Vec6 residual{Vec6::Zero()};
  Status status{Status::ok};
};

Shot shoot(const FeedForwardModel& model, const CentroidPath& path, const OrientationState& start, double period,
           double max_step) {
  Shot shot;
  const OrientationState end = advance_along(model, start, path, start.time + period, max_step, &shot.status);
  shot.residual.head<3>() = log_map(start.q_world_platform.conjugate() * end.q_world_platform);
  shot.residual.tail<3>() = end.omega_platform - start.omega_platform;
  return shot;
}

OrientationState perturbed(const OrientationState& s, const Vec6& dx) {
  OrientationState out = s;
  out.q_world_platform = (s.q_world_platform * exp_map(dx.head<3>())).normalized();
  out.omega_platform = s.omega_platform + dx.tail<3>();
  return out;
}

}  // namespace

PeriodicResult find_periodic_orientation(const FeedForwardModel& model, const CentroidPath& path, double t0,
                                         double period, const OrientationState& guess,
                                         const PeriodicOptions& options) {
  if (!(std::isfinite(period) && period > 0.0)) throw std::invalid_argument("periodic search: period must be > 0");
  if (!std::isfinite(t0)) throw std::invalid_argument("periodic search: t0 must be finite");
  if (!(options.max_step > 0.0) || !(options.perturbation > 0.0) || options.max_iterations < 1) {
    throw std::invalid_argument("periodic search: max_step, perturbation and max_iterations must be positive");
  }
  PeriodicResult result;
  result.state = guess;
  result.state.time = t0;
  result.state.q_world_platform.normalize();

  Shot shot = shoot(model, path, result.state, period, options.max_step);
  Mat6 jacobian = Mat6::Zero();
  for (int iteration = 0;; ++iteration) {
    result.iterations = iteration;
    result.residual_norm = shot.residual.norm();
    if (shot.status != Status::ok) {
      spdlog::warn("periodic search: evaluation failed ({}) at iteration {}", to_string(shot.status), iteration);
      return result;
    }
    // The Jacobian is needed for the Floquet moduli at the solution as well, so build it before deciding.
    for (int j = 0; j < 6; ++j) {
      Vec6 dx = Vec6::Zero();
      dx[j] = options.perturbation;
      const Shot probe = shoot(model, path, perturbed(result.state, dx), period, options.max_step);
      if (probe.status != Status::ok) {
        spdlog::warn("periodic search: evaluation failed ({}) probing iteration {}", to_string(probe.status),
                     iteration);
        return result;
      }
      jacobian.col(j) = (probe.residual - shot.residual) / options.perturbation;
    }
    if (result.residual_norm <= options.tolerance) {
      result.converged = true;
      break;
    }
    if (iteration >= options.max_iterations) {
      spdlog::warn("periodic search: no convergence after {} iterations (residual {:.3e})", iteration,
                   result.residual_norm);
      break;
    }
    const Eigen::FullPivLU<Mat6> lu(jacobian);
    if (!lu.isInvertible()) {
      spdlog::warn("periodic search: singular shooting Jacobian (a mode with period {} s is undamped)", period);
      return result;
    }
    Vec6 dx = -lu.solve(shot.residual);
    const double norm = dx.norm();
    if (norm > options.max_newton_increment) dx *= options.max_newton_increment / norm;
    result.state = perturbed(result.state, dx);
    shot = shoot(model, path, result.state, period, options.max_step);
  }
  // residual = Phi(x) - x in tangent coordinates, so the monodromy matrix is J + I.
  const Eigen::EigenSolver<Mat6> eig(jacobian + Mat6::Identity(), false);
  result.floquet_moduli = eig.eigenvalues().cwiseAbs();
  return result;
}

}  // namespace tt::feedforward
