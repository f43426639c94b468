#include "tt/calibration/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>

#include <random>

#include "tt/core/kinematics.hpp"
#include "tt/core/workspace.hpp"
#include "tt/dynamics/dynamics.hpp"
#include "tt/dynamics/simulator.hpp"

namespace tt::calibration {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kInf = std::numeric_limits<double>::infinity();
// Scales of the nuisance parameters of one segment (initial rotation vector, initial angular velocity): a
// unit step of the scaled unknown is this much, so that the Levenberg-Marquardt step treats them like the
// physical parameters' relative changes.
constexpr double kRotationScale = 1e-3;  // [rad]
constexpr double kOmegaScale = 1e-2;     // [rad/s]
constexpr int kNuisancePerSegment = 6;

// One stretch of the recording with commands no further apart than Options::max_command_age: the simulation
// of a segment starts at its first measurement and applies its commands as the lockstep twin does.
struct Segment {
  std::size_t first_command{0};
  std::size_t end_command{0};                 // one past the last
  std::vector<std::size_t> measurements{};    // usable ones, increasing time
  std::vector<std::size_t> command_of{};      // per measurement: the command in effect
  std::vector<std::size_t> residual_rows{};   // indices into measurements that enter the output error
  dynamics::State initial{};                  // from the rig's estimate at measurements.front()
};

Vec3 command_length_at(const Command& c, double t) { return c.length + c.rate * (t - c.t); }

std::vector<Segment> segments_of(const Recording& rec, const Options& options) {
  std::vector<Segment> out;
  const auto& cmds = rec.commands;
  if (cmds.empty()) return out;
  // Cut where commands stop for longer than max_command_age: the rig held (and a lockstep twin's clock jumped).
  std::vector<std::pair<std::size_t, std::size_t>> ranges;
  std::size_t begin = 0;
  for (std::size_t k = 1; k <= cmds.size(); ++k) {
    if (k == cmds.size() || cmds[k].t - cmds[k - 1].t > options.max_command_age) {
      ranges.emplace_back(begin, k);
      begin = k;
    }
  }
  std::size_t m = 0;
  for (const auto& [b, e] : ranges) {
    Segment s;
    s.first_command = b;
    s.end_command = e;
    const double t_begin = cmds[b].t;
    const double t_end = cmds[e - 1].t + options.max_command_age;
    while (m < rec.measurements.size() && rec.measurements[m].t < t_begin) ++m;
    std::size_t k = b;
    for (; m < rec.measurements.size() && rec.measurements[m].t <= t_end; ++m) {
      const Measurement& x = rec.measurements[m];
      while (k + 1 < e && cmds[k + 1].t <= x.t) ++k;
      if (x.t - cmds[k].t > options.max_command_age) continue;
      if (!x.length.allFinite() || !x.force.allFinite() || !x.length_rate.allFinite()) continue;
      s.measurements.push_back(m);
      s.command_of.push_back(k);
    }
    if (s.measurements.size() >= 10) out.push_back(std::move(s));
  }
  return out;
}

std::optional<dynamics::State> state_from(const dynamics::Model& model, const Measurement& x) {
  dynamics::State s{};
  s.t = x.t;
  if (x.pose_valid && x.r_world.allFinite() && x.q_world_platform.coeffs().allFinite() &&
      x.q_world_platform.norm() > 0.5) {
    s.r_world = x.r_world;
    s.q_world_platform = x.q_world_platform.normalized();
    s.v_world = x.v_world.allFinite() ? x.v_world : Vec3::Zero();
    s.omega_body = x.omega_body.allFinite() ? x.omega_body : Vec3::Zero();
    return s;
  }
  const std::optional<Vec3> r = forward_kinematics(model.mechanism, x.length);
  if (!r) return std::nullopt;
  s.r_world = *r;
  return s;
}

// Simulates one segment with `model` from `initial`; writes predicted lengths and forces at every usable
// measurement of the segment. False (with a message) when the integration fails.
bool simulate(const dynamics::Model& model, const Recording& rec, const Segment& seg, const dynamics::State& initial,
              std::vector<Vec3>& length, std::vector<Vec3>& force, std::string& message) {
  length.assign(seg.measurements.size(), Vec3::Zero());
  force.assign(seg.measurements.size(), Vec3::Zero());
  const auto& cmds = rec.commands;
  const Measurement& first = rec.measurements[seg.measurements.front()];
  const Command& c0 = cmds[seg.command_of.front()];
  dynamics::Simulator sim(model, initial,
                          dynamics::CommandSchedule::ramp(first.t, command_length_at(c0, first.t), c0.rate));
  std::size_t k = seg.command_of.front() + 1;
  for (std::size_t j = 0; j < seg.measurements.size(); ++j) {
    const double t = rec.measurements[seg.measurements[j]].t;
    // Commands up to and including this instant, each applied at its own stamp (the twin's lockstep).
    for (; k < seg.end_command && cmds[k].t <= t; ++k) {
      if (cmds[k].t > sim.state().t) {
        const dynamics::AdvanceResult r = sim.advance_to(cmds[k].t);
        if (!r.ok()) {
          message = r.message;
          return false;
        }
      }
      sim.set_command(cmds[k].length, cmds[k].rate);
    }
    if (t > sim.state().t) {
      const dynamics::AdvanceResult r = sim.advance_to(t);
      if (!r.ok()) {
        message = r.message;
        return false;
      }
    }
    const dynamics::Evaluation e = dynamics::evaluate(model, sim.state(), sim.command());
    length[j] = e.actuator_length;
    force[j] = e.actuator_force;
  }
  return true;
}

dynamics::State perturbed(const dynamics::State& s, const VectorXd& nuisance, Eigen::Index at) {
  dynamics::State out = s;
  const Vec3 rotation = nuisance.segment<3>(at) * kRotationScale;
  const double angle = rotation.norm();
  if (angle > 0)
    out.q_world_platform = (s.q_world_platform * dynamics::Quat(Eigen::AngleAxisd(angle, rotation / angle))).normalized();
  out.omega_body += nuisance.segment<3>(at + 3) * kOmegaScale;
  return out;
}

// Condition number of a Jacobian whose columns are already scaled; infinite when a column carries nothing.
double condition_of(const MatrixXd& J) {
  if (J.cols() == 0 || J.rows() < J.cols()) return kInf;
  const Eigen::JacobiSVD<MatrixXd> svd(J);
  const VectorXd& s = svd.singularValues();
  if (!(s(s.size() - 1) > 0)) return kInf;
  return s(0) / s(s.size() - 1);
}

struct ServoFit {
  bool ok{false};
  double k_a{0}, c_a{0}, std_k_a{kInf}, std_c_a{kInf};
  double condition{kInf};
  double rms{0};
  std::size_t rows{0};
};

// Step 1: f_i = k_a (l_cmd,i - l_i) - c_a dl_i/dt, linear in (k_a, c_a); columns scaled by the nominal values.
ServoFit fit_servo(const dynamics::Model& nominal, const Recording& rec, const std::vector<Segment>& segments) {
  ServoFit out;
  std::size_t n = 0;
  for (const Segment& s : segments) n += 3 * s.measurements.size();
  if (n < 6) return out;
  const double k0 = nominal.actuator.servo.k_a;
  const double c0 = nominal.actuator.servo.c_a;
  MatrixXd A(static_cast<Eigen::Index>(n), 2);
  VectorXd b(static_cast<Eigen::Index>(n));
  Eigen::Index row = 0;
  for (const Segment& s : segments) {
    for (std::size_t j = 0; j < s.measurements.size(); ++j) {
      const Measurement& x = rec.measurements[s.measurements[j]];
      const Vec3 l_cmd = command_length_at(rec.commands[s.command_of[j]], x.t);
      for (int i = 0; i < 3; ++i, ++row) {
        A(row, 0) = k0 * (l_cmd[i] - x.length[i]);
        A(row, 1) = -c0 * x.length_rate[i];
        b(row) = x.force[i];
      }
    }
  }
  out.rows = n;
  out.condition = condition_of(A);
  const Eigen::ColPivHouseholderQR<MatrixXd> qr(A);
  if (qr.rank() < 2) return out;
  const VectorXd z = qr.solve(b);
  const VectorXd res = b - A * z;
  const double dof = static_cast<double>(n) - 2.0;
  const double s2 = res.squaredNorm() / dof;
  const Eigen::Matrix2d cov = (A.transpose() * A).inverse() * s2;
  out.ok = true;
  out.k_a = k0 * z(0);
  out.c_a = c0 * z(1);
  out.std_k_a = k0 * std::sqrt(cov(0, 0));
  out.std_c_a = c0 * std::sqrt(cov(1, 1));
  out.rms = std::sqrt(res.squaredNorm() / static_cast<double>(n));
  return out;
}

dynamics::Model with_platform(const dynamics::Model& base, const std::array<double, kPlatformParameterCount>& nominal,
                              const VectorXd& z) {
  dynamics::Model m = base;
  for (int j = 0; j < kPlatformParameterCount; ++j) set_in(m, static_cast<Parameter>(j), nominal[j] * (1.0 + z(j)));
  return m;
}

}  // namespace

