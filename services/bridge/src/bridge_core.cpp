#include "tt/bridge/bridge_core.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>
#include <spdlog/fmt/fmt.h>

#include "tt/convert/pose_estimate.hpp"
#include "tt/convert/rig_mode.hpp"
#include "tt/core/time.hpp"

namespace tt::bridge {

namespace mm = tt::modbus_map;

namespace {

template <class A>
Vec3 to_vec(const A& a) {
  return Vec3(a[0], a[1], a[2]);
}

// The configuration checked before any member is built from it (the command follower takes the timeout).
BridgeConfig validated(BridgeConfig config) {
  validate(config.mechanism);
  if (!(config.command_timeout > 0) || !std::isfinite(config.command_timeout) || !(config.heartbeat_timeout > 0) ||
      !(config.sensor_stale_time >= 0) || !(config.force_mismatch_max >= 0) || !(config.payload_mass >= 0) ||
      !(config.force_mismatch_moving_max >= 0) || !(config.following_error_max >= 0) ||
      !(config.round_trip_max >= 0) || !(config.command_fresh_time > 0) || !(config.following_error_time > 0) ||
      !(config.round_trip_time > 0) || !(config.force_mismatch_time > 0) || !(config.controller_period >= 0) ||
      !std::isfinite(config.controller_period))
    throw std::invalid_argument("bridge: timeouts must be > 0, thresholds and payload >= 0");
  return config;
}

}  // namespace

BridgeCore::BridgeCore(BridgeConfig config)
    : config_(validated(std::move(config))),
      follower_(config_.command_timeout),
      heartbeat_(config_.heartbeat_timeout, config_.controller_period),
      round_trip_(config_.round_trip_max, config_.round_trip_time),
      staleness_{StalenessWatch(0, config_.sensor_stale_time), StalenessWatch(1, config_.sensor_stale_time),
                 StalenessWatch(2, config_.sensor_stale_time)},
      force_(config_.force_mismatch_time),
      following_{FollowingWatch(0, config_.following_error_max, config_.following_error_time),
                 FollowingWatch(1, config_.following_error_max, config_.following_error_time),
                 FollowingWatch(2, config_.following_error_max, config_.following_error_time)} {
  estimator_model_.mechanism = config_.mechanism;
  estimator_model_.payload_mass = config_.payload_mass;
  estimator_model_.gravity = config_.gravity;
  estimator_model_.gravity_acceleration = config_.gravity_acceleration;
  estimator_model_.force_sensing = {true, config_.hydraulic.viscous_friction, config_.hydraulic.coulomb_friction,
                                    config_.hydraulic.coulomb_speed};
  // The controller reports its last cycle's state, which the bridge stamps when it reads it.
  estimator_model_.noise.stamp = config_.controller_cycle;
  estimation::validate(estimator_model_);
  const ActuatorLimits& lim = config_.mechanism.actuator;
  range_.length_min = lim.length_min;
  range_.length_max = lim.length_max;
  range_.speed_max = lim.speed_max;
}

void BridgeCore::raise(const std::optional<Fault>& fault) {
  // Each cause is reported once until a reset (a fault persists cycle after cycle), but a second cause is
  // added even when its bit is already set, so the text names everything that went wrong.
  if (!fault || !raised_causes_.insert(fault->key()).second) return;
  lifecycle_.raise(fault->bits, fault->reason);
  fault_text_ = fault_text_.empty() ? fault->reason : fault_text_ + "; " + fault->reason;
}

bool BridgeCore::on_command(const tt::ActuatorCommand& command, std::int64_t steady_ns, std::int64_t late_ns) {
  if (!lifecycle_.enabled() || !connected_) return false;
  if (late_ns >= 0 && late_ns <= kLateMax)
    statistics_.command_late_max = std::max(statistics_.command_late_max, seconds(late_ns));
  if (command_ && command.header().stamp_ns() != 0 && command_->header().stamp_ns() != 0)
    statistics_.command_gap_max = std::max(statistics_.command_gap_max,
                                           seconds(command.header().stamp_ns() - command_->header().stamp_ns()));
  follower_.on_command(to_vec(command.length_commanded()), to_vec(command.length_rate_commanded()),
                       command.header().stamp_ns(), steady_ns, late_ns);
  command_ = command;
  command_steady_ns_ = steady_ns;
  command_since_enable_ = true;
  return true;
}

std::string BridgeCore::on_request(tt::RigRequest request, std::int64_t steady_ns) {
  switch (request) {
    case tt::RIG_REQUEST_ENABLE: {
      if (!connected_) return "enable refused: not connected to the servo controller";
      const bool was = lifecycle_.enabled();
      std::string refused = lifecycle_.request(rig::Request::enable);
      if (refused.empty() && !was) {
        command_since_enable_ = false;
        command_.reset();
        follower_.reset();
        enable_hold_length_ = to_vec(last_state_.length_measured());
      }
      return refused;
    }
    case tt::RIG_REQUEST_DISABLE: return lifecycle_.request(rig::Request::disable);
    case tt::RIG_REQUEST_ESTOP: {
      std::string refused = lifecycle_.request(rig::Request::estop);
      if (refused.empty() && raised_causes_.insert({FaultCause::estop, -1}).second)
        fault_text_ = fault_text_.empty() ? "e-stop" : fault_text_ + "; e-stop";
      return refused;
    }
    case tt::RIG_REQUEST_RESET:
      reset_until_ns_ = steady_ns + static_cast<std::int64_t>(config_.reset_pulse_time * 1e9);
      heartbeat_.reset(steady_ns);
      for (StalenessWatch& w : staleness_) w.reset(steady_ns);
      force_.reset();
      for (FollowingWatch& w : following_) w.reset();
      round_trip_.reset();
      raised_causes_.clear();
      fault_text_.clear();
      return lifecycle_.request(rig::Request::reset);
  }
  return "unknown request";
}

void BridgeCore::on_write_failed(const std::string& error) {
  if (!configured_) return;
  raise(Fault{FaultCause::communication, -1, tt::RIG_FAULT_COMMUNICATION, "servo controller: " + error});
  connected_ = false;
  hold_valid_ = false;
}

std::string BridgeCore::fault_text() const { return fault_text_; }

void BridgeCore::estimate_pose(tt::RigState& out, std::int64_t stamp_ns, const Measurement& m) {
  // The chamber force carries the cylinder's friction: the estimator's ForceSensing takes it off at the rate.
  const estimation::Measurement sample{static_cast<double>(stamp_ns) * 1e-9, m.length, m.velocity, m.force};
  convert::write_pose_estimate(estimation::update(estimator_model_, estimator_, sample), out);
}

mm::HoldingImage BridgeCore::hold_registers(const Vec3& length, std::uint16_t control) {
  mm::HostCommand c;
  c.host_heartbeat = host_heartbeat_;
  for (int i = 0; i < 3; ++i) {
    mm::AxisCommand& a = c.axis[static_cast<std::size_t>(i)];
    a.length_target = std::clamp(length[i], range_.length_min, range_.length_max);
    a.control = control;
  }
  // Clamped, finite, rate 0: cannot fail.
  return *mm::encode_command(c, range_).value;
}

CycleOutput BridgeCore::on_read_failed(std::int64_t stamp_ns, const mm::Result<mm::ControllerStatus>& status) {
  CycleOutput out;
  const bool rejected = status.failure == mm::Failure::rejected;
  if (configured_ || rejected) {
    configured_ = true;
    raise(Fault{rejected ? FaultCause::rejected : FaultCause::communication, -1,
                rejected ? tt::RIG_FAULT_CONTROLLER : tt::RIG_FAULT_COMMUNICATION,
                "servo controller: " + status.error});
    tt::RigState s = last_state_;
    s.header().stamp_ns(stamp_ns);
    s.pose_valid(false);
    s.pose_estimate_kind(tt::POSE_ESTIMATE_NONE);
    s.mode(tt::RIG_MODE_FAULT);
    s.fault_flags(lifecycle_.faults());
    s.fault_text(fault_text());
    s.last_command_seq(last_command_seq_);
    last_state_ = s;
    out.state = s;
  }
  connected_ = rejected && connected_;
  if (connected_) {
    // The link is fine but the controller's values are not: disable the axes (the controller holds),
    // targets at the last lengths that passed the checks.
    if (!hold_valid_) {
      hold_length_ = to_vec(last_state_.length_measured());
      hold_valid_ = true;
    }
    out.write = hold_registers(hold_length_, lifecycle_.mode() == rig::RigMode::estop ? mm::kControlEstop : 0);
  } else {
    hold_valid_ = false;
  }
  return out;
}

void BridgeCore::on_connected(const mm::ControllerStatus& st, std::int64_t steady_ns, std::int64_t stamp_ns) {
  // (Re)connected: the supervision clocks start now, so old silence is not held against the controller.
  heartbeat_.restart(st.heartbeat, steady_ns, stamp_ns);
  for (int i = 0; i < 3; ++i)
    staleness_[static_cast<std::size_t>(i)].restart(st.axis[static_cast<std::size_t>(i)].length, steady_ns);
  for (FollowingWatch& w : following_) w.reset();
  round_trip_.reset();
  connected_ = true;
  configured_ = true;
}

void BridgeCore::watch_controller(const mm::ControllerStatus& st, std::int64_t steady_ns, std::int64_t stamp_ns,
                                  double read_round_trip_s) {
  raise(heartbeat_.update(st.heartbeat, steady_ns, stamp_ns));
  raise(round_trip_.update(read_round_trip_s, steady_ns));
  const bool resetting = steady_ns < reset_until_ns_;
  for (int i = 0; i < 3; ++i) {
    const mm::AxisStatus& a = st.axis[static_cast<std::size_t>(i)];
    if (!resetting && a.fault != mm::FaultCode::none &&
        !(a.fault == mm::FaultCode::estop && lifecycle_.mode() == rig::RigMode::estop))
      raise(Fault{FaultCause::axis_fault, i, tt::RIG_FAULT_CONTROLLER,
                  fmt::format("servo controller axis {}: {}", i, mm::to_string(a.fault))});
    raise(staleness_[static_cast<std::size_t>(i)].update(a.length, steady_ns));
  }
}

BridgeCore::Target BridgeCore::follow(std::int64_t steady_ns) const {
  // The target of this cycle while ENABLED: the latest command extrapolated along its rate from the instant it
  // is for to now, as the twin applies l_cmd(t) = l + rate (t - stamp), clamped to stroke and speed; before the
  // first command, the lengths held at the enable. (From its stamp, not its arrival: a command that a loaded
  // host delivers late would otherwise put the target behind the path by the delay, which jitters from one
  // command to the next: 1.5 mm per ms at eq. 31's speed, a rough target that rings the oil column.)
  Target t;
  t.length = enable_hold_length_;
  const std::optional<rig::FollowerTarget> followed = follower_.target(steady_ns);
  if (lifecycle_.enabled() && command_since_enable_ && command_ && followed) {
    // A stream that stopped at rest (no timeout fault) holds where its extrapolation is at the command timeout:
    // its residual rate (the feed-forward's settling sway) is not ramped on for ever.
    const double age = follower_.age(steady_ns);
    const rig::SafeCommand safe = rig::make_safe(config_.mechanism.actuator, followed->length, followed->rate);
    const Vec3 ff = to_vec(command_->force_feedforward());
    if (!safe.finite || !ff.allFinite()) {
      t.finite = false;
    } else {
      t.length = safe.length;
      t.rate = safe.rate;
      t.force = ff.cwiseMax(-range_.force_abs_max).cwiseMin(range_.force_abs_max);
      t.from_command = age <= config_.command_fresh_time;
      t.clamped = safe.clamped;
    }
  }
  return t;
}

std::optional<double> BridgeCore::force_mismatch(const Measurement& m, const Target& target, bool pose_valid,
                                                 bool& moving) {
  // Plausibility of the forces: what the pressures say against what the described mechanism needs. Following a
  // fresh command, tt-ik's feed-forward is the prediction for this instant (pose, inertia, spring damping);
  // the chamber force also carries the cylinder's friction, which the pressures see and the platform does not,
  // so the described friction at the measured velocity is taken off first. At rest (no fresh command), the
  // statics at the measured lengths: the unloaded closed form f = k l, or forward statics with gravity.
  const bool at_rest = m.velocity.cwiseAbs().maxCoeff() < config_.rest_speed;
  moving = config_.force_mismatch_moving_max > 0 && lifecycle_.enabled() && target.from_command && !target.clamped &&
           pose_valid;
  const bool rest = !moving && config_.force_mismatch_max > 0 && at_rest && pose_valid &&
                    !(lifecycle_.enabled() && target.from_command);
  if (moving) {
    const HydraulicParams& h = config_.hydraulic;
    Vec3 platform_force;
    for (int i = 0; i < 3; ++i)
      platform_force[i] = m.force[i] - h.viscous_friction * m.velocity[i] -
                          h.coulomb_friction * std::tanh(m.velocity[i] / h.coulomb_speed);
    const double mismatch = (platform_force - target.force).cwiseAbs().maxCoeff();
    statistics_.force_mismatch_moving_max = std::max(statistics_.force_mismatch_moving_max, mismatch);
    return mismatch;
  }
  if (!rest) return std::nullopt;
  Vec3 expected;
  if (!config_.gravity) {
    expected = config_.mechanism.k * m.length;
  } else {
    Wrench load;
    load.force = Vec3(0.0, 0.0, -(config_.mechanism.platform.mass + config_.payload_mass) * config_.gravity_acceleration);
    const StaticsResult r = forward_statics(config_.mechanism, m.length, load);
    expected = r.exists ? r.loading.force : m.force;
  }
  const double mismatch = (m.force - expected).cwiseAbs().maxCoeff();
  statistics_.force_mismatch_rest_max = std::max(statistics_.force_mismatch_rest_max, mismatch);
  return mismatch;
}

void BridgeCore::watch_motion(const Measurement& m, const Target& target, bool pose_valid, std::int64_t steady_ns) {
  bool moving = false;
  const std::optional<double> mismatch = force_mismatch(m, target, pose_valid, moving);
  raise(force_.update(mismatch, moving ? config_.force_mismatch_moving_max : config_.force_mismatch_max, moving,
                      steady_ns));

  // The bridge's own following-error check: an axis that does not follow its target (a stuck valve, a
  // seized rod) faults here even when the controller's own check is looser or switched off.
  const bool following = lifecycle_.enabled() && target.finite && config_.following_error_max > 0;
  for (int i = 0; i < 3; ++i) {
    if (following)
      statistics_.following_error_max = std::max(statistics_.following_error_max, std::abs(target.length[i] - m.length[i]));
    raise(following_[static_cast<std::size_t>(i)].update(following ? std::optional<double>(target.length[i]) : std::nullopt,
                                                         m.length[i], steady_ns));
  }

  // Command timeout (the twin's rule): the stream stopped while the last one still moved.
  if (lifecycle_.enabled() && command_) {
    const bool cmd_moving = to_vec(command_->length_rate_commanded()).cwiseAbs().maxCoeff() > rig::kMovingRate;
    if (rig::command_timed_out(cmd_moving, seconds(steady_ns - command_steady_ns_), config_.command_timeout))
      raise(Fault{FaultCause::command_timeout, -1, tt::RIG_FAULT_COMMAND_TIMEOUT,
                  fmt::format("no command for more than {} s while moving; holding", config_.command_timeout)});
  }
  if (!target.finite)
    raise(Fault{FaultCause::non_finite, -1, tt::RIG_FAULT_INTERNAL, "a non-finite command reached the bridge"});
}

mm::HoldingImage BridgeCore::registers(const Target& target, const Vec3& length_measured, std::int64_t steady_ns) {
  // A fault raised this cycle has already left ENABLED: nothing of this cycle's command is written.
  if (lifecycle_.enabled()) {
    hold_valid_ = false;
    if (command_since_enable_ && command_) {
      if (last_command_seq_ != command_->header().seq()) clamped_ = target.clamped;
      last_command_seq_ = command_->header().seq();
    }
    mm::HostCommand c;
    c.host_heartbeat = host_heartbeat_;
    for (int i = 0; i < 3; ++i) {
      mm::AxisCommand& a = c.axis[static_cast<std::size_t>(i)];
      a.length_target = std::clamp(target.length[i], range_.length_min, range_.length_max);
      a.rate_target = target.rate[i];
      a.force_feedforward = target.force[i];
      a.control = mm::kControlEnable;
    }
    mm::Result<mm::HoldingImage> image = mm::encode_command(c, range_);
    if (image.ok()) {
      ++commands_written_;
      return *image.value;
    }
    raise(Fault{FaultCause::encode, -1, tt::RIG_FAULT_INTERNAL, "command not encodable: " + image.error});
  }
  // Inactive or fault: axes disabled (the controller holds where it is); targets at the lengths held since
  // leaving ENABLED, never a command.
  if (!hold_valid_) {
    hold_length_ = length_measured;
    hold_valid_ = true;
  }
  std::uint16_t control = 0;
  if (lifecycle_.mode() == rig::RigMode::estop) control |= mm::kControlEstop;
  if (steady_ns < reset_until_ns_) control |= mm::kControlReset;
  return hold_registers(hold_length_, control);
}

CycleOutput BridgeCore::cycle(std::int64_t steady_ns, std::int64_t stamp_ns,
                              const mm::Result<mm::ControllerStatus>& status, double read_round_trip_s) {
  ++host_heartbeat_;
  if (!status.ok()) return on_read_failed(stamp_ns, status);
  const mm::ControllerStatus& st = *status.value;
  if (!connected_) on_connected(st, steady_ns, stamp_ns);
  ++statistics_.cycles;
  statistics_.round_trip_max = std::max(statistics_.round_trip_max, read_round_trip_s);

  Measurement m;
  for (int i = 0; i < 3; ++i) {
    const mm::AxisStatus& a = st.axis[static_cast<std::size_t>(i)];
    m.length[i] = a.length;
    m.velocity[i] = a.velocity;
    m.pressure_a[i] = a.pressure_a;
    m.pressure_b[i] = a.pressure_b;
    m.force[i] = a.pressure_a * config_.hydraulic.area_a() - a.pressure_b * config_.hydraulic.area_b();
  }
  watch_controller(st, steady_ns, stamp_ns, read_round_trip_s);

  tt::RigState s;
  s.header().stamp_ns(heartbeat_.measurement_stamp_ns());
  s.length_measured({m.length[0], m.length[1], m.length[2]});
  s.length_rate_measured({m.velocity[0], m.velocity[1], m.velocity[2]});
  s.force_measured({m.force[0], m.force[1], m.force[2]});
  s.pressure_a({m.pressure_a[0], m.pressure_a[1], m.pressure_a[2]});
  s.pressure_b({m.pressure_b[0], m.pressure_b[1], m.pressure_b[2]});
  estimate_pose(s, heartbeat_.measurement_stamp_ns(), m);
  if (!s.pose_valid())
    raise(Fault{FaultCause::no_kinematics, -1, tt::RIG_FAULT_STROKE_LIMIT,
                "the measured lengths have no forward-kinematics solution"});

  const Target target = follow(steady_ns);
  watch_motion(m, target, s.pose_valid(), steady_ns);

  CycleOutput out;
  out.write = registers(target, m.length, steady_ns);
  s.mode(convert::to_msg(lifecycle_.mode()));
  s.fault_flags(lifecycle_.faults());
  s.fault_text(fault_text());
  s.last_command_seq(last_command_seq_);
  s.clamped(clamped_);
  last_state_ = s;
  out.state = s;
  return out;
}

}  // namespace tt::bridge
