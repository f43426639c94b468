#include "tt/convert/dynamics_model.hpp"
#include "tt/convert/vector.hpp"

namespace tt::convert {

tt::RigDescription describe_rig(const dynamics::Model& model, Backend backend, const std::string& version,
                                double command_timeout) {
  const RigLoad load{.payload_mass = model.payload_mass,
                     .gravity = model.gravity,
                     .gravity_acceleration = model.gravity_acceleration};
  return describe_rig(model.mechanism, model.actuator, load, backend, version, command_timeout);
}

dynamics::Model dynamics_model_from(const tt::RigDescription& d) {
  dynamics::Model model;
  model.mechanism = mechanism_from(d);
  const RigLoad load = load_from(d);
  model.payload_mass = load.payload_mass;
  model.gravity = load.gravity;
  model.gravity_acceleration = load.gravity_acceleration;
  model.actuator = actuator_from(d);
  dynamics::validate(model);
  return model;
}

tt::TwinTruth twin_truth_from(const dynamics::Model& model, const dynamics::Sample& s, std::int64_t stamp_ns) {
  tt::TwinTruth tr;
  tr.header().stamp_ns(stamp_ns);
  tr.position_base(convert::to_array(s.r_world));
  tr.orientation_wxyz(convert::to_wxyz(s.q_world_platform));
  tr.velocity_base(convert::to_array(s.v_world));
  tr.angular_velocity_body(convert::to_array(s.omega_body));
  tr.spring_length(convert::to_array(s.spring_length));
  tr.actuator_length(convert::to_array(s.length));
  tr.actuator_length_rate(convert::to_array(s.length_rate));
  tr.actuator_force(convert::to_array(s.force));
  tr.cable_tension(convert::to_array(s.tension));
  const Mat3& inertia = model.mechanism.platform.inertia_body;
  const double kinetic =
      0.5 * model.total_mass() * s.v_world.squaredNorm() + 0.5 * s.omega_body.dot(inertia * s.omega_body);
  tr.energy_kinetic(kinetic);
  tr.energy_total(s.energy);
  tr.energy_potential(s.energy - kinetic);
  return tr;
}

}  // namespace tt::convert