std::string to_string(Parameter p) {
  switch (p) {
    case Parameter::spring_stiffness_0: return "spring_stiffness_0";
    case Parameter::spring_stiffness_1: return "spring_stiffness_1";
    case Parameter::spring_stiffness_2: return "spring_stiffness_2";
    case Parameter::spring_damping: return "spring_damping";
    case Parameter::mass: return "mass";
    case Parameter::inertia_xx: return "inertia_xx";
    case Parameter::inertia_yy: return "inertia_yy";
    case Parameter::servo_stiffness: return "servo_stiffness";
    case Parameter::servo_damping: return "servo_damping";
  }
  return "unknown";
}

std::string unit_of(Parameter p) {
  switch (p) {
    case Parameter::spring_stiffness_0:
    case Parameter::spring_stiffness_1:
    case Parameter::spring_stiffness_2:
    case Parameter::servo_stiffness: return "N/m";
    case Parameter::spring_damping:
    case Parameter::servo_damping: return "N s/m";
    case Parameter::mass: return "kg";
    case Parameter::inertia_xx:
    case Parameter::inertia_yy: return "kg m^2";
  }
  return "";
}

std::string to_string(Status s) {
  switch (s) {
    case Status::ok: return "ok";
    case Status::ill_conditioned: return "ill_conditioned";
    case Status::no_data: return "no_data";
    case Status::unsupported: return "unsupported";
    case Status::failed: return "failed";
  }
  return "unknown";
}

