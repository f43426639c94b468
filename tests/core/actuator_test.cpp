// The actuator description of the core (tt/core/actuator.hpp): names, cylinder areas, validation.

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "tt/core/actuator.hpp"

namespace tt {
namespace {

// Throws, and the message names `field`.
template <class F> void expect_refused_naming(F&& f, const std::string& field) {
  try {
    f();
    ADD_FAILURE() << "accepted; expected a refusal naming " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(Actuator, KindNamesRoundTripAndUnknownNamesAreRefused) {
  for (const ActuatorKind kind : {ActuatorKind::rigid, ActuatorKind::servo, ActuatorKind::hydraulic})
    EXPECT_EQ(actuator_kind_from_string(to_string(kind)), kind);
  expect_refused_naming([] { (void)actuator_kind_from_string("pneumatic"); }, "pneumatic");
}

TEST(Actuator, CylinderAreasAreTheBoreAndTheAnnulus) {
  HydraulicParams h;
  h.bore_diameter = 0.02;
  h.rod_diameter = 0.01;
  EXPECT_NEAR(h.area_a(), std::numbers::pi * 0.01 * 0.01, 1e-18);
  EXPECT_NEAR(h.area_b(), std::numbers::pi * (0.01 * 0.01 - 0.005 * 0.005), 1e-18);
}

TEST(Actuator, ValveCoefficientIsLinearInTheNoLoadSpeed) {
  HydraulicParams h;
  const double k_v = h.valve_coefficient();
  h.no_load_speed *= 2.0;
  EXPECT_NEAR(h.valve_coefficient(), 2.0 * k_v, 1e-15 * k_v);
}

TEST(Actuator, DefaultsOfEveryKindValidate) {
  for (const ActuatorKind kind : {ActuatorKind::rigid, ActuatorKind::servo, ActuatorKind::hydraulic}) {
    ActuatorParams a;
    a.kind = kind;
    EXPECT_NO_THROW(validate(a)) << to_string(kind);
  }
}

TEST(Actuator, InconsistentParametersAreRefusedNamingTheField) {
  ActuatorParams servo;
  servo.servo.k_a = 0.0;
  expect_refused_naming([&] { validate(servo); }, "k_a");
  ActuatorParams rigid = servo;
  rigid.kind = ActuatorKind::rigid;  // the servo's parameters are not the rigid model's
  EXPECT_NO_THROW(validate(rigid));

  const auto hydraulic = [](auto change) {
    ActuatorParams a;
    a.kind = ActuatorKind::hydraulic;
    change(a.hydraulic);
    return a;
  };
  const ActuatorParams rod = hydraulic([](HydraulicParams& h) { h.rod_diameter = h.bore_diameter; });
  expect_refused_naming([&] { validate(rod); }, "rod_diameter");
  const ActuatorParams supply = hydraulic([](HydraulicParams& h) { h.supply_pressure = h.tank_pressure; });
  expect_refused_naming([&] { validate(supply); }, "supply_pressure");
  const ActuatorParams speed = hydraulic([](HydraulicParams& h) { h.no_load_speed = std::nan(""); });
  expect_refused_naming([&] { validate(speed); }, "no_load_speed");
  const ActuatorParams friction = hydraulic([](HydraulicParams& h) { h.coulomb_speed = 0.0; });
  expect_refused_naming([&] { validate(friction); }, "coulomb_speed");
  // An ideal valve (no spool lag) is a valid description; the twin, which integrates the spool, refuses it.
  const ActuatorParams ideal = hydraulic([](HydraulicParams& h) { h.spool_time_constant = 0.0; });
  EXPECT_NO_THROW(validate(ideal));
}

}  // namespace
}  // namespace tt
