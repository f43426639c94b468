#include <gtest/gtest.h>

#include <cmath>

#include "tt/convert/dynamics_model.hpp"
#include "tt/convert/feedforward_model.hpp"
#include "tt/msgs/RigDescriptionPubSubTypes.h"

namespace tt::convert {
namespace {

dynamics::Model unusual_model() {
  dynamics::Model model;
  model.mechanism.d = 0.25;
  model.mechanism.D = 0.55;
  model.mechanism.k = 140.0;
  model.mechanism.spring_damping = 0.8;
  model.mechanism.actuator.length_min = 0.45;
  model.mechanism.actuator.length_max = 1.3;
  model.mechanism.actuator.speed_max = 2.2;
  model.mechanism.platform.mass = 3.0;
  model.mechanism.platform.inertia_body = Eigen::Vector3d(0.02, 0.021, 0.04).asDiagonal();
  model.payload_mass = 0.7;
  model.gravity = true;
  model.actuator.kind = ActuatorKind::hydraulic;
  model.actuator.servo.k_a = 2e5;
  model.actuator.servo.c_a = 900;
  model.actuator.hydraulic.no_load_speed = 2.4;
  model.actuator.hydraulic.position_gain = 55.0;
  return model;
}

// The description travels as CDR: convert, serialise, deserialise, convert back.
tt::RigDescription through_the_wire(const tt::RigDescription& description) {
  tt::RigDescriptionPubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(const_cast<tt::RigDescription*>(&description))());
  EXPECT_TRUE(type.serialize(const_cast<tt::RigDescription*>(&description), &payload));
  tt::RigDescription received;
  EXPECT_TRUE(type.deserialize(&payload, &received));
  return received;
}

TEST(RigDescription, ModelSurvivesDescriptionAndWire) {
  const dynamics::Model model = unusual_model();
  const dynamics::Model back =
      dynamics_model_from(through_the_wire(describe_rig(model, Backend::twin, "9.9.9", 0.25)));
  EXPECT_EQ(back.mechanism.d, model.mechanism.d);
  EXPECT_EQ(back.mechanism.D, model.mechanism.D);
  EXPECT_EQ(back.mechanism.k, model.mechanism.k);
  EXPECT_EQ(back.mechanism.spring_damping, model.mechanism.spring_damping);
  EXPECT_EQ(back.mechanism.actuator.length_max, model.mechanism.actuator.length_max);
  EXPECT_EQ(back.mechanism.actuator.speed_max, model.mechanism.actuator.speed_max);
  EXPECT_EQ(back.mechanism.platform.mass, model.mechanism.platform.mass);
  EXPECT_TRUE(back.mechanism.platform.inertia_body.isApprox(model.mechanism.platform.inertia_body, 0.0));
  EXPECT_EQ(back.payload_mass, model.payload_mass);
  EXPECT_EQ(back.gravity, model.gravity);
  EXPECT_DOUBLE_EQ(back.gravity_acceleration, model.gravity_acceleration);
  EXPECT_EQ(back.actuator.kind, model.actuator.kind);
  EXPECT_EQ(back.actuator.servo.k_a, model.actuator.servo.k_a);
  EXPECT_EQ(back.actuator.hydraulic.position_gain, model.actuator.hydraulic.position_gain);
  // The wire carries the valve coefficient; the no-load speed it implies is recovered.
  EXPECT_NEAR(back.actuator.hydraulic.no_load_speed, model.actuator.hydraulic.no_load_speed, 1e-12);
}

TEST(RigDescription, FeedForwardCompensatesTheServoItIsTold) {
  dynamics::Model model = unusual_model();
  model.actuator.kind = ActuatorKind::servo;
  const auto ff = feedforward_model_from(describe_rig(model, Backend::hardware, "1", 0.2), 0.3);
  EXPECT_EQ(ff.actuator.kind, ActuatorKind::servo);
  EXPECT_EQ(ff.actuator.servo.k_a, 2e5);
  EXPECT_EQ(ff.actuator.servo.c_a, 900);
  EXPECT_TRUE(ff.gravity);
  EXPECT_DOUBLE_EQ(ff.payload_mass, 0.7 + 0.3);
}

TEST(RigDescription, FeedForwardInvertsTheHydraulicsItIsTold) {
  const dynamics::Model model = unusual_model();  // hydraulic, 2.4 m/s valve, K_p 55
  const auto ff = feedforward_model_from(through_the_wire(describe_rig(model, Backend::twin, "1", 0.2)), 0.0);
  ASSERT_EQ(ff.actuator.kind, ActuatorKind::hydraulic);
  const HydraulicParams& h = model.actuator.hydraulic;
  EXPECT_EQ(ff.actuator.hydraulic.bore_diameter, h.bore_diameter);
  EXPECT_EQ(ff.actuator.hydraulic.rod_diameter, h.rod_diameter);
  EXPECT_EQ(ff.actuator.hydraulic.dead_volume, h.dead_volume);
  EXPECT_EQ(ff.actuator.hydraulic.bulk_modulus, h.bulk_modulus);
  EXPECT_EQ(ff.actuator.hydraulic.supply_pressure, h.supply_pressure);
  EXPECT_EQ(ff.actuator.hydraulic.tank_pressure, h.tank_pressure);
  EXPECT_EQ(ff.actuator.hydraulic.spool_time_constant, h.spool_time_constant);
  EXPECT_EQ(ff.actuator.hydraulic.position_gain, 55.0);
  EXPECT_EQ(ff.actuator.hydraulic.feedforward_gain, h.feedforward_gain);
  EXPECT_EQ(ff.actuator.hydraulic.viscous_friction, h.viscous_friction);
  EXPECT_EQ(ff.actuator.hydraulic.coulomb_friction, h.coulomb_friction);
  EXPECT_EQ(ff.actuator.hydraulic.coulomb_speed, h.coulomb_speed);
  EXPECT_EQ(ff.actuator.hydraulic.pressure_smoothing, h.pressure_smoothing);
  EXPECT_NEAR(ff.actuator.hydraulic.no_load_speed, 2.4, 1e-12);
  // The valve coefficient the description carries gives back the twin's.
  EXPECT_NEAR(ff.actuator.hydraulic.valve_coefficient(), h.valve_coefficient(), 1e-15 * h.valve_coefficient());
  EXPECT_EQ(ff.mechanism.actuator.length_max, model.mechanism.actuator.length_max);
}

TEST(RigDescription, HydraulicDescriptionWithoutAValveGainIsRefused) {
  tt::RigDescription d = describe_rig(unusual_model(), Backend::twin, "1", 0.2);
  tt::HydraulicParameters h = d.hydraulic();
  h.valve_gain(0.0);
  d.hydraulic(h);
  try {
    (void)feedforward_model_from(d, 0.0);
    FAIL() << "a zero valve gain was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("valve_gain"), std::string::npos) << e.what();
  }
}

TEST(RigDescription, InconsistentDescriptionIsRefusedNamingTheField) {
  tt::RigDescription d = describe_rig(unusual_model(), Backend::twin, "1", 0.2);
  d.platform_mass(std::nan(""));
  try {
    (void)mechanism_from(d);
    FAIL() << "a NaN mass was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mass"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tt::convert