double value_in(const dynamics::Model& m, Parameter p) {
  switch (p) {
    case Parameter::spring_stiffness_0: return m.mechanism.k * m.spring_stiffness_scale[0];
    case Parameter::spring_stiffness_1: return m.mechanism.k * m.spring_stiffness_scale[1];
    case Parameter::spring_stiffness_2: return m.mechanism.k * m.spring_stiffness_scale[2];
    case Parameter::spring_damping: return m.mechanism.spring_damping;
    case Parameter::mass: return m.total_mass();
    case Parameter::inertia_xx: return m.mechanism.platform.inertia_body(0, 0);
    case Parameter::inertia_yy: return m.mechanism.platform.inertia_body(1, 1);
    case Parameter::servo_stiffness: return m.actuator.servo.k_a;
    case Parameter::servo_damping: return m.actuator.servo.c_a;
  }
  return 0.0;
}

void set_in(dynamics::Model& m, Parameter p, double v) {
  switch (p) {
    // The mechanism's k stays (the closed forms and statics use it); the per-spring scale carries the rest.
    case Parameter::spring_stiffness_0: m.spring_stiffness_scale[0] = v / m.mechanism.k; break;
    case Parameter::spring_stiffness_1: m.spring_stiffness_scale[1] = v / m.mechanism.k; break;
    case Parameter::spring_stiffness_2: m.spring_stiffness_scale[2] = v / m.mechanism.k; break;
    case Parameter::spring_damping: m.mechanism.spring_damping = v; break;
    case Parameter::mass:
      m.mechanism.platform.mass = v;
      m.payload_mass = 0.0;
      break;
    case Parameter::inertia_xx:
    case Parameter::inertia_yy: {
      Mat3& I = m.mechanism.platform.inertia_body;
      const int a = p == Parameter::inertia_xx ? 0 : 1;
      I(2, 2) += v - I(a, a);
      I(a, a) = v;
      break;
    }
    case Parameter::servo_stiffness: m.actuator.servo.k_a = v; break;
    case Parameter::servo_damping: m.actuator.servo.c_a = v; break;
  }
}

