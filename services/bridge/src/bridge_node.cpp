#include "bridge_node.hpp"

#include <chrono>

#include "tt/convert/rig_description.hpp"
#include "tt/msgs/topics.hpp"

namespace tt::bridge {

namespace {

const char* mode_name(tt::RigMode m) {
  switch (m) {
    case tt::RIG_MODE_DISABLED: return "DISABLED";
    case tt::RIG_MODE_ENABLED: return "ENABLED";
    case tt::RIG_MODE_FAULT: return "FAULT";
    case tt::RIG_MODE_ESTOP: return "ESTOP";
  }
  return "?";
}

const char* request_name(tt::RigRequest r) {
  switch (r) {
    case tt::RIG_REQUEST_ENABLE: return "enable";
    case tt::RIG_REQUEST_DISABLE: return "disable";
    case tt::RIG_REQUEST_ESTOP: return "estop";
    case tt::RIG_REQUEST_RESET: return "reset";
  }
  return "?";
}

tt::RigDescription describe(const BridgeConfig& c) {
  ActuatorParams actuator;
  actuator.kind = ActuatorKind::hydraulic;
  actuator.hydraulic = c.hydraulic;
  const convert::RigLoad load{.payload_mass = c.payload_mass,
                              .gravity = c.gravity,
                              .gravity_acceleration = c.gravity_acceleration};
  return convert::describe_rig(c.mechanism, actuator, load, convert::Backend::hardware, "0.1.0", c.command_timeout);
}

}  // namespace

BridgeNode::BridgeNode(dds::Node& node, BridgeOptions options)
    : node_(node),
      options_(std::move(options)),
      core_(options_.core),
      client_(options_.host, options_.port, options_.response_timeout),
      commands_(node.participant(), std::string(topics::kActuatorCommand)),
      control_(node.participant(), std::string(topics::kRigControl)),
      states_(node.participant(), std::string(topics::kRigState)),
      description_(node.participant(), std::string(topics::kRigDescription)) {
  tt::RigDescription d = describe(options_.core);
  d.header().stamp_ns(node_.clock().now_ns());
  description_.write(d);
  client_.set_misses_allowed(options_.misses_allowed);
  node_.loop().on_data(commands_, [this] { on_commands(); });
  node_.loop().on_data(control_, [this] { on_control(); });
  node_.loop().every(std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / options_.rate_hz)), [this] { on_cycle(); });
  node_.log().info("bridge to the servo controller at {}: {:.0f} Hz, command timeout {} s, payload {} kg{}",
                   client_.endpoint(), options_.rate_hz, options_.core.command_timeout, options_.core.payload_mass,
                   options_.core.gravity ? ", gravity" : "");
}

void BridgeNode::on_commands() {
  commands_.take_all([this](const tt::ActuatorCommand& c, const auto&) {
    // In wall time a command's stamp is on this host's clock (or one synchronised with it): how late it came.
    const std::int64_t late =
        node_.clock().base() == dds::TimeBase::wall ? node_.clock().now_ns() - c.header().stamp_ns() : 0;
    (void)core_.on_command(c, dds::steady_now_ns(), late);
  });
}

void BridgeNode::on_control() {
  control_.take_all([this](const tt::RigControl& c, const auto&) {
    const std::string refused = core_.on_request(c.request(), dds::steady_now_ns());
    if (refused.empty())
      node_.log().info("rig request {} ({}): applied", request_name(c.request()), c.reason());
    else
      node_.log().warn("rig request {} ({}): {}", request_name(c.request()), c.reason(), refused);
  });
}

