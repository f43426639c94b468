#include "tt/convert/feedforward_model.hpp"

#include "tt/convert/rig_description.hpp"

namespace tt::convert {

feedforward::FeedForwardModel feedforward_model_from(const tt::RigDescription& d, double payload_mass) {
  feedforward::FeedForwardModel model;
  model.mechanism = mechanism_from(d);
  const RigLoad load = load_from(d);
  model.gravity = load.gravity;
  model.gravity_acceleration = load.gravity_acceleration;
  model.payload_mass = load.payload_mass + payload_mass;
  model.actuator = actuator_from(d);
  feedforward::validate(model);
  return model;
}

}  // namespace tt::convert