std::optional<dynamics::State> initial_state(const dynamics::Model& model, const Recording& recording) {
  const std::vector<Segment> segments = segments_of(recording, Options{});
  if (segments.empty()) return std::nullopt;
  return state_from(model, recording.measurements[segments.front().measurements.front()]);
}

Prediction predict(const dynamics::Model& model, const Recording& recording, const dynamics::State& initial) {
  Prediction out;
  const std::vector<Segment> segments = segments_of(recording, Options{});
  if (segments.empty()) {
    out.ok = false;
    out.message = "no usable measurements";
    return out;
  }
  const Segment& seg = segments.front();
  std::vector<Vec3> length, force;
  try {
    out.ok = simulate(model, recording, seg, initial, length, force, out.message);
  } catch (const std::exception& e) {
    out.ok = false;
    out.message = e.what();
  }
  for (std::size_t j = 0; j < seg.measurements.size() && j < length.size(); ++j)
    out.t.push_back(recording.measurements[seg.measurements[j]].t);
  out.length = std::move(length);
  out.force = std::move(force);
  return out;
}

CentroidSample excitation_path(const Excitation& x, double t) {
  // Envelope w(t): quintic fade 6 s^5 - 15 s^4 + 10 s^3 (zero first and second derivative at both ends).
  double w = 1.0, w1 = 0.0, w2 = 0.0;
  const double tc = std::clamp(t, 0.0, x.duration);
  const auto fade = [&](double s, double sign) {
    w = s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
    w1 = sign * 30.0 * s * s * (1.0 - s) * (1.0 - s) / x.fade;
    w2 = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / (x.fade * x.fade);
  };
  if (tc < x.fade) fade(tc / x.fade, 1.0);
  else if (tc > x.duration - x.fade) fade((x.duration - tc) / x.fade, -1.0);
  CentroidSample out;
  out.position = x.center;
  for (int i = 0; i < 3; ++i) {
    const double om = 2.0 * std::numbers::pi * x.frequency[i];
    const double sn = std::sin(om * tc + x.phase[i]);
    const double cs = std::cos(om * tc + x.phase[i]);
    const double a = x.amplitude[i];
    out.position[i] += w * a * sn;
    out.velocity[i] = w1 * a * sn + w * a * om * cs;
    out.acceleration[i] = w2 * a * sn + 2.0 * w1 * a * om * cs - w * a * om * om * sn;
  }
  if (t != tc) {
    out.velocity.setZero();
    out.acceleration.setZero();
  }
  return out;
}

