#include "tt/core/actuator.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "tt/core/validate.hpp"

namespace tt {

std::string to_string(ActuatorKind kind) {
  switch (kind) {
    case ActuatorKind::rigid: return "rigid";
    case ActuatorKind::servo: return "servo";
    case ActuatorKind::hydraulic: return "hydraulic";
  }
  return "unknown";
}

ActuatorKind actuator_kind_from_string(const std::string& name) {
  if (name == "rigid") return ActuatorKind::rigid;
  if (name == "servo") return ActuatorKind::servo;
  if (name == "hydraulic") return ActuatorKind::hydraulic;
  throw std::invalid_argument("actuator.model: '" + name + "' is not one of rigid, servo, hydraulic");
}

double HydraulicParams::area_a() const { return std::numbers::pi / 4.0 * bore_diameter * bore_diameter; }

double HydraulicParams::area_b() const {
  return std::numbers::pi / 4.0 * (bore_diameter * bore_diameter - rod_diameter * rod_diameter);
}

double HydraulicParams::valve_coefficient() const {
  // Unloaded extension at speed v with the valve fully open: Q_A = A_A v = K_v sqrt(p_S - p_A),
  // Q_B = A_B v = K_v sqrt(p_B - p_T) and p_A A_A = p_B A_B, hence
  // p_S - p_T = (v / K_v)^2 (A_A^2 + A_B^3 / A_A).
  const double a_a = area_a();
  const double a_b = area_b();
  return no_load_speed * std::sqrt((a_a * a_a + a_b * a_b * a_b / a_a) / (supply_pressure - tank_pressure));
}

void validate(const ActuatorParams& a) {
  require(non_negative(a.rigid.baumgarte_beta), "actuator.baumgarte_beta must be finite and >= 0");
  if (a.kind == ActuatorKind::servo) {
    require(positive(a.servo.k_a), "actuator.k_a must be finite and > 0");
    require(non_negative(a.servo.c_a), "actuator.c_a must be finite and >= 0");
  }
  if (a.kind == ActuatorKind::hydraulic) {
    const HydraulicParams& h = a.hydraulic;
    require(positive(h.bore_diameter), "actuator.bore_diameter must be > 0");
    require(non_negative(h.rod_diameter) && h.rod_diameter < h.bore_diameter,
            "actuator.rod_diameter must be >= 0 and smaller than the bore");
    require(positive(h.dead_volume), "actuator.dead_volume must be > 0");
    require(positive(h.bulk_modulus), "actuator.bulk_modulus must be > 0");
    require(non_negative(h.tank_pressure), "actuator.tank_pressure must be >= 0");
    require(std::isfinite(h.supply_pressure) && h.supply_pressure > h.tank_pressure,
            "actuator.supply_pressure must exceed tank_pressure");
    require(positive(h.no_load_speed), "actuator.no_load_speed must be > 0");
    require(non_negative(h.spool_time_constant), "actuator.spool_time_constant must be >= 0");
    require(non_negative(h.position_gain), "actuator.position_gain must be >= 0");
    require(std::isfinite(h.feedforward_gain), "actuator.feedforward_gain must be finite");
    require(non_negative(h.viscous_friction), "actuator.viscous_friction must be >= 0");
    require(non_negative(h.coulomb_friction), "actuator.coulomb_friction must be >= 0");
    require(positive(h.coulomb_speed), "actuator.coulomb_speed must be > 0");
    require(positive(h.pressure_smoothing), "actuator.pressure_smoothing must be > 0");
    require(non_negative(h.stop_stiffness), "actuator.stop_stiffness must be >= 0");
    require(non_negative(h.stop_damping), "actuator.stop_damping must be >= 0");
  }
}

}  // namespace tt
