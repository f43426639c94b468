#include "tt/convert/rig_description.hpp"

#include <cmath>
#include <stdexcept>

namespace tt::convert {
namespace {

tt::ActuatorModel to_msg(ActuatorKind kind) {
  switch (kind) {
    case ActuatorKind::rigid: return tt::ACTUATOR_MODEL_RIGID;
    case ActuatorKind::servo: return tt::ACTUATOR_MODEL_SERVO;
    case ActuatorKind::hydraulic: return tt::ACTUATOR_MODEL_HYDRAULIC;
  }
  throw std::invalid_argument("unknown actuator model");
}

ActuatorKind from_msg(tt::ActuatorModel model) {
  switch (model) {
    case tt::ACTUATOR_MODEL_RIGID: return ActuatorKind::rigid;
    case tt::ACTUATOR_MODEL_SERVO: return ActuatorKind::servo;
    case tt::ACTUATOR_MODEL_HYDRAULIC: return ActuatorKind::hydraulic;
  }
  throw std::invalid_argument("RigDescription.actuator_model: unknown value " + std::to_string(static_cast<int>(model)));
}

// The message carries the valve coefficient K_v, the model its no-load speed (K_v is linear in it);
// coulomb_speed, pressure_smoothing and the end stops are not on the wire and keep their defaults.
HydraulicParams cylinder_from(const tt::HydraulicParameters& p) {
  HydraulicParams h;
  h.bore_diameter = p.bore_diameter();
  h.rod_diameter = p.rod_diameter();
  h.dead_volume = p.dead_volume();
  h.bulk_modulus = p.bulk_modulus();
  h.supply_pressure = p.supply_pressure();
  h.tank_pressure = p.tank_pressure();
  h.spool_time_constant = p.spool_time_constant();
  h.position_gain = p.position_gain();
  h.feedforward_gain = p.feedforward_gain();
  h.viscous_friction = p.viscous_friction();
  h.coulomb_friction = p.coulomb_friction();
  HydraulicParams unit = h;
  unit.no_load_speed = 1.0;
  const double k_v_per_speed = unit.valve_coefficient();
  if (!(std::isfinite(p.valve_gain()) && p.valve_gain() > 0.0 && std::isfinite(k_v_per_speed) && k_v_per_speed > 0.0))
    throw std::invalid_argument("RigDescription.hydraulic.valve_gain must be positive (and the cylinder valid)");
  h.no_load_speed = p.valve_gain() / k_v_per_speed;
  return h;
}

}  // namespace

tt::RigDescription describe_rig(const Mechanism& m, const ActuatorParams& actuator, const RigLoad& load,
                                Backend backend, const std::string& version, double command_timeout) {
  tt::RigDescription d;
  d.version(version);
  d.backend(backend == Backend::twin ? tt::BACKEND_TWIN : tt::BACKEND_HARDWARE);
  d.platform_node_radius(m.d);
  d.base_node_radius(m.D);
  d.spring_stiffness(m.k);
  d.spring_damping(m.spring_damping);
  d.cable_tension_min(m.cable_tension_min);
  tt::RigActuatorLimits limits;
  limits.length_min(m.actuator.length_min);
  limits.length_max(m.actuator.length_max);
  limits.force_min(m.actuator.force_min);
  limits.force_max(m.actuator.force_max);
  limits.speed_max(m.actuator.speed_max);
  limits.acceleration_max(m.actuator.acceleration_max);
  d.actuator_limits(limits);
  d.platform_mass(m.platform.mass);
  std::array<double, 9> inertia{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) inertia[static_cast<std::size_t>(3 * r + c)] = m.platform.inertia_body(r, c);
  d.platform_inertia_body(inertia);
  d.payload_mass(load.payload_mass);
  d.gravity_base({0.0, 0.0, load.gravity ? -load.gravity_acceleration : 0.0});
  d.actuator_model(to_msg(actuator.kind));
  tt::ServoParameters servo;
  servo.stiffness(actuator.servo.k_a);
  servo.damping(actuator.servo.c_a);
  d.servo(servo);
  const HydraulicParams& h = actuator.hydraulic;
  tt::HydraulicParameters hydraulic;
  hydraulic.bore_diameter(h.bore_diameter);
  hydraulic.rod_diameter(h.rod_diameter);
  hydraulic.dead_volume(h.dead_volume);
  hydraulic.bulk_modulus(h.bulk_modulus);
  hydraulic.supply_pressure(h.supply_pressure);
  hydraulic.tank_pressure(h.tank_pressure);
  hydraulic.valve_gain(h.valve_coefficient());
  hydraulic.spool_time_constant(h.spool_time_constant);
  hydraulic.position_gain(h.position_gain);
  hydraulic.feedforward_gain(h.feedforward_gain);
  hydraulic.viscous_friction(h.viscous_friction);
  hydraulic.coulomb_friction(h.coulomb_friction);
  d.hydraulic(hydraulic);
  d.command_timeout(command_timeout);
  return d;
}

Mechanism mechanism_from(const tt::RigDescription& d) {
  Mechanism m;
  m.d = d.platform_node_radius();
  m.D = d.base_node_radius();
  m.k = d.spring_stiffness();
  m.spring_damping = d.spring_damping();
  m.cable_tension_min = d.cable_tension_min();
  const tt::RigActuatorLimits& limits = d.actuator_limits();
  m.actuator.length_min = limits.length_min();
  m.actuator.length_max = limits.length_max();
  m.actuator.force_min = limits.force_min();
  m.actuator.force_max = limits.force_max();
  m.actuator.speed_max = limits.speed_max();
  m.actuator.acceleration_max = limits.acceleration_max();
  m.platform.mass = d.platform_mass();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m.platform.inertia_body(r, c) = d.platform_inertia_body()[static_cast<std::size_t>(3 * r + c)];
  validate(m);
  return m;
}

ActuatorParams actuator_from(const tt::RigDescription& d) {
  ActuatorParams a;
  a.kind = from_msg(d.actuator_model());
  a.servo.k_a = d.servo().stiffness();
  a.servo.c_a = d.servo().damping();
  if (a.kind == ActuatorKind::hydraulic) a.hydraulic = cylinder_from(d.hydraulic());
  validate(a);
  return a;
}

RigLoad load_from(const tt::RigDescription& d) {
  RigLoad load;
  load.payload_mass = d.payload_mass();
  load.gravity = d.gravity_base()[2] != 0.0;
  load.gravity_acceleration = load.gravity ? -d.gravity_base()[2] : 9.81;
  return load;
}

}  // namespace tt::convert
