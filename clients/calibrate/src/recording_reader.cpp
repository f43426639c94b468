#include "tt/calibrate/recording_reader.hpp"

#include <algorithm>
#include <stdexcept>

#include "tt/mcap/mcap.hpp"
#include "tt/msgs/ActuatorCommandPubSubTypes.h"
#include "tt/msgs/RigDescriptionPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/topics.hpp"

namespace tt::calibrate {
namespace {

Vec3 vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

}  // namespace

LoadedRecording read_recording(const std::filesystem::path& path) {
  mcap::Reader reader = [&] {
    try {
      return mcap::Reader::open(path);
    } catch (const mcap::McapError& e) {
      throw std::runtime_error(path.string() + ": " + e.what());
    }
  }();
  LoadedRecording out;
  out.problems = reader.problems();
  std::optional<std::uint16_t> state_channel, command_channel, description_channel;
  for (const auto& [id, ch] : reader.channels()) {
    if (ch.message_encoding != "cdr") continue;
    if (ch.topic == topics::kRigState) state_channel = id;
    if (ch.topic == topics::kActuatorCommand) command_channel = id;
    if (ch.topic == topics::kRigDescription) description_channel = id;
  }
  if (!state_channel || !command_channel)
    throw std::runtime_error(path.string() + ": no " + std::string(!state_channel ? topics::kRigState : topics::kActuatorCommand) +
                             " channel: not a recording of a rig being driven (tt-record records both)");
  std::size_t undecodable = 0;
  for (const mcap::Message& m : reader.messages()) {
    if (m.channel_id == *state_channel) {
      RigState s;
      if (!decode<RigStatePubSubType>(m.data, s)) {
        ++undecodable;
        continue;
      }
      ++out.states;
      // Only what the rig measured while it applied commands: a disabled or faulted rig holds, and a clamped
      // command is not the one recorded.
      if (s.mode() != RIG_MODE_ENABLED || s.clamped()) continue;
      ++out.states_enabled;
      calibration::Measurement x;
      x.t = static_cast<double>(s.header().stamp_ns()) * 1e-9;
      x.length = vec(s.length_measured());
      x.length_rate = vec(s.length_rate_measured());
      x.force = vec(s.force_measured());
      x.pose_valid = s.pose_valid() && s.pose_estimate_kind() != POSE_ESTIMATE_NONE;
      x.r_world = vec(s.position_estimate_base());
      const auto& q = s.orientation_estimate_wxyz();
      x.q_world_platform = dynamics::Quat(q[0], q[1], q[2], q[3]);
      x.v_world = vec(s.velocity_estimate_base());
      x.omega_body = vec(s.angular_velocity_estimate_body());
      out.recording.measurements.push_back(x);
    } else if (m.channel_id == *command_channel) {
      ActuatorCommand c;
      if (!decode<ActuatorCommandPubSubType>(m.data, c)) {
        ++undecodable;
        continue;
      }
      ++out.commands;
      out.recording.commands.push_back({.t = static_cast<double>(c.header().stamp_ns()) * 1e-9,
                                        .length = vec(c.length_commanded()),
                                        .rate = vec(c.length_rate_commanded())});
    } else if (description_channel && m.channel_id == *description_channel) {
      RigDescription d;
      if (!decode<RigDescriptionPubSubType>(m.data, d)) {
        ++undecodable;
        continue;
      }
      out.rig.described = true;
      out.rig.actuator_kind = d.actuator_model() == ACTUATOR_MODEL_RIGID       ? ActuatorKind::rigid
                              : d.actuator_model() == ACTUATOR_MODEL_HYDRAULIC ? ActuatorKind::hydraulic
                                                                               : ActuatorKind::servo;
      const Vec3 g = vec(d.gravity_base());
      out.rig.gravity = g.norm() > 0;
      if (out.rig.gravity) out.rig.gravity_acceleration = g.norm();
      out.rig.backend = d.backend() == BACKEND_HARDWARE ? "hardware" : "twin";
    }
  }
  if (undecodable > 0) out.problems.push_back(std::to_string(undecodable) + " samples did not decode and were skipped");
  const auto by_time = [](const auto& a, const auto& b) { return a.t < b.t; };
  std::stable_sort(out.recording.measurements.begin(), out.recording.measurements.end(), by_time);
  std::stable_sort(out.recording.commands.begin(), out.recording.commands.end(), by_time);
  return out;
}

}  // namespace tt::calibrate
