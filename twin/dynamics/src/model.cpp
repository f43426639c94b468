#include "tt/dynamics/model.hpp"

#include <cmath>
#include <stdexcept>

#include "tt/core/validate.hpp"

namespace tt::dynamics {

void validate(const Model& model) {
  tt::validate(model.mechanism);
  require(non_negative(model.payload_mass), "payload_mass must be finite and >= 0");
  for (int i = 0; i < 3; ++i)
    require(non_negative(model.spring_stiffness_scale[i]), "spring_stiffness_scale must be finite and >= 0");
  for (int i = 0; i < 3; ++i)
    require(non_negative(model.leakage_coefficient[i]), "leakage_coefficient must be finite and >= 0");
  require(positive(model.gravity_acceleration), "gravity_acceleration must be finite and > 0");
  tt::validate(model.actuator);
  if (model.actuator.kind == ActuatorKind::hydraulic)
    require(positive(model.actuator.hydraulic.spool_time_constant), "actuator.spool_time_constant must be > 0");
  for (const auto& push : model.pushes) {
    require(push.wrench.force.allFinite() && push.wrench.moment.allFinite(), "push: force and moment must be finite");
    require(std::isfinite(push.window_start) && std::isfinite(push.window_end) &&
                push.window_end >= push.window_start,
            "push: window must be finite with end >= start");
  }
  const auto& i = model.integrator;
  require(positive(i.relative_tolerance) && i.relative_tolerance < 1e-2, "integrator.relative_tolerance must be in (0, 1e-2)");
  require(positive(i.absolute_tolerance_position) && positive(i.absolute_tolerance_velocity) &&
              positive(i.absolute_tolerance_pressure) && positive(i.absolute_tolerance_spool),
          "integrator absolute tolerances must be > 0");
  require(non_negative(i.max_step), "integrator.max_step must be >= 0");
  require(i.max_steps_per_advance > 0, "integrator.max_steps_per_advance must be > 0");
}

void apply(const RigFile& rig, Model& model) {
  model.mechanism = rig.mechanism;
  model.spring_stiffness_scale = rig.model.spring_stiffness_scale;
  model.payload_mass = rig.model.payload_mass;
  if (rig.model.actuator) model.actuator = *rig.model.actuator;
}

RigFile rig_file_of(const Model& model) {
  RigFile rig;
  rig.mechanism = model.mechanism;
  rig.model.spring_stiffness_scale = model.spring_stiffness_scale;
  rig.model.payload_mass = model.payload_mass;
  rig.model.actuator = model.actuator;
  return rig;
}

}  // namespace tt::dynamics
