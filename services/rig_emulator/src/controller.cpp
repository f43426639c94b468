#include "tt/rig_emulator/controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <spdlog/spdlog.h>

namespace tt::rig_emulator {

namespace mm = tt::modbus_map;

namespace {

dynamics::Simulator make_simulator(const ControllerOptions& o) {
  if (o.model.actuator.kind != ActuatorKind::hydraulic)
    throw std::invalid_argument("tt-rig-emulator emulates a hydraulic servo controller: the model must be hydraulic");
  dynamics::validate(o.model);
  Vec3 force = Vec3::Zero();
  const dynamics::State start = dynamics::equilibrium_state(o.model, o.r_start_world, &force);
  const ActuatorLimits& lim = o.model.mechanism.actuator;
  const Vec3 length = dynamics::make_sample(o.model, start, {}).length;
  if (!length.allFinite() || length.minCoeff() < lim.length_min || length.maxCoeff() > lim.length_max)
    throw std::invalid_argument("start centroid (" + std::to_string(o.r_start_world[0]) + ", " +
                                std::to_string(o.r_start_world[1]) + ", " + std::to_string(o.r_start_world[2]) +
                                ") m needs actuator lengths outside the stroke [" + std::to_string(lim.length_min) +
                                ", " + std::to_string(lim.length_max) + "] m");
  const Vec3 hold = dynamics::holding_command(o.model, start, force);
  return dynamics::Simulator(o.model, start, dynamics::CommandSchedule::constant(hold));
}

}  // namespace

Controller::Controller(ControllerOptions options)
    : options_(std::move(options)), sim_(make_simulator(options_)), rng_(options_.seed) {
  const ActuatorLimits& lim = options_.model.mechanism.actuator;
  range_.length_min = lim.length_min;
  range_.length_max = lim.length_max;
  range_.speed_max = lim.speed_max;
  const dynamics::Sample s = sim_.sample();
  for (int i = 0; i < 3; ++i) axis_[static_cast<std::size_t>(i)].hold_length = s.length[i];
}

void Controller::latch(int i, mm::FaultCode code, const char* why) {
  Axis& a = axis_[static_cast<std::size_t>(i)];
  if (a.fault == mm::FaultCode::none)
    spdlog::warn("controller axis {}: fault {} ({})", i, mm::to_string(code), why);
  if (a.fault == mm::FaultCode::none || code == mm::FaultCode::estop) a.fault = code;
  if (a.enabled) hold_here(i);
  a.enabled = false;
}

void Controller::hold_here(int i) {
  axis_[static_cast<std::size_t>(i)].hold_length = sim_.sample().length[i];
}

void Controller::stick_valve(int axis) {
  Axis& a = axis_.at(static_cast<std::size_t>(axis));
  a.stuck = true;
  a.stuck_length = sim_.sample().length[axis];
}

void Controller::replace_model(const dynamics::Model& model) {
  const dynamics::State state = sim_.state();
  const dynamics::CommandSample command = sim_.command();
  sim_ = dynamics::Simulator(model, state, dynamics::CommandSchedule::ramp(state.t, command.length, command.rate));
}

void Controller::break_spring(int spring) { weaken_spring(spring, 1.0); }

void Controller::weaken_spring(int spring, double loss) {
  dynamics::Model m = sim_.model();
  m.spring_stiffness_scale[spring] = (1.0 - std::clamp(loss, 0.0, 1.0)) * m.spring_stiffness_scale[spring];
  replace_model(m);
}

void Controller::add_payload(double mass) {
  dynamics::Model m = sim_.model();
  m.payload_mass += mass;
  replace_model(m);
}

void Controller::start_leak(int axis, double growth, double t) {
  leak_growth_[axis] = growth;
  leak_since_[axis] = t;
}

void Controller::start_drift(int axis, double rate, double t) {
  drift_rate_[axis] = rate;
  drift_since_[axis] = t;
}

double Controller::drift(int axis, double t) const { return drift_rate_[axis] * std::max(0.0, t - drift_since_[axis]); }

// A growing leak is a model whose coefficient changes with time: brought up to date every 10 ms (a fault's
// growth is slow against that).
void Controller::grow_leaks(double t) {
  if (leak_growth_.isZero() || (leak_updated_t_ >= 0.0 && t - leak_updated_t_ < 0.01)) return;
  leak_updated_t_ = t;
  dynamics::Model m = sim_.model();
  for (int i = 0; i < 3; ++i) m.leakage_coefficient[i] = leak_growth_[i] * std::max(0.0, t - leak_since_[i]);
  replace_model(m);
}

mm::InputImage Controller::step(double t, std::span<const std::uint16_t> holding, double holding_written_t) {
  if (failed_) return last_image_;
  const mm::Result<mm::HostCommand> decoded = mm::decode_command(holding, range_);
  if (decoded.ok() && decoded.value->host_heartbeat != host_heartbeat_previous_) {
    host_heartbeat_previous_ = decoded.value->host_heartbeat;
    host_heartbeat_changed_t_ = t;
  }
  const double now = sim_.state().t;
  const dynamics::Sample before = sim_.sample();
  Vec3 length = Vec3::Zero();
  Vec3 rate = Vec3::Zero();
  for (int i = 0; i < 3; ++i) {
    Axis& a = axis_[static_cast<std::size_t>(i)];
    // The control word is read from the raw registers, so an e-stop gets through even when the rest of the
    // command is malformed.
    const std::uint16_t control =
        holding.size() >= static_cast<std::size_t>(mm::kHoldingCount)
            ? holding[static_cast<std::size_t>(mm::kCommandBase + i * mm::kCommandStride + mm::kCmdControlWord)]
            : 0;
    const bool rising_reset = (control & mm::kControlReset) != 0 && (a.control_previous & mm::kControlReset) == 0;
    const bool rising_enable = (control & mm::kControlEnable) != 0 && (a.control_previous & mm::kControlEnable) == 0;
    a.control_previous = control;
    if ((control & mm::kControlEstop) != 0) {
      latch(i, mm::FaultCode::estop, "e-stop bit");
    } else if (rising_reset && a.fault != mm::FaultCode::none) {
      spdlog::info("controller axis {}: fault {} reset", i, mm::to_string(a.fault));
      a.fault = mm::FaultCode::none;
      a.enabled = false;
      a.following_since = -1.0;
    }
    if (!decoded.ok() && a.enabled) latch(i, mm::FaultCode::command_rejected, decoded.error.c_str());
    if (decoded.ok() && a.fault == mm::FaultCode::none) {
      if (!a.enabled && rising_enable) {
        a.enabled = true;
        a.following_since = -1.0;
        host_heartbeat_changed_t_ = t;
        spdlog::info("controller axis {}: enabled", i);
      } else if (a.enabled && (control & mm::kControlEnable) == 0) {
        a.enabled = false;
        hold_here(i);
        spdlog::info("controller axis {}: disabled", i);
      }
    }
    if (a.enabled && t - host_heartbeat_changed_t_ > options_.host_watchdog)
      latch(i, mm::FaultCode::host_watchdog, "host heartbeat frozen");
    if (a.enabled) {
      const mm::AxisCommand& c = decoded.value->axis[static_cast<std::size_t>(i)];
      // Interpolation between host writes: a new target is followed along its rate until the next one, as a
      // drive's cyclic-position mode does (the host writes at its own rate, slower than this cycle).
      if (c.length_target != a.target_length || c.rate_target != a.target_rate) {
        a.target_length = c.length_target;
        a.target_rate = c.rate_target;
        a.target_t = holding_written_t >= 0.0 ? holding_written_t : now;
      }
      length[i] = std::clamp(a.target_length + a.target_rate * (now - a.target_t),
                             options_.model.mechanism.actuator.length_min, options_.model.mechanism.actuator.length_max);
      rate[i] = a.target_rate;
      ++applied_commands_;
      if (std::abs(length[i] - before.length[i]) > options_.following_error_max) {
        if (a.following_since < 0.0) a.following_since = now;
        if (now - a.following_since >= options_.following_error_time) {
          latch(i, mm::FaultCode::following_error, "following error");
          length[i] = a.hold_length;
          rate[i] = 0.0;
        }
      } else {
        a.following_since = -1.0;
      }
    } else {
      length[i] = a.hold_length;
    }
    if (a.stuck) {
      length[i] = a.stuck_length;
      rate[i] = 0.0;
    }
    length[i] -= drift(i, now);
    rate[i] -= drift_rate_[i] != 0.0 && now >= drift_since_[i] ? drift_rate_[i] : 0.0;
    const ActuatorLimits& lim = options_.model.mechanism.actuator;
    if (before.length[i] < lim.length_min - options_.stroke_margin ||
        before.length[i] > lim.length_max + options_.stroke_margin)
      latch(i, mm::FaultCode::stroke_limit, "length outside the stroke");
  }
  grow_leaks(now);
  sim_.set_command(length, rate);
  if (t > now) {
    const dynamics::AdvanceResult r = sim_.advance_to(t);
    if (!r.ok()) {
      spdlog::error("controller: the model failed at t = {} s: {}", now, r.message);
      for (int i = 0; i < 3; ++i) latch(i, mm::FaultCode::internal, "model failure");
      failed_ = true;
    }
  }
  const dynamics::Sample s = sim_.sample();
  mm::ControllerStatus status;
  status.heartbeat = ++heartbeat_;
  std::uniform_int_distribution<int> dither(-options_.length_noise_counts, options_.length_noise_counts);
  for (int i = 0; i < 3; ++i) {
    const Axis& a = axis_[static_cast<std::size_t>(i)];
    mm::AxisStatus& st = status.axis[static_cast<std::size_t>(i)];
    st.length = s.length[i] + drift(i, s.t) +
                (options_.length_noise_counts > 0 ? dither(rng_) * mm::kLengthPerCount : 0.0);
    st.velocity = s.length_rate[i] + (s.t >= drift_since_[i] ? drift_rate_[i] : 0.0);
    st.pressure_a = s.pressure_a[i];
    st.pressure_b = s.pressure_b[i];
    st.valve_command = std::clamp(sim_.state().spool[i], -1.0, 1.0);
    st.status = static_cast<std::uint16_t>((a.enabled ? mm::kStatusEnabled : 0) |
                                           (a.fault == mm::FaultCode::estop ? mm::kStatusEstop : 0) |
                                           (a.fault != mm::FaultCode::none ? mm::kStatusFault : 0));
    st.fault = a.fault;
  }
  mm::Result<mm::InputImage> image = mm::encode_status(status);
  if (!image.ok()) {
    spdlog::error("controller: cannot report its state: {}", image.error);
    for (int i = 0; i < 3; ++i) latch(i, mm::FaultCode::internal, "unreportable state");
    failed_ = true;
    return last_image_;
  }
  // A frozen transducer keeps reporting its last length and velocity.
  for (int i = 0; i < 3; ++i)
    if (frozen_[static_cast<std::size_t>(i)] && last_image_[mm::kMapVersionRegister] == mm::kMapVersion)
      for (int r = mm::kStLength; r < mm::kStLength + 4; ++r) {
        const auto k = static_cast<std::size_t>(mm::kStatusBase + i * mm::kStatusStride + r);
        (*image.value)[k] = last_image_[k];
      }
  last_image_ = *image.value;
  mm::InputImage reported = last_image_;
  for (int i = 0; i < 3; ++i)
    if (corrupt_[static_cast<std::size_t>(i)])
      mm::put_i32(reported, mm::kStatusBase + i * mm::kStatusStride + mm::kStLength, 0x7FFFFFFF);
  return reported;
}

}  // namespace tt::rig_emulator
