#include "bridge_core.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>
#include <spdlog/fmt/fmt.h>

namespace tt::bridge {

namespace mm = tt::modbus_map;

namespace {

double seconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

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
      !(config.round_trip_time > 0) || !(config.force_mismatch_time > 0))
    throw std::invalid_argument("bridge: timeouts must be > 0, thresholds and payload >= 0");
  return config;
}

}  // namespace

BridgeCore::BridgeCore(BridgeConfig config)
    : config_(validated(std::move(config))), follower_(config_.command_timeout) {
  const ActuatorLimits& lim = config_.mechanism.actuator;
  range_.length_min = lim.length_min;
  range_.length_max = lim.length_max;
  range_.speed_max = lim.speed_max;
}

void BridgeCore::raise(std::uint32_t bits, const std::string& cause, const std::string& reason) {
  // Each cause is reported once until a reset (a fault persists cycle after cycle), but a second cause is
  // added even when its bit is already set, so the text names everything that went wrong.
  if (!raised_causes_.insert(cause).second) return;
  lifecycle_.raise(bits, reason);
  fault_text_ = fault_text_.empty() ? reason : fault_text_ + "; " + reason;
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
      if (refused.empty() && raised_causes_.insert("estop").second)
        fault_text_ = fault_text_.empty() ? "e-stop" : fault_text_ + "; e-stop";
      return refused;
    }
    case tt::RIG_REQUEST_RESET:
      reset_until_ns_ = steady_ns + static_cast<std::int64_t>(config_.reset_pulse_time * 1e9);
      heartbeat_changed_ns_ = steady_ns;
      for (auto& t : length_changed_ns_) t = steady_ns;
      force_mismatch_since_ns_ = -1;
      following_since_ns_ = {-1, -1, -1};
      slow_since_ns_ = -1;
      slow_reads_ = 0;
      raised_causes_.clear();
      fault_text_.clear();
      return lifecycle_.request(rig::Request::reset);
  }
  return "unknown request";
}

void BridgeCore::on_write_failed(const std::string& error) {
  if (!configured_) return;
  raise(tt::RIG_FAULT_COMMUNICATION, "communication", "servo controller: " + error);
  connected_ = false;
  hold_valid_ = false;
}

std::string BridgeCore::fault_text() const { return fault_text_; }

