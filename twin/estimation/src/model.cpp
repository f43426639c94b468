#include "tt/estimation/model.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "tt/core/validate.hpp"

namespace tt::estimation {

namespace {

void require(bool ok, const std::string& what) { tt::require(ok, "estimator model: " + what); }

}  // namespace

void validate(const EstimatorModel& model) {
  tt::validate(model.mechanism);
  require(non_negative(model.payload_mass), "payload_mass must be finite and >= 0");
  require(positive(model.gravity_acceleration), "gravity_acceleration must be finite and > 0");
  const ForceSensing& f = model.force_sensing;
  require(non_negative(f.viscous_friction), "force_sensing.viscous_friction must be finite and >= 0");
  require(non_negative(f.coulomb_friction), "force_sensing.coulomb_friction must be finite and >= 0");
  require(positive(f.coulomb_speed), "force_sensing.coulomb_speed must be finite and > 0");
  const SensorNoise& n = model.noise;
  require(positive(n.length), "noise.length must be finite and > 0");
  require(positive(n.length_rate), "noise.length_rate must be finite and > 0");
  require(positive(n.force), "noise.force must be finite and > 0");
  require(non_negative(n.stamp), "noise.stamp must be finite and >= 0");
  require(non_negative(n.acceleration_density), "noise.acceleration_density must be finite and >= 0");
  require(non_negative(n.angular_acceleration_density), "noise.angular_acceleration_density must be finite and >= 0");
  const FilterOptions& o = model.filter;
  require(positive(o.max_step), "filter.max_step must be finite and > 0");
  require(positive(o.gap_max), "filter.gap_max must be finite and > 0");
  require(positive(o.innovation_gate), "filter.innovation_gate must be finite and > 0");
  require(o.innovation_rejections_max >= 0, "filter.innovation_rejections_max must be >= 0");
  require(positive(o.converged_position_std), "filter.converged_position_std must be finite and > 0");
  require(positive(o.converged_nis_average), "filter.converged_nis_average must be finite and > 0");
  require(positive(o.converged_nis_time), "filter.converged_nis_time must be finite and > 0");
  require(non_negative(o.converged_hold_time), "filter.converged_hold_time must be finite and >= 0");
  require(positive(o.initial_position_std) && positive(o.initial_rotation_std) && positive(o.initial_velocity_std) &&
              positive(o.initial_angular_velocity_std),
          "filter initial standard deviations must be finite and > 0");
}

}  // namespace tt::estimation
