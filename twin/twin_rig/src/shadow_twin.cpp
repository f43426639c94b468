#include "tt/twin_rig/shadow_twin.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "tt/core/time.hpp"
#include "tt/rig_safety/command_follower.hpp"
#include "tt/rig_safety/rig_safety.hpp"

namespace tt::twin_rig {
namespace {

bool has_pose(const estimation::Estimate& e) {
  return e.kind != estimation::EstimateKind::none && e.r_world.allFinite() && e.q_world_platform.coeffs().allFinite();
}

bool finite(const RigMeasurement& m) {
  return m.measured.length.allFinite() && m.measured.length_rate.allFinite() && m.measured.force.allFinite() &&
         m.pressure_a.allFinite() && m.pressure_b.allFinite();
}

// The estimated pose moved onto the measured lengths: the centroid that gives the measured actuator lengths
// with the estimated orientation (Newton on the 3 x 3 system, from the estimate), and the velocity that gives the
// measured length rates with the estimated angular velocity. A pose estimate may trade its lengths against the
// forces it also fits (a hydraulic rig's friction biases them at rest by up to millimetres); the shadow's
// prediction of the lengths must start where the transducers are, or the reset itself is a residual.
void fit_to_lengths(const dynamics::Model& model, dynamics::State& s, const Vec3& length, const Vec3& length_rate) {
  const auto lengths_at = [&](const Vec3& r, const Vec3& v) {
    dynamics::State x = s;
    x.r_world = r;
    x.v_world = v;
    const dynamics::Sample sample = dynamics::make_sample(model, x, {});
    return std::pair<Vec3, Vec3>{sample.length, sample.length_rate};
  };
  constexpr double kStep = 1e-6;  // [m]: central differences of lengths that are smooth in r
  Vec3 r = s.r_world;
  for (int iteration = 0; iteration < 8; ++iteration) {
    const Vec3 residual = lengths_at(r, s.v_world).first - length;
    if (residual.cwiseAbs().maxCoeff() < 1e-9) break;
    Eigen::Matrix3d jacobian;
    for (int k = 0; k < 3; ++k) {
      const Vec3 dr = Vec3::Unit(k) * kStep;
      jacobian.col(k) = (lengths_at(r + dr, s.v_world).first - lengths_at(r - dr, s.v_world).first) / (2 * kStep);
    }
    const Vec3 step = jacobian.partialPivLu().solve(residual);
    if (!step.allFinite() || step.norm() > 0.05) return;  // no fit near: keep the estimate
    r -= step;
  }
  // Rates are affine in v at a fixed pose: dl/dt = J v + (the part of omega).
  const Vec3 rate0 = lengths_at(r, Vec3::Zero()).second;
  Eigen::Matrix3d rate_jacobian;
  for (int k = 0; k < 3; ++k) rate_jacobian.col(k) = lengths_at(r, Vec3::Unit(k)).second - rate0;
  const Vec3 v = rate_jacobian.partialPivLu().solve(length_rate - rate0);
  s.r_world = r;
  if (v.allFinite()) s.v_world = v;
}

}  // namespace

void validate(const ShadowConfig& c) {
  if (!(c.resync_period >= 0) || !std::isfinite(c.resync_period))
    throw std::invalid_argument("resync_period must be >= 0 (0: never)");
  if (!(c.command_timeout > 0) || !std::isfinite(c.command_timeout)) throw std::invalid_argument("command_timeout must be > 0");
  dynamics::validate(c.model);
}

estimation::Measurement sensed(const dynamics::Model& model, const dynamics::Sample& s) {
  Vec3 force = s.force;
  if (model.actuator.kind == ActuatorKind::hydraulic) {
    const HydraulicParams& h = model.actuator.hydraulic;
    force = s.pressure_a * h.area_a() - s.pressure_b * h.area_b();
  }
  return {s.t, s.length, s.length_rate, force};
}

ShadowTwin::ShadowTwin(ShadowConfig config)
    : config_((validate(config), std::move(config))), follower_(config_.command_timeout) {}

double ShadowTwin::t_of(std::int64_t stamp_ns) const { return seconds(stamp_ns - origin_ns_); }

void ShadowTwin::on_command(const Command& c) {
  if (!c.length.allFinite() || !c.rate.allFinite()) {
    ++dropped_commands_;
    return;
  }
  // Commands come in stamp order from one writer; a late one is put where its stamp says.
  auto at = std::upper_bound(pending_.begin(), pending_.end(), c.stamp_ns,
                             [](std::int64_t s, const Command& p) { return s < p.stamp_ns; });
  pending_.insert(at, c);
}

// The rig's measured state as a plant state of the model: the estimated pose and velocity; a hydraulic rig's
// measured chamber pressures; the spool, which no sensor reports, where the shadow has it.
void ShadowTwin::resync(const RigMeasurement& m) {
  dynamics::State s = simulator_->state();
  s.r_world = m.estimate.r_world;
  s.q_world_platform = m.estimate.q_world_platform;
  s.v_world = m.estimate.v_world;
  s.omega_body = m.estimate.omega_body;
  fit_to_lengths(config_.model, s, m.measured.length, m.measured.length_rate);
  if (config_.model.actuator.kind == ActuatorKind::hydraulic) {
    s.pressure_a = m.pressure_a;
    s.pressure_b = m.pressure_b;
  }
  const dynamics::CommandSample held = simulator_->command();
  simulator_->reset(s);
  simulator_->set_command(held.length, held.rate);
  last_resync_t_ = s.t;
  ++resyncs_;
}

void ShadowTwin::start(const RigMeasurement& m) {
  origin_ns_ = m.stamp_ns;
  dynamics::State s = dynamics::equilibrium_state(config_.model, m.estimate.r_world);
  s.t = 0.0;
  simulator_.emplace(config_.model, s, dynamics::CommandSchedule::constant(Vec3::Zero()));
  resync(m);
  // The rig holds what it measures: its actuators carry the measured forces (a servo's command sits f / k_a
  // beyond its length).
  simulator_->set_command(dynamics::holding_command(config_.model, simulator_->state(), m.measured.force), Vec3::Zero());
  last_stamp_ns_ = m.stamp_ns;
  enabled_ = m.enabled;
}

void ShadowTwin::hold() {
  const Vec3 length = simulator_->command().length;
  simulator_->set_command(rig::make_safe(config_.model.mechanism.actuator, length, Vec3::Zero()).length, Vec3::Zero());
  held_ = true;
}

bool ShadowTwin::advance_to(double t) {
  if (t <= simulator_->state().t) return true;
  const dynamics::AdvanceResult r = simulator_->advance_to(t);
  if (r.ok()) return true;
  failure_ = "integration failed at t = " + std::to_string(simulator_->state().t) + " s: " + r.message;
  return false;
}

// Each command from its stamp on, l_cmd(t) = length + rate (t - stamp), within the stroke; one stamped before
// the shadow's present (it came late) is applied at the present, along its own ramp, and one stamped after the
// measurement (a stamp ahead of the rig's clock) at the measurement.
bool ShadowTwin::apply_commands(const RigMeasurement& m) {
  const ActuatorLimits& limits = config_.model.mechanism.actuator;
  const double t = t_of(m.stamp_ns);
  const auto applied = [&](const Command& c) {
    return m.last_command_seq > 0 ? c.seq <= m.last_command_seq : c.stamp_ns <= m.stamp_ns && enabled_ && m.enabled;
  };
  const auto due = [&](const Command& c) { return m.last_command_seq > 0 ? c.seq <= m.last_command_seq : c.stamp_ns <= m.stamp_ns; };
  while (!pending_.empty() && due(pending_.front())) {
    const Command c = pending_.front();
    pending_.pop_front();
    if (!applied(c)) continue;
    if (config_.commands == CommandInterpretation::follower) {
      // Taken by the rig between the previous measurement and this one: at the previous one, or at its stamp.
      const std::int64_t taken_ns = std::clamp(c.stamp_ns, previous_stamp_ns_, m.stamp_ns);
      const rig::SafeCommand safe = rig::make_safe(limits, c.length, c.rate);
      follower_.on_command(safe.length, safe.rate, c.stamp_ns, taken_ns, taken_ns - c.stamp_ns);
      last_command_seq_ = c.seq;
      continue;
    }
    const double t_stamp = t_of(c.stamp_ns);
    if (!advance_to(std::min(t_stamp, t))) return false;
    const double since_stamp = simulator_->state().t - t_stamp;
    const rig::SafeCommand safe = rig::make_safe(limits, c.length, c.rate);
    const rig::SafeCommand now = rig::make_safe(limits, safe.length + safe.rate * since_stamp, safe.rate);
    simulator_->set_command(now.length, now.rate);
    last_command_seq_ = c.seq;
    last_command_t_ = t_stamp;
    held_ = false;
  }
  // The follower's timeout: the last ramp stops where it stands at stamp + timeout.
  if (config_.commands == CommandInterpretation::lockstep && !held_ && t - last_command_t_ > config_.command_timeout) {
    if (!advance_to(std::max(simulator_->state().t, last_command_t_ + config_.command_timeout))) return false;
    hold();
  }
  return true;
}

// The simulator's command from its present to t: the chord to the follower's target at t.
void ShadowTwin::steer_to(double t) {
  const std::optional<rig::FollowerTarget> target = follower_.target(origin_ns_ + nanoseconds(t));
  if (!target) return;  // no command since the enable: the hold stays
  const ActuatorLimits& limits = config_.model.mechanism.actuator;
  const rig::SafeCommand end = rig::make_safe(limits, target->length, target->rate);
  const double span = t - simulator_->state().t;
  if (span < 1e-6) {
    simulator_->set_command(end.length, end.rate);
    return;
  }
  const Vec3 from = simulator_->command().length;
  const rig::SafeCommand chord = rig::make_safe(limits, from, (end.length - from) / span);
  simulator_->set_command(chord.length, chord.rate);
}

std::optional<Prediction> ShadowTwin::on_measurement(const RigMeasurement& m) {
  if (!finite(m)) return std::nullopt;
  if (!simulator_) {
    if (!has_pose(m.estimate)) return std::nullopt;
    start(m);
    return std::nullopt;
  }
  if (m.stamp_ns <= last_stamp_ns_) return std::nullopt;
  previous_stamp_ns_ = last_stamp_ns_;
  last_stamp_ns_ = m.stamp_ns;
  const double t = t_of(m.stamp_ns);
  if (config_.commands == CommandInterpretation::follower && !enabled_ && m.enabled) follower_.reset();
  const bool applied = apply_commands(m);
  if (applied && config_.commands == CommandInterpretation::follower && enabled_ && m.enabled) steer_to(t);
  if (!applied || !advance_to(t)) {
    simulator_.reset();
    ++restarts_;
    return std::nullopt;
  }
  if (enabled_ && !m.enabled) hold();
  const bool enabled_again = !enabled_ && m.enabled;
  enabled_ = m.enabled;

  Prediction p;
  p.stamp_ns = m.stamp_ns;
  p.plant = simulator_->sample();
  p.predicted = sensed(config_.model, p.plant);
  p.last_command_seq = last_command_seq_;
  const bool periodic = config_.resync_period > 0 && t - last_resync_t_ >= config_.resync_period;
  if ((periodic || enabled_again) && m.estimate.kind == estimation::EstimateKind::dynamic) {
    resync(m);
    p.resynced = true;
  }
  return p;
}

}  // namespace tt::twin_rig