void BridgeCore::estimate_pose(tt::RigState& out, const Vec3& length, const Vec3& force) {
  (void)force;
  const double m = config_.mechanism.platform.mass + config_.payload_mass;
  out.pose_valid(false);
  if (!config_.gravity) {
    // Without a load the statics' answer is the closed form (A = I).
    if (const auto r = forward_kinematics(config_.mechanism, length)) {
      out.pose_valid(true);
      out.position_estimate_base({(*r)[0], (*r)[1], (*r)[2]});
      out.orientation_estimate_wxyz({1.0, 0.0, 0.0, 0.0});
    }
    return;
  }
  Wrench load;
  load.force = Vec3(0.0, 0.0, -m * config_.gravity_acceleration);
  const StaticsResult s = forward_statics(config_.mechanism, length, load);
  if (!s.exists || !s.converged) return;
  const Eigen::Quaterniond q(s.pose.A_world_platform);
  out.pose_valid(true);
  out.position_estimate_base({s.pose.r_world[0], s.pose.r_world[1], s.pose.r_world[2]});
  out.orientation_estimate_wxyz({q.w(), q.x(), q.y(), q.z()});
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

CycleOutput BridgeCore::cycle(std::int64_t steady_ns, std::int64_t stamp_ns,
                              const mm::Result<mm::ControllerStatus>& status, double read_round_trip_s) {
  CycleOutput out;
  ++host_heartbeat_;
  if (!status.ok()) {
    const bool rejected = status.error.rfind(kRejectedPrefix, 0) == 0;
    if (configured_ || rejected) {
      configured_ = true;
      raise(rejected ? tt::RIG_FAULT_CONTROLLER : tt::RIG_FAULT_COMMUNICATION, rejected ? "rejected" : "communication",
            "servo controller: " + status.error);
      tt::RigState s = last_state_;
      s.header().stamp_ns(stamp_ns);
      s.pose_valid(false);
      s.mode(tt::RIG_MODE_FAULT);
      s.fault_flags(lifecycle_.faults());
      s.fault_text(fault_text());
      s.last_command_seq(last_command_seq_);
      last_state_ = s;
      out.state = s;
    }
    connected_ = rejected && connected_;
    comm_error_ = status.error;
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
  const mm::ControllerStatus& st = *status.value;
  if (!connected_) {
    // (Re)connected: the supervision clocks start now, so old silence is not held against the controller.
    heartbeat_previous_ = st.heartbeat;
    heartbeat_changed_ns_ = steady_ns;
    measurement_stamp_ns_ = stamp_ns;
    measurement_stamp_valid_ = true;
    for (int i = 0; i < 3; ++i) {
      length_counts_previous_[static_cast<std::size_t>(i)] =
          static_cast<std::int32_t>(std::lround(st.axis[static_cast<std::size_t>(i)].length / mm::kLengthPerCount));
      length_changed_ns_[static_cast<std::size_t>(i)] = steady_ns;
    }
    following_since_ns_ = {-1, -1, -1};
    slow_since_ns_ = -1;
    slow_reads_ = 0;
    connected_ = true;
    configured_ = true;
  }
  ++statistics_.cycles;
  statistics_.round_trip_max = std::max(statistics_.round_trip_max, read_round_trip_s);

  Vec3 length;
  Vec3 velocity;
  Vec3 force;
  Vec3 p_a;
  Vec3 p_b;
  for (int i = 0; i < 3; ++i) {
    const mm::AxisStatus& a = st.axis[static_cast<std::size_t>(i)];
    length[i] = a.length;
    velocity[i] = a.velocity;
    p_a[i] = a.pressure_a;
    p_b[i] = a.pressure_b;
    force[i] = a.pressure_a * config_.hydraulic.area_a() - a.pressure_b * config_.hydraulic.area_b();
  }

  // Supervision of the controller. A status whose heartbeat has not moved since the last read is a repeat of
  // a measurement already taken (a controller cycle running late): it keeps the stamp of the first read that
  // saw it, so nothing downstream takes an old measurement for a new one.
  if (st.heartbeat != heartbeat_previous_ || !measurement_stamp_valid_) {
    heartbeat_previous_ = st.heartbeat;
    heartbeat_changed_ns_ = steady_ns;
    measurement_stamp_ns_ = stamp_ns;
    measurement_stamp_valid_ = true;
  } else if (seconds(steady_ns - heartbeat_changed_ns_) > config_.heartbeat_timeout) {
    raise(tt::RIG_FAULT_CONTROLLER, "heartbeat", fmt::format("servo controller heartbeat stale for more than {} s",
                                                config_.heartbeat_timeout));
  }
  // A link that still answers, but later than the control rate can use: every read slow for round_trip_time
  // (and at least three of them, so one starved pair of cycles is not a trend).
  if (config_.round_trip_max > 0 && read_round_trip_s > config_.round_trip_max) {
    if (slow_since_ns_ < 0) slow_since_ns_ = steady_ns;
    ++slow_reads_;
    if (slow_reads_ >= 3 && seconds(steady_ns - slow_since_ns_) >= config_.round_trip_time)
      raise(tt::RIG_FAULT_COMMUNICATION, "late replies",
            fmt::format("servo controller replies late: Modbus round trip {:.1f} ms, over {:.1f} ms for {} s",
                        read_round_trip_s * 1e3, config_.round_trip_max * 1e3, config_.round_trip_time));
  } else {
    slow_since_ns_ = -1;
    slow_reads_ = 0;
  }
  const bool resetting = steady_ns < reset_until_ns_;
  for (int i = 0; i < 3; ++i) {
    const mm::AxisStatus& a = st.axis[static_cast<std::size_t>(i)];
    if (!resetting && a.fault != mm::FaultCode::none &&
        !(a.fault == mm::FaultCode::estop && lifecycle_.mode() == rig::RigMode::estop))
      raise(tt::RIG_FAULT_CONTROLLER, fmt::format("axis {} fault", i),
            fmt::format("servo controller axis {}: {}", i, mm::to_string(a.fault)));
    const auto counts = static_cast<std::int32_t>(std::lround(a.length / mm::kLengthPerCount));
    if (counts != length_counts_previous_[static_cast<std::size_t>(i)]) {
      length_counts_previous_[static_cast<std::size_t>(i)] = counts;
      length_changed_ns_[static_cast<std::size_t>(i)] = steady_ns;
    } else if (config_.sensor_stale_time > 0 &&
               seconds(steady_ns - length_changed_ns_[static_cast<std::size_t>(i)]) > config_.sensor_stale_time) {
      raise(tt::RIG_FAULT_CONTROLLER, fmt::format("axis {} frozen", i),
            fmt::format("axis {} length transducer frozen (unchanged for more than {} s)", i, config_.sensor_stale_time));
    }
  }

  tt::RigState s;
  s.header().stamp_ns(measurement_stamp_ns_);
  s.length_measured({length[0], length[1], length[2]});
  s.length_rate_measured({velocity[0], velocity[1], velocity[2]});
  s.force_measured({force[0], force[1], force[2]});
  s.pressure_a({p_a[0], p_a[1], p_a[2]});
  s.pressure_b({p_b[0], p_b[1], p_b[2]});
  estimate_pose(s, length, force);
  if (!s.pose_valid()) raise(tt::RIG_FAULT_STROKE_LIMIT, "no fk", "the measured lengths have no forward-kinematics solution");

  // The target of this cycle while ENABLED: the latest command extrapolated along its rate from the instant it
  // is for to now, as the twin applies l_cmd(t) = l + rate (t - stamp), clamped to stroke and speed; before the
  // first command, the lengths held at the enable. (From its stamp, not its arrival: a command that a loaded
  // host delivers late would otherwise put the target behind the path by the delay, which jitters from one
  // command to the next: 1.5 mm per ms at eq. 31's speed, a rough target that rings the oil column.)
  Vec3 target_length = enable_hold_length_;
  Vec3 target_rate = Vec3::Zero();
  Vec3 target_force = Vec3::Zero();
  bool target_from_command = false;
  bool target_clamped = false;
  bool target_finite = true;
  const std::optional<rig::FollowerTarget> followed = follower_.target(steady_ns);
  if (lifecycle_.enabled() && command_since_enable_ && command_ && followed) {
    // A stream that stopped at rest (no timeout fault) holds where its extrapolation is at the command timeout:
    // its residual rate (the feed-forward's settling sway) is not ramped on for ever.
    const double age = follower_.age(steady_ns);
    const rig::SafeCommand safe = rig::make_safe(config_.mechanism.actuator, followed->length, followed->rate);
    const Vec3 ff = to_vec(command_->force_feedforward());
    if (!safe.finite || !ff.allFinite()) {
      target_finite = false;
    } else {
      target_length = safe.length;
      target_rate = safe.rate;
      target_force = ff.cwiseMax(-range_.force_abs_max).cwiseMin(range_.force_abs_max);
      target_from_command = age <= config_.command_fresh_time;
      target_clamped = safe.clamped;
    }
  }

  // Plausibility of the forces: what the pressures say against what the described mechanism needs. Following a
  // fresh command, tt-ik's feed-forward is the prediction for this instant (pose, inertia, spring damping);
  // the chamber force also carries the cylinder's friction, which the pressures see and the platform does not,
  // so the described friction at the measured velocity is taken off first. At rest (no fresh command), the
  // statics at the measured lengths: the unloaded closed form f = k l, or forward statics with gravity.
  const bool at_rest = velocity.cwiseAbs().maxCoeff() < config_.rest_speed;
  const bool check_moving = config_.force_mismatch_moving_max > 0 && lifecycle_.enabled() && target_from_command &&
                            !target_clamped && s.pose_valid();
  const bool check_rest = !check_moving && config_.force_mismatch_max > 0 && at_rest && s.pose_valid() &&
                          !(lifecycle_.enabled() && target_from_command);
  if (check_moving || check_rest) {
    double mismatch = 0.0;
    double bound = 0.0;
    if (check_moving) {
      const dynamics::HydraulicParams& h = config_.hydraulic;
      Vec3 platform_force;
      for (int i = 0; i < 3; ++i)
        platform_force[i] = force[i] - h.viscous_friction * velocity[i] -
                            h.coulomb_friction * std::tanh(velocity[i] / h.coulomb_speed);
      mismatch = (platform_force - target_force).cwiseAbs().maxCoeff();
      bound = config_.force_mismatch_moving_max;
      statistics_.force_mismatch_moving_max = std::max(statistics_.force_mismatch_moving_max, mismatch);
    } else {
      Vec3 expected;
      if (!config_.gravity) {
        expected = config_.mechanism.k * length;
      } else {
        Wrench load;
        load.force =
            Vec3(0.0, 0.0, -(config_.mechanism.platform.mass + config_.payload_mass) * config_.gravity_acceleration);
        const StaticsResult r = forward_statics(config_.mechanism, length, load);
        expected = r.exists ? r.loading.force : force;
      }
      mismatch = (force - expected).cwiseAbs().maxCoeff();
      bound = config_.force_mismatch_max;
      statistics_.force_mismatch_rest_max = std::max(statistics_.force_mismatch_rest_max, mismatch);
    }
    if (mismatch > bound) {
      if (force_mismatch_since_ns_ < 0) force_mismatch_since_ns_ = steady_ns;
      if (seconds(steady_ns - force_mismatch_since_ns_) >= config_.force_mismatch_time)
        raise(tt::RIG_FAULT_FORCE_LIMIT, "force mismatch",
              check_moving
                  ? fmt::format("measured forces disagree with the feed-forward while moving by {:.1f} N (bound "
                                "{:.1f} N; broken spring or unexpected load?)",
                                mismatch, bound)
                  : fmt::format("measured forces disagree with the described mechanism at rest by {:.1f} N (bound "
                                "{:.1f} N; broken spring or unexpected load?)",
                                mismatch, bound));
    } else {
      force_mismatch_since_ns_ = -1;
    }
  } else {
    force_mismatch_since_ns_ = -1;
  }

  // The bridge's own following-error check: an axis that does not follow its target (a stuck valve, a
  // seized rod) faults here even when the controller's own check is looser or switched off.
  for (int i = 0; i < 3; ++i) {
    auto& since = following_since_ns_[static_cast<std::size_t>(i)];
    if (!lifecycle_.enabled() || !target_finite || config_.following_error_max <= 0) {
      since = -1;
      continue;
    }
    const double error = std::abs(target_length[i] - length[i]);
    statistics_.following_error_max = std::max(statistics_.following_error_max, error);
    if (error <= config_.following_error_max) {
      since = -1;
    } else {
      if (since < 0) since = steady_ns;
      if (seconds(steady_ns - since) >= config_.following_error_time)
        raise(tt::RIG_FAULT_CONTROLLER, fmt::format("axis {} following", i),
              fmt::format("axis {} does not follow: target {:.4f} m, measured {:.4f} m (over {:.0f} mm for {} s)", i,
                          target_length[i], length[i], config_.following_error_max * 1e3,
                          config_.following_error_time));
    }
  }

  // Command timeout (the twin's rule): the stream stopped while the last one still moved.
  if (lifecycle_.enabled() && command_) {
    const bool moving = to_vec(command_->length_rate_commanded()).cwiseAbs().maxCoeff() > rig::kMovingRate;
    if (rig::command_timed_out(moving, seconds(steady_ns - command_steady_ns_), config_.command_timeout))
      raise(tt::RIG_FAULT_COMMAND_TIMEOUT, "timeout",
            fmt::format("no command for more than {} s while moving; holding", config_.command_timeout));
  }
  if (!target_finite) raise(tt::RIG_FAULT_INTERNAL, "non-finite", "a non-finite command reached the bridge");

  // What to write (a fault raised above has already left ENABLED: nothing of this cycle's command is written).
  if (lifecycle_.enabled()) {
    hold_valid_ = false;
    if (command_since_enable_ && command_) {
      if (last_command_seq_ != command_->header().seq()) clamped_ = target_clamped;
      last_command_seq_ = command_->header().seq();
    }
    mm::HostCommand c;
    c.host_heartbeat = host_heartbeat_;
    for (int i = 0; i < 3; ++i) {
      mm::AxisCommand& a = c.axis[static_cast<std::size_t>(i)];
      a.length_target = std::clamp(target_length[i], range_.length_min, range_.length_max);
      a.rate_target = target_rate[i];
      a.force_feedforward = target_force[i];
      a.control = mm::kControlEnable;
    }
    mm::Result<mm::HoldingImage> image = mm::encode_command(c, range_);
    if (image.ok()) {
      out.write = *image.value;
      ++commands_written_;
    } else {
      raise(tt::RIG_FAULT_INTERNAL, "encode", "command not encodable: " + image.error);
    }
  }
  if (!lifecycle_.enabled()) {
    // Inactive or fault: axes disabled (the controller holds where it is); targets at the lengths held since
    // leaving ENABLED, never a command.
    if (!hold_valid_) {
      hold_length_ = length;
      hold_valid_ = true;
    }
    std::uint16_t control = 0;
    if (lifecycle_.mode() == rig::RigMode::estop) control |= mm::kControlEstop;
    if (steady_ns < reset_until_ns_) control |= mm::kControlReset;
    out.write = hold_registers(hold_length_, control);
  }

  switch (lifecycle_.mode()) {
    case rig::RigMode::disabled: s.mode(tt::RIG_MODE_DISABLED); break;
    case rig::RigMode::enabled: s.mode(tt::RIG_MODE_ENABLED); break;
    case rig::RigMode::fault: s.mode(tt::RIG_MODE_FAULT); break;
    case rig::RigMode::estop: s.mode(tt::RIG_MODE_ESTOP); break;
  }
  s.fault_flags(lifecycle_.faults());
  s.fault_text(fault_text());
  s.last_command_seq(last_command_seq_);
  s.clamped(clamped_);
  last_state_ = s;
  out.state = s;
  return out;
}

}  // namespace tt::bridge
