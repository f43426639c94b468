#include "tt/twin_rig/twin_rig.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "tt/core/rest.hpp"
#include "tt/core/time.hpp"
#include "tt/twin_rig/shadow_twin.hpp"

namespace tt::twin_rig {
namespace {

dynamics::Simulator make_simulator(const Config& config) {
  Vec3 force;
  const dynamics::State initial = dynamics::equilibrium_state(config.model, config.start, &force);
  // The first hold: for the servo model the command whose spring carries the equilibrium force.
  const Vec3 hold = dynamics::holding_command(config.model, initial, force);
  return dynamics::Simulator(config.model, initial, dynamics::CommandSchedule::constant(hold));
}

const Config& validated(const Config& config) {
  validate(config);
  return config;
}

bool finite(const dynamics::State& s) {
  return std::isfinite(s.t) && s.r_world.allFinite() && s.q_world_platform.coeffs().allFinite() &&
         s.v_world.allFinite() && s.omega_body.allFinite() && s.pressure_a.allFinite() && s.pressure_b.allFinite() &&
         s.spool.allFinite();
}

// The estimator's sample period while the twin runs it on its own (start(), settle_held_plant()): the state
// rate under a 1 kHz command stream.
constexpr double kSensorPeriod = 1e-3;        // [s]
constexpr int kEstimatorSamplesMax = 2000;    // converging at rest takes about 0.3 s

}  // namespace

void validate(const Config& c) {
  if (!(c.command_timeout > 0)) throw std::invalid_argument("command_timeout must be > 0");
  if (!(c.max_lockstep_jump > 0)) throw std::invalid_argument("max_lockstep_jump must be > 0");
  if (!(c.noise_length >= 0) || !(c.noise_force >= 0)) throw std::invalid_argument("sensor noise must be >= 0");
  if (!c.start.allFinite()) throw std::invalid_argument("start must be finite");
  dynamics::validate(c.model);
}

estimation::EstimatorModel estimator_model(const dynamics::Model& model, double noise_length, double noise_force) {
  estimation::EstimatorModel m;
  m.mechanism = model.mechanism;
  m.payload_mass = model.payload_mass;
  m.gravity = model.gravity;
  m.gravity_acceleration = model.gravity_acceleration;
  if (model.actuator.kind == ActuatorKind::hydraulic) {
    const HydraulicParams& h = model.actuator.hydraulic;
    m.force_sensing.includes_cylinder_friction = true;
    m.force_sensing.viscous_friction = h.viscous_friction;
    m.force_sensing.coulomb_friction = h.coulomb_friction;
    m.force_sensing.coulomb_speed = h.coulomb_speed;
  }
  if (noise_length > 0) m.noise.length = noise_length;
  if (noise_force > 0) m.noise.force = noise_force;
  return m;
}

TwinRig::TwinRig(Config config, std::int64_t steady_start_ns)
    : config_(validated(config)),
      simulator_(make_simulator(config_)),
      follower_(config_.command_timeout),
      noise_(config_.seed),
      estimator_model_(estimator_model(config_.model, config_.noise_length, config_.noise_force)),
      steady_start_ns_(steady_start_ns) {
  if (config_.enabled) lifecycle_.request(rig::Request::enable);
}

std::int64_t TwinRig::ns_of(double t) const {
  return sim_time() ? nanoseconds(t) : steady_start_ns_ + nanoseconds(t);
}

std::int64_t TwinRig::now_ns() const { return ns_of(simulator_.state().t); }

Outcome TwinRig::start() {
  Outcome out;
  if (sim_time()) run_estimator_on_equilibrium(out);
  out.publish = true;
  return out;
}

// Holding: the present command stopped where it stands now, rate zero. (The last command's lengths at its own
// stamp would step the actuators back by rate x the time since that stamp: up to speed_max x command_timeout
// on a timeout.)
void TwinRig::hold() {
  simulator_.set_command(rig::make_safe(limits(), simulator_.command().length, Vec3::Zero()).length, Vec3::Zero());
  last_rate_.setZero();
}

void TwinRig::fault(std::uint32_t bits, const std::string& reason, Outcome& out) {
  const bool was = lifecycle_.mode() == rig::RigMode::fault;
  const bool was_enabled = lifecycle_.enabled();
  lifecycle_.raise(bits, reason);
  hold();
  if (!was) out.fault = reason;
  if (was_enabled && sim_time()) out.settle = true;
}

Outcome TwinRig::on_request(rig::Request request) {
  Outcome out;
  const bool was_enabled = lifecycle_.enabled();
  const std::string refused = lifecycle_.request(request);
  // A new activation follows a new stream: nothing of the one before it is extrapolated or blended.
  if (lifecycle_.enabled() && !was_enabled) follower_.reset();
  if (!refused.empty()) out.refused = refused;
  if (!lifecycle_.enabled()) hold();
  if (was_enabled && !lifecycle_.enabled() && sim_time()) out.settle = true;
  out.publish = true;
  return out;
}

Outcome TwinRig::on_command(const Command& c, std::int64_t steady_ns, std::int64_t late_ns) {
  Outcome out;
  last_command_steady_ns_ = steady_ns;
  const bool sim = sim_time();
  // Sim time: the command's stamp is the rig's next instant; integrate up to it with what was held.
  const double ahead = seconds(c.stamp_ns - now_ns());
  if (sim && ahead > config_.max_lockstep_jump) {
    if (++jump_refusals_ % 100 == 1) {
      char text[192];
      std::snprintf(text, sizeof text, "command %llu stamped %g s ahead of the twin (limit %g s): refused (%llu so far)",
                    static_cast<unsigned long long>(c.seq), ahead, config_.max_lockstep_jump,
                    static_cast<unsigned long long>(jump_refusals_));
      out.notes.push_back({Note::Level::error, text});
    }
    out.publish = true;
    return out;
  }
  if (sim && ahead > 0) advance_to(seconds(c.stamp_ns), out);
  if (lifecycle_.enabled()) {
    if (sim) apply(c, out);
    else follow(c, steady_ns, late_ns, out);
  } else if (++refused_count_ % 500 == 1) {
    out.notes.push_back({Note::Level::warn, "command " + std::to_string(c.seq) + " refused: the rig is not enabled (" +
                                                std::to_string(refused_count_) + " refused so far)"});
  }
  if (sim) out.publish = true;
  return out;
}

void TwinRig::note_clamped(const Command& c, Outcome& out) {
  if (clamped_ && ++clamp_count_ % 100 == 1)
    out.notes.push_back({Note::Level::warn, "command " + std::to_string(c.seq) +
                                                " outside the stroke or speed limits: clamped (" +
                                                std::to_string(clamp_count_) + " so far)"});
}

// Sim time: the command is the rig's input from its stamp on (the lockstep replays exactly what an offline run
// of the same commands computes).
void TwinRig::apply(const Command& c, Outcome& out) {
  const rig::SafeCommand safe = rig::make_safe(limits(), c.length, c.rate);
  if (!safe.finite) {
    fault(rig::fault::internal, "non-finite command (seq " + std::to_string(c.seq) + ")", out);
    return;
  }
  // First-order hold from the command's stamp, l_cmd(t) = length + rate (t - stamp), evaluated at the twin's
  // present (a command stamped before the present is applied without advancing), and kept within the stroke.
  const double since_stamp = seconds(now_ns() - c.stamp_ns);
  const rig::SafeCommand now = rig::make_safe(limits(), safe.length + safe.rate * since_stamp, safe.rate);
  clamped_ = safe.clamped;
  note_clamped(c, out);
  simulator_.set_command(now.length, now.rate);
  last_rate_ = now.rate;
  last_command_seq_ = c.seq;
}

// Wall time: the command joins the stream the follower interprets as the rig's bridge does (the two swap by
// configuration); each tick steers the simulator along the follower's target (steer_to).
void TwinRig::follow(const Command& c, std::int64_t steady_ns, std::int64_t late_ns, Outcome& out) {
  const rig::SafeCommand safe = rig::make_safe(limits(), c.length, c.rate);
  if (!safe.finite) {
    fault(rig::fault::internal, "non-finite command (seq " + std::to_string(c.seq) + ")", out);
    return;
  }
  clamped_ = safe.clamped;
  note_clamped(c, out);
  follower_.on_command(c.length, c.rate, c.stamp_ns, steady_ns, late_ns);
  last_rate_ = safe.rate;
  last_command_seq_ = c.seq;
}

Outcome TwinRig::tick(std::int64_t steady_ns) {
  Outcome out;
  const double t = seconds(steady_ns - steady_start_ns_);
  if (lifecycle_.enabled()) steer_to(t, out);
  advance_to(t, out);
  out.publish = true;
  return out;
}

// Wall time, ENABLED: the simulator's command from its present to t is the chord to the follower's target at t
// (within the stroke and the speed limit). The command stays continuous, and at every tick it is where the
// bridge would have put the controller's target; a tick of 1-2 ms re-samples the parabola to microns.
void TwinRig::steer_to(double t, Outcome& out) {
  const std::optional<rig::FollowerTarget> target = follower_.target(ns_of(t));
  if (!target) return;  // no command since the enable: the hold stays
  const rig::SafeCommand end = rig::make_safe(limits(), target->length, target->rate);
  if (!end.finite) {
    fault(rig::fault::internal, "non-finite command target", out);
    return;
  }
  const double span = t - simulator_.state().t;
  if (span < 1e-6) {
    simulator_.set_command(end.length, end.rate);
    return;
  }
  const Vec3 from = simulator_.command().length;
  const rig::SafeCommand chord = rig::make_safe(limits(), from, (end.length - from) / span);
  simulator_.set_command(chord.length, chord.rate);
}

Outcome TwinRig::watchdog(std::int64_t steady_ns) {
  Outcome out;
  if (!lifecycle_.enabled() || last_command_steady_ns_ == 0) return out;
  const double since = seconds(steady_ns - last_command_steady_ns_);
  if (rig::command_timed_out(last_rate_.cwiseAbs().maxCoeff() > rig::kMovingRate, since, config_.command_timeout)) {
    char reason[128];
    std::snprintf(reason, sizeof reason, "no command for %.3f s while moving (timeout %.3f s)", since,
                  config_.command_timeout);
    fault(rig::fault::command_timeout, reason, out);
    out.publish = true;
  } else if (sim_time() && since > config_.command_timeout && !last_rate_.isZero()) {
    // A stream that ended at rest: its residual rate (the settling sway) is not ramped on for ever. (In wall
    // time the follower's target holds at the timeout.)
    hold();
  }
  return out;
}

// Integrates to t with the command held so far. The ramp of a moving command would leave the stroke if commands
// stopped: each actuator's ramp ends at its stroke end (integrate to the crossing, hold that actuator there, go
// on).
dynamics::AdvanceResult TwinRig::advance_within_stroke(double t) {
  dynamics::AdvanceResult total;
  for (;;) {
    const dynamics::CommandSample c = simulator_.command();
    const double t0 = simulator_.state().t;
    double t_end = t;
    for (int i = 0; i < 3; ++i) {
      if (c.rate[i] == 0.0) continue;
      const double end = c.rate[i] > 0 ? limits().length_max : limits().length_min;
      t_end = std::min(t_end, t0 + std::max(0.0, (end - c.length[i]) / c.rate[i]));
    }
    dynamics::AdvanceResult r = simulator_.advance_to(t_end);
    total.slack_events.insert(total.slack_events.end(), r.slack_events.begin(), r.slack_events.end());
    if (!r.ok() || t_end >= t) {
      total.status = r.status;
      total.message = r.message;
      return total;
    }
    Vec3 length = simulator_.command().length, rate = c.rate;
    for (int i = 0; i < 3; ++i) {
      const double end = rate[i] > 0 ? limits().length_max : limits().length_min;
      if (rate[i] != 0.0 && (end - length[i]) / rate[i] <= 1e-12) {
        length[i] = end;
        rate[i] = 0.0;
      }
    }
    simulator_.set_command(length, rate);
  }
}

void TwinRig::advance_to(double t, Outcome& out) {
  const dynamics::AdvanceResult r = advance_within_stroke(t);
  if (!r.ok()) {
    fault(rig::fault::internal, "integration failed: " + r.message, out);
    simulator_.reset(simulator_.state());
    return;
  }
  for (const dynamics::SlackEvent& e : r.slack_events)
    if (e.slack)
      fault(rig::fault::cable_slack, "cable " + std::to_string(e.cable) + " slack at t = " + std::to_string(e.t) + " s",
            out);
  const Vec3 l = simulator_.sample().length;
  constexpr double kStrokeTolerance = 1e-3;  // servo overshoot allowance before the stroke end stop is a fault
  for (int i = 0; i < 3; ++i)
    if (l[i] < limits().length_min - kStrokeTolerance || l[i] > limits().length_max + kStrokeTolerance)
      fault(rig::fault::stroke_limit,
            "actuator " + std::to_string(i) + " at " + std::to_string(l[i]) + " m, outside the stroke", out);
}

Settling TwinRig::settle_held_plant() {
  Settling result;
  if (!sim_time() || settling_) return result;
  settling_ = true;
  Outcome during;  // the rig is no longer ENABLED: a fault here can only be the settling's own
  // A quarter of the planner's rest (tt/core/rest.hpp), which a goal then meets through the estimator's noise.
  // The sway decays with a time constant of about 12 s: from full speed on eq. 31 this takes about a minute.
  constexpr double kSettleMax = 120.0;  // [s] of rig time
  constexpr RestThresholds kRest{RestThresholds{}.speed / 4, RestThresholds{}.angular_speed / 4};
  // A swing passes through zero speed at each turning point, in every coordinate of a mode at once: rest is
  // below the thresholds at every step for a while (4 periods of the platform's ~25 rad/s swing).
  constexpr double kStep = 0.02, kQuietTime = 1.0;  // [s]
  const double t0 = simulator_.state().t;
  double quiet_since = t0;
  for (double t = t0; t < t0 + kSettleMax;) {
    const dynamics::Sample now = simulator_.sample();
    if (why_moving(now.v_world, now.omega_body, kRest)) quiet_since = std::numeric_limits<double>::infinity();
    else if (quiet_since > t) quiet_since = t;
    if (t - quiet_since >= kQuietTime) break;
    advance_to(std::min(t + kStep, t0 + kSettleMax), during);
    if (!(simulator_.state().t > t)) break;  // the integration failed (a fault says so): no settling
    t = simulator_.state().t;
  }
  const double t_rest = simulator_.state().t;
  result.estimator_converged = run_estimator_on_plant(during);
  settling_ = false;
  const dynamics::Sample s = simulator_.sample();
  result.duration = t_rest - t0;
  result.speed = s.v_world.norm();
  result.angular_speed = s.omega_body.norm();
  result.estimator_time = s.t - t_rest;
  result.fault = during.fault;
  return result;
}

// The equilibrium is stationary: its readings at earlier instants are the same plant with fresh noise. The
// samples run up to the present, so the first report follows them without a gap.
void TwinRig::run_estimator_on_equilibrium(Outcome& out) {
  const dynamics::Sample now = simulator_.sample();
  std::optional<double> converged_after;
  for (int k = kEstimatorSamplesMax; k >= 1; --k) {
    dynamics::Sample before = now;
    before.t = now.t - k * kSensorPeriod;
    const estimation::Estimate e = estimation::update(estimator_model_, estimator_, sense(before));
    if (!converged_after && e.kind == estimation::EstimateKind::dynamic)
      converged_after = (kEstimatorSamplesMax - k + 1) * kSensorPeriod;
  }
  char text[160];
  if (converged_after)
    std::snprintf(text, sizeof text, "estimator run on the equilibrium: converged after %.3f s", *converged_after);
  else
    std::snprintf(text, sizeof text,
                  "estimator run on the equilibrium over %.1f s did not converge: goals are refused (rig_moving) "
                  "until commands run it on", kEstimatorSamplesMax * kSensorPeriod);
  out.notes.push_back({converged_after ? Note::Level::info : Note::Level::warn, text});
}

// Integrates on at the sensor rate until the estimator reports the dynamic estimate; false when it did not
// within the stretch.
bool TwinRig::run_estimator_on_plant(Outcome& out) {
  const double t0 = simulator_.state().t;
  for (int k = 1; k <= kEstimatorSamplesMax; ++k) {
    const double before = simulator_.state().t;
    advance_to(t0 + k * kSensorPeriod, out);
    if (!(simulator_.state().t > before)) return false;  // the integration failed (a fault says so)
    if (estimation::update(estimator_model_, estimator_, sense(simulator_.sample())).kind ==
        estimation::EstimateKind::dynamic)
      return true;
  }
  return false;
}

// What the rig's sensors read of the plant: lengths with noise, and for the hydraulic model the chamber forces
// a pressure-based load cell sees (without the friction it cannot see), with noise.
estimation::Measurement TwinRig::sense(const dynamics::Sample& s) {
  // (A normal distribution needs a positive standard deviation: made only when there is noise.)
  estimation::Measurement m = sensed(config_.model, s);
  if (config_.noise_length > 0) {
    std::normal_distribution<double> noise_l(0.0, config_.noise_length);
    for (int i = 0; i < 3; ++i) m.length[i] += noise_l(noise_);
  }
  if (config_.noise_force > 0) {
    std::normal_distribution<double> noise_f(0.0, config_.noise_force);
    for (int i = 0; i < 3; ++i) m.force[i] += noise_f(noise_);
  }
  return m;
}

Report TwinRig::measure() {
  const dynamics::Sample s = simulator_.sample();
  Report r;
  r.t = s.t;
  r.measured = sense(s);
  r.pressure_a = s.pressure_a;
  r.pressure_b = s.pressure_b;
  r.estimate = estimation::update(estimator_model_, estimator_, r.measured);
  r.mode = lifecycle_.mode();
  r.faults = lifecycle_.faults();
  r.fault_text = lifecycle_.fault_text();
  r.last_command_seq = last_command_seq_;
  r.clamped = clamped_;
  return r;
}

void TwinRig::reset(dynamics::State state) {
  if (!finite(state)) throw std::invalid_argument("TwinRig::reset: the state is not finite");
  if (!sim_time()) state.t = simulator_.state().t;
  const dynamics::CommandSample held = simulator_.command();
  simulator_.reset(state);
  simulator_.set_command(held.length, held.rate);
  estimation::reset(estimator_);
}

}  // namespace tt::twin_rig