Result identify(const dynamics::Model& nominal, const Recording& rec, const Options& options) {
  dynamics::validate(nominal);
  Result out;
  out.model = nominal;
  if (nominal.actuator.kind != ActuatorKind::servo) {
    out.status = Status::unsupported;
    out.message = "only the servo actuator model is identified (the rig's model is " +
                  to_string(nominal.actuator.kind) + ")";
    return out;
  }
  std::vector<Segment> segments = segments_of(rec, options);
  if (segments.empty()) {
    out.status = Status::no_data;
    out.message = "no stretch of at least 10 measurements with a command in effect (" +
                  std::to_string(rec.measurements.size()) + " measurements, " + std::to_string(rec.commands.size()) +
                  " commands)";
    return out;
  }

  // Step 1: the servo, linear.
  const ServoFit servo = fit_servo(nominal, rec, segments);
  out.condition_number_actuator = servo.condition;
  out.residual_rms_actuator = servo.rms;
  out.samples_used = servo.rows / 3;
  dynamics::Model base = nominal;
  // The finite differences below need the prediction smooth in the parameters: integration error well under
  // the force change of a 1e-5 relative step (k_a x position error must stay below ~1e-4 N).
  base.integrator.relative_tolerance = std::min(base.integrator.relative_tolerance, 1e-9);
  base.integrator.absolute_tolerance_position = std::min(base.integrator.absolute_tolerance_position, 1e-12);
  base.integrator.absolute_tolerance_velocity = std::min(base.integrator.absolute_tolerance_velocity, 1e-10);
  if (servo.ok) {
    base.actuator.servo.k_a = servo.k_a;
    base.actuator.servo.c_a = servo.c_a;
  }
  if (!servo.ok || !(servo.k_a > 0) || !(servo.c_a >= 0)) {
    // Nothing moved: report every parameter at its nominal value, none identified, rather than an answer.
    for (int j = 0; j < kParameterCount; ++j) {
      const auto p = static_cast<Parameter>(j);
      out.parameters.push_back({p, value_in(nominal, p), value_in(nominal, p), kInf, false});
    }
    out.status = Status::ill_conditioned;
    std::ostringstream msg;
    msg << "the servo regression has no unique solution (condition number " << servo.condition
        << "): the commands never moved the actuators; nothing is identified. Record an excitation goal";
    out.message = msg.str();
    return out;
  }

  // Step 2: output error on the platform, every segment simulated from its own fitted initial state.
  std::size_t total = 0;
  for (const Segment& s : segments) total += s.measurements.size();
  const std::size_t stride = std::max<std::size_t>(1, (total + options.max_residual_samples - 1) /
                                                          std::max<std::size_t>(1, options.max_residual_samples));
  std::size_t rows = 0;
  for (Segment& s : segments) {
    for (std::size_t j = 0; j < s.measurements.size(); j += stride) s.residual_rows.push_back(j);
    rows += 6 * s.residual_rows.size();
    const std::optional<dynamics::State> init = state_from(base, rec.measurements[s.measurements.front()]);
    if (!init) {
      out.status = Status::no_data;
      out.message = "the first measurement of a segment has no pose estimate and no forward kinematics";
      return out;
    }
    s.initial = *init;
  }
  out.residual_samples = rows / 6;
  std::array<double, kPlatformParameterCount> scale{};
  for (int j = 0; j < kPlatformParameterCount; ++j) scale[j] = value_in(nominal, static_cast<Parameter>(j));
  const Eigen::Index np = kPlatformParameterCount;
  const Eigen::Index nn = kNuisancePerSegment * static_cast<Eigen::Index>(segments.size());
  VectorXd z = VectorXd::Zero(np + nn);
  double sigma_length = 1e-5, sigma_force = 0.5;  // first weights; refitted from the residuals each iteration

  // Residual vector (unweighted) at z: lengths then forces per residual row, segment after segment.
  auto residual = [&](const VectorXd& zz, VectorXd& r, std::string& message) -> bool {
    r.resize(static_cast<Eigen::Index>(rows));
    const dynamics::Model model = with_platform(base, scale, zz);
    Eigen::Index row = 0;
    for (std::size_t si = 0; si < segments.size(); ++si) {
      const Segment& s = segments[si];
      std::vector<Vec3> l, f;
      const dynamics::State init = perturbed(s.initial, zz, np + kNuisancePerSegment * static_cast<Eigen::Index>(si));
      try {
        if (!simulate(model, rec, s, init, l, f, message)) return false;
      } catch (const std::exception& e) {
        message = e.what();
        return false;
      }
      for (const std::size_t j : s.residual_rows) {
        const Measurement& x = rec.measurements[s.measurements[j]];
        r.segment<3>(row) = x.length - l[j];
        r.segment<3>(row + 3) = x.force - f[j];
        row += 6;
      }
    }
    return true;
  };
  auto weighted = [&](VectorXd r) {
    for (Eigen::Index i = 0; i < r.size(); i += 6) {
      r.segment<3>(i) /= sigma_length;
      r.segment<3>(i + 3) /= sigma_force;
    }
    return r;
  };
  auto refit_noise = [&](const VectorXd& r) {
    double sl = 0, sf = 0;
    for (Eigen::Index i = 0; i < r.size(); i += 6) {
      sl += r.segment<3>(i).squaredNorm();
      sf += r.segment<3>(i + 3).squaredNorm();
    }
    const double n = static_cast<double>(r.size()) / 2.0;
    // Floors: a noise-free recording must not divide by zero.
    sigma_length = std::max(std::sqrt(sl / n), 1e-9);
    sigma_force = std::max(std::sqrt(sf / n), 1e-6);
  };

  VectorXd r;
  std::string message;
  if (!residual(z, r, message)) {
    out.status = Status::failed;
    out.message = "the nominal model could not be simulated over the recording: " + message;
    return out;
  }
  refit_noise(r);
  double cost = weighted(r).squaredNorm();
  double lambda = 1e-3;
  MatrixXd J(static_cast<Eigen::Index>(rows), np + nn);
  const double h = options.relative_step;
  // Forward differences of the weighted residual; column j is -d(weighted residual)/dz_j.
  auto jacobian_at = [&](const VectorXd& zz, const VectorXd& rw) -> bool {
    for (Eigen::Index j = 0; j < np + nn; ++j) {
      VectorXd zp = zz;
      const double step = j < np ? h : 1e-2;
      zp(j) += step;
      VectorXd rp;
      if (!residual(zp, rp, message)) return false;
      J.col(j) = (rw - weighted(rp)) / step;
    }
    return true;
  };
  int it = 0;
  bool jacobian_current = false;  // J was taken at z (no step accepted since)
  bool converged = false;
  while (it < options.max_iterations && !converged) {
    ++it;
    const VectorXd rw = weighted(r);
    if (!jacobian_at(z, rw)) {
      out.status = Status::failed;
      out.message = "simulation failed while differentiating: " + message;
      return out;
    }
    jacobian_current = true;
    // Levenberg-Marquardt on the normal equations: (J^T J + lambda diag(J^T J)) dz = J^T r.
    const MatrixXd JtJ = J.transpose() * J;
    const VectorXd Jtr = J.transpose() * rw;
    bool improved = false;
    for (int tries = 0; tries < 8 && !improved; ++tries) {
      MatrixXd A = JtJ;
      A.diagonal() += lambda * JtJ.diagonal().cwiseMax(1e-12);
      const VectorXd dz = A.ldlt().solve(Jtr);
      const VectorXd zn = z + dz;
      VectorXd rn;
      if (residual(zn, rn, message) && rn.allFinite()) {
        const double cn = weighted(rn).squaredNorm();
        if (cn < cost) {
          improved = true;
          const double gain = (cost - cn) / cost;
          z = zn;
          r = rn;
          lambda = std::max(lambda / 5.0, 1e-9);
          refit_noise(r);
          cost = weighted(r).squaredNorm();
          jacobian_current = false;
          // Converged: the step is a small fraction of every parameter's standard deviation (the noise weights
          // are refitted each iteration, so the cost itself is no measure of progress).
          const VectorXd std_z = JtJ.ldlt().solve(MatrixXd::Identity(np + nn, np + nn)).diagonal().cwiseSqrt();
          converged = gain < 1e-9 || (dz.head(np).cwiseAbs().array() < 0.05 * std_z.head(np).array()).all();
          if (converged) jacobian_current = true;  // a step that small leaves the Jacobian as it is
          break;
        }
      }
      lambda *= 10.0;
    }
    if (options.on_iteration) options.on_iteration(it, cost, sigma_length, sigma_force);
    if (!improved) converged = true;  // no step lowers the cost: at the minimum within the differences' noise
  }
  out.iterations = it;
  // The covariance and the condition number at the estimate.
  if (!jacobian_current && !jacobian_at(z, weighted(r))) {
    out.status = Status::failed;
    out.message = "simulation failed at the estimate: " + message;
    return out;
  }
  // The physical columns with the nuisance projected out: their conditioning given the unknown initial states.
  MatrixXd Jp = J.leftCols(np);
  if (nn > 0) {
    const MatrixXd N = J.rightCols(nn);
    const Eigen::HouseholderQR<MatrixXd> qr(N);
    const MatrixXd Q = qr.householderQ() * MatrixXd::Identity(N.rows(), nn);
    Jp -= Q * (Q.transpose() * Jp);
  }
  out.condition_number_platform = condition_of(Jp);
  const double dof = std::max(1.0, static_cast<double>(rows) - static_cast<double>(np + nn));
  const double s2 = weighted(r).squaredNorm() / dof;
  const MatrixXd JtJp = Jp.transpose() * Jp;
  const Eigen::FullPivLU<MatrixXd> lu(JtJp);
  MatrixXd cov = MatrixXd::Constant(np, np, kInf);
  if (lu.isInvertible()) cov = lu.inverse() * s2;
  double rl = 0, rf = 0;
  for (Eigen::Index i = 0; i < r.size(); i += 6) {
    rl += r.segment<3>(i).squaredNorm();
    rf += r.segment<3>(i + 3).squaredNorm();
  }
  out.residual_rms_length = std::sqrt(rl / (static_cast<double>(r.size()) / 2.0));
  out.residual_rms_force = std::sqrt(rf / (static_cast<double>(r.size()) / 2.0));

  out.model = with_platform(base, scale, z);
  out.model.integrator = nominal.integrator;
  bool well = out.condition_number_platform <= options.condition_max &&
              out.condition_number_actuator <= options.condition_max;
  std::vector<std::string> weak;
  for (int j = 0; j < kParameterCount; ++j) {
    const auto p = static_cast<Parameter>(j);
    ParameterEstimate e;
    e.parameter = p;
    e.nominal = value_in(nominal, p);
    e.estimate = value_in(out.model, p);
    if (j < kPlatformParameterCount) {
      const double v = cov(j, j);
      e.std = v >= 0 && std::isfinite(v) ? scale[j] * std::sqrt(v) : kInf;
    } else {
      e.std = p == Parameter::servo_stiffness ? servo.std_k_a : servo.std_c_a;
    }
    e.identified = std::isfinite(e.std) && e.std <= options.relative_std_max * std::abs(e.estimate);
    if (!e.identified) weak.push_back(to_string(p));
    out.parameters.push_back(e);
  }
  std::ostringstream msg;
  msg << "condition numbers: platform " << out.condition_number_platform << ", actuator "
      << out.condition_number_actuator << " (limit " << options.condition_max << ")";
  if (!weak.empty()) {
    msg << "; not identified (std above " << options.relative_std_max * 100 << " % of the estimate):";
    for (const auto& w : weak) msg << " " << w;
  }
  out.status = well && weak.empty() ? Status::ok : Status::ill_conditioned;
  if (out.status == Status::ill_conditioned)
    msg << ". The recording does not excite every parameter: record an excitation goal (tt-calibrate README)";
  out.message = msg.str();
  return out;
}