void BridgeNode::on_cycle() {
  const std::int64_t now = dds::steady_now_ns();
  // Every transport failure (connect, read or write) pushes the next attempt out by the backoff, which only a
  // status that was read and decoded resets: a controller that accepts and drops connections is not hammered.
  auto back_off = [&](const std::string& error) {
    backoff_ = backoff_ == 0.0 ? options_.backoff_min : std::min(2.0 * backoff_, options_.backoff_max);
    next_connect_ns_ = now + static_cast<std::int64_t>(backoff_ * 1e9);
    if (error != last_connect_error_)
      node_.log().warn("{} (retrying in {} s, backoff up to {} s)", error, backoff_, options_.backoff_max);
    last_connect_error_ = error;
  };
  if (!client_.connected() && now >= next_connect_ns_) {
    std::string error;
    if (client_.connect(error))
      node_.log().info("connected to the servo controller at {}", client_.endpoint());
    else
      back_off(error);
  }
  const bool was_connected = client_.connected();
  bool missed = false;
  // The state is stamped at the middle of the read's round trip, the best estimate of when the controller
  // sampled it: a consumer's `now - stamp` is the age of the measurement, late replies included.
  const std::int64_t stamp_before = node_.clock().now_ns();
  const std::int64_t read_start = dds::steady_now_ns();
  const modbus_map::Result<modbus_map::ControllerStatus> status = client_.read_status(core_.range(), &missed);
  const std::int64_t read_end = dds::steady_now_ns();
  const std::int64_t stamp = stamp_before + (node_.clock().now_ns() - stamp_before) / 2;
  if (missed) {
    // Tolerated once or twice in a row: no state, no write this cycle (the controller holds its last target;
    // its own host watchdog is 0.1 s).
    ++missed_cycles_;
    return;
  }
  if (status.ok()) {
    backoff_ = 0.0;
    last_connect_error_.clear();
  } else if (was_connected && !client_.connected()) {
    back_off(status.error);
  }
  CycleOutput out = core_.cycle(read_end, stamp, status, was_connected ? 1e-9 * static_cast<double>(read_end - read_start) : 0.0);
  if (out.write && client_.connected()) {
    std::string error;
    if (!client_.write_command(*out.write, error)) {
      core_.on_write_failed(error);
      back_off(error);
    }
  }
  if (out.state) {
    // The supervised quantities' worst values, every 5 s while ENABLED and when it ends: what an operator
    // tunes the fault thresholds against on a real rig.
    const bool enabled = out.state->mode() == tt::RIG_MODE_ENABLED;
    if ((enabled && read_end - statistics_since_ns_ > 5'000'000'000) ||
        (!enabled && last_mode_ == tt::RIG_MODE_ENABLED)) {
      const BridgeCore::Statistics st = core_.take_statistics();
      node_.log().info("over {} cycles: following error max {:.2f} mm, force vs feed-forward max {:.1f} N, force vs "
                       "statics at rest max {:.1f} N, Modbus read round trip max {:.2f} ms; commands: stamps up to "
                       "{:.1f} ms apart, up to {:.1f} ms late",
                       st.cycles, st.following_error_max * 1e3, st.force_mismatch_moving_max,
                       st.force_mismatch_rest_max, st.round_trip_max * 1e3, st.command_gap_max * 1e3,
                       st.command_late_max * 1e3);
      statistics_since_ns_ = read_end;
    } else if (!enabled) {
      (void)core_.take_statistics();
      statistics_since_ns_ = read_end;
    }
    if (!published_once_ || out.state->mode() != last_mode_) {
      node_.log().info("rig {}{}{} ({} commands written so far)", mode_name(out.state->mode()),
                       out.state->fault_text().empty() ? "" : ": ", out.state->fault_text(), core_.commands_written());
      node_.set_mode(out.state->mode() == tt::RIG_MODE_FAULT ? tt::PROCESS_MODE_DEGRADED : tt::PROCESS_MODE_RUNNING);
      if (out.state->mode() == tt::RIG_MODE_FAULT) node_.report_error(out.state->fault_text());
      last_mode_ = out.state->mode();
      published_once_ = true;
    }
    states_.write(*out.state);
  }
}

}  // namespace tt::bridge