ExcitationDesign design_excitation(const dynamics::Model& nominal, const Excitation& x, double noise_length,
                                   double noise_force, const Options& options) {
  dynamics::validate(nominal);
  ExcitationDesign out;
  const Mechanism& mech = nominal.mechanism;
  const double scale = nominal.actuator.kind == ActuatorKind::servo ? 1.0 + mech.k / nominal.actuator.servo.k_a : 1.0;
  const auto path = [&](double t) { return excitation_path(x, t); };
  const dynamics::CommandSchedule commands = dynamics::ik_command_schedule(mech, path, scale);
  const int n = static_cast<int>(std::lround(x.duration * 1000.0));
  out.length_min = Vec3::Constant(kInf);
  out.length_max = Vec3::Constant(-kInf);
  auto keep_first = [&](const LimitViolations& found) {
    for (const LimitViolation& v : found) {
      const bool seen = std::any_of(out.violations.begin(), out.violations.end(),
                                    [&](const LimitViolation& w) { return name(w) == name(v); });
      if (!seen) out.violations.push_back(v);
    }
  };
  for (int k = 0; k <= n; ++k) {
    const double t = k * 1e-3;
    const dynamics::CommandSample c = commands.at(t);
    const Vec3 l = c.length / scale;  // the pose's lengths, without the servo's deflection
    out.length_min = out.length_min.cwiseMin(l);
    out.length_max = out.length_max.cwiseMax(l);
    out.rate_max = std::max(out.rate_max, c.rate.cwiseAbs().maxCoeff());
    out.acceleration_max = std::max(out.acceleration_max, c.acceleration.cwiseAbs().maxCoeff());
    LimitViolations found;
    check_speed(mech, Quantity::length_rate_commanded, c.rate, found);
    check_acceleration(mech, c.acceleration, found);
    if (k % 10 == 0) {
      const WorkspaceVerdict w = check_workspace(mech, path(t).position);
      found.insert(found.end(), w.violations.begin(), w.violations.end());
    }
    keep_first(found);
  }
  if (!out.violations.empty()) {
    out.identification.status = Status::no_data;
    out.identification.message = "the excitation breaks the rig's limits: " + names(out.violations);
    return out;
  }
  // The nominal rig's run of it, sampled as the lockstep twin reports (a measurement after each command).
  Recording rec;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> unit(0.0, 1.0);
  Vec3 start_force;
  const dynamics::State start = dynamics::equilibrium_state(nominal, path(0.0).position, &start_force);
  dynamics::Simulator sim(nominal, start,
                          dynamics::CommandSchedule::constant(dynamics::holding_command(nominal, start, start_force)));
  for (int k = 1; k <= n; ++k) {
    const double t = k * 1e-3;
    if (!sim.advance_to(t).ok()) {
      out.identification.status = Status::failed;
      out.identification.message = "the nominal rig's simulation along the excitation failed";
      return out;
    }
    const dynamics::CommandSample c = commands.at(t);
    sim.set_command(c.length, c.rate);
    rec.commands.push_back({.t = t, .length = c.length, .rate = c.rate});
    const dynamics::Evaluation e = dynamics::evaluate(nominal, sim.state(), sim.command());
    Measurement m;
    m.t = t;
    m.length = e.actuator_length;
    m.length_rate = e.actuator_rate;
    m.force = e.actuator_force;
    for (int i = 0; i < 3; ++i) {
      m.length[i] += noise_length * unit(rng);
      m.force[i] += noise_force * unit(rng);
    }
    m.pose_valid = true;
    m.r_world = sim.state().r_world;
    m.q_world_platform = sim.state().q_world_platform;
    m.v_world = sim.state().v_world;
    m.omega_body = sim.state().omega_body;
    rec.measurements.push_back(m);
  }
  out.identification = identify(nominal, rec, options);
  return out;
}

}  // namespace tt::calibration
