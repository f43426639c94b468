// The mechanism description: node geometry, validation, and the mechanism file.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tt/core/mechanism.hpp"
#include "tt/core/mechanism_file.hpp"

namespace tt {
namespace {

using nlohmann::json;

// The message of the std::invalid_argument that `f` throws, or "" when it does not throw.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

json paper_file() {
  std::ifstream in(std::filesystem::path(TT_SOURCE_DIR) / "deploy/mechanism/paper_rig.json");
  return json::parse(in);
}

TEST(Mechanism, NodesMatchTheTrigonometricDefinition) {
  const Mechanism m = paper_mechanism();
  for (int i = 0; i < 3; ++i) {
    const double g = 2.0 * std::numbers::pi * i / 3.0;
    EXPECT_NEAR((m.base_node(i) - Vec3(m.D * std::cos(g), m.D * std::sin(g), 0)).norm(), 0.0, 1e-15);
    const double h = g + std::numbers::pi / 6.0;
    EXPECT_NEAR((m.platform_node_local(i) - Vec3(m.d * std::cos(h), m.d * std::sin(h), 0)).norm(), 0.0, 1e-15);
  }
  // Indices wrap mod 3, as the actuator i -> p_{i+1} convention needs.
  EXPECT_EQ(m.base_node(3), m.base_node(0));
  EXPECT_EQ(m.platform_node_local(-1), m.platform_node_local(2));
}

TEST(Mechanism, PaperRigAndDefaultAreValidAndEqual) {
  const Mechanism m = paper_mechanism();
  EXPECT_NO_THROW(validate(m));
  EXPECT_NO_THROW(validate(Mechanism{}));
  const Mechanism def{};
  EXPECT_TRUE(def.platform.inertia_body.isApprox(m.platform.inertia_body, 1e-15));
  EXPECT_DOUBLE_EQ(m.platform.inertia_body(0, 0), m.platform.mass * m.d * m.d / 8.0);
  EXPECT_DOUBLE_EQ(m.platform.inertia_body(2, 2), m.platform.mass * m.d * m.d / 4.0);
}

TEST(Mechanism, ValidationNamesTheBadField) {
  const auto with = [](auto edit) {
    Mechanism m = paper_mechanism();
    edit(m);
    return error_of([&] { validate(m); });
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(with([](Mechanism& m) { m.actuator.length_min = 1.3; }),
            "mechanism.actuator.length_min: must be < length_max");
  EXPECT_EQ(with([&](Mechanism& m) { m.d = nan; }), "mechanism.d: must be finite");
  EXPECT_EQ(with([](Mechanism& m) { m.k = -1.0; }), "mechanism.k: must be > 0");
  EXPECT_EQ(with([](Mechanism& m) { m.actuator.force_min = 3000.0; }),
            "mechanism.actuator.force_min: must be < force_max");
  EXPECT_EQ(with([](Mechanism& m) { m.platform.mass = 0.0; }), "mechanism.platform.mass: must be > 0");
  EXPECT_EQ(with([](Mechanism& m) { m.platform.inertia_body(0, 1) = 0.005; }),
            "mechanism.platform.inertia_body: must be symmetric");
  EXPECT_EQ(with([](Mechanism& m) { m.platform.inertia_body(2, 2) = 0.1; }),
            "mechanism.platform.inertia_body: principal moments violate the triangle inequality");
  EXPECT_EQ(with([](Mechanism& m) { m.condition_number_max = 0.5; }),
            "mechanism.condition_number_max: must be > 1");
}

TEST(MechanismFile, PaperRigFileIsThePaperMechanism) {
  const Mechanism from_file = load_mechanism(std::filesystem::path(TT_SOURCE_DIR) / "deploy/mechanism/paper_rig.json");
  const Mechanism m = paper_mechanism();
  EXPECT_EQ(from_file.d, m.d);
  EXPECT_EQ(from_file.D, m.D);
  EXPECT_EQ(from_file.k, m.k);
  EXPECT_EQ(from_file.spring_damping, m.spring_damping);
  EXPECT_EQ(from_file.cable_tension_min, m.cable_tension_min);
  EXPECT_EQ(from_file.condition_number_max, m.condition_number_max);
  EXPECT_EQ(from_file.actuator.length_min, m.actuator.length_min);
  EXPECT_EQ(from_file.actuator.length_max, m.actuator.length_max);
  EXPECT_EQ(from_file.actuator.force_min, m.actuator.force_min);
  EXPECT_EQ(from_file.actuator.force_max, m.actuator.force_max);
  EXPECT_EQ(from_file.actuator.speed_max, m.actuator.speed_max);
  EXPECT_EQ(from_file.actuator.acceleration_max, m.actuator.acceleration_max);
  EXPECT_EQ(from_file.platform.mass, m.platform.mass);
  EXPECT_TRUE(from_file.platform.inertia_body.isApprox(m.platform.inertia_body, 1e-15));
}

TEST(MechanismFile, WrittenTextReadsBackExactly) {
  Mechanism m = paper_mechanism();
  m.d = 0.1234567890123457;
  m.actuator.speed_max = 1.0 / 3.0;
  const Mechanism back = mechanism_from_json(mechanism_to_json(m));
  EXPECT_EQ(back.d, m.d);
  EXPECT_EQ(back.actuator.speed_max, m.actuator.speed_max);
  EXPECT_EQ(back.platform.inertia_body, m.platform.inertia_body);
}

TEST(MechanismFile, MissingFieldIsNamed) {
  json f = paper_file();
  f["mechanism"]["actuator"].erase("length_max");
  EXPECT_EQ(error_of([&] { (void)mechanism_from_json(f.dump()); }), "mechanism.actuator.length_max: missing");
  f = paper_file();
  f.erase("mechanism");
  EXPECT_EQ(error_of([&] { (void)mechanism_from_json(f.dump()); }), "mechanism: missing");
  f = paper_file();
  f["mechanism"]["platform"].erase("inertia_body");
  EXPECT_EQ(error_of([&] { (void)mechanism_from_json(f.dump()); }), "mechanism.platform.inertia_body: missing");
}

TEST(MechanismFile, NonFiniteFieldIsNamed) {
  // JSON has no NaN literal; an overflowing number is the way a non-finite value reaches the parser.
  std::string text = paper_file().dump();
  const std::string key = "\"spring_damping\":0.5";
  ASSERT_NE(text.find(key), std::string::npos);
  text.replace(text.find(key), key.size(), "\"spring_damping\":1e999");
  EXPECT_EQ(error_of([&] { (void)mechanism_from_json(text); }).rfind("mechanism.spring_damping: must be finite", 0), 0u)
      << error_of([&] { (void)mechanism_from_json(text); });
  text = paper_file().dump();
  const std::string row = "[0.0,0.0,0.02]";
  ASSERT_NE(text.find(row), std::string::npos);
  text.replace(text.find(row), row.size(), "[0.0,-1e400,0.02]");
  EXPECT_EQ(error_of([&] { (void)mechanism_from_json(text); }).rfind("mechanism.platform.inertia_body[2][1]: must be finite", 0), 0u)
      << error_of([&] { (void)mechanism_from_json(text); });
}

TEST(MechanismFile, InconsistentLimitsAreNamed) {
  json f = paper_file();
  f["mechanism"]["actuator"]["length_min"] = 1.5;
  EXPECT_EQ(error_of([&] { (void)mechanism_from_json(f.dump()); }),
            "mechanism.actuator.length_min: must be < length_max");
  f = paper_file();
  f["mechanism"]["actuator"]["force_max"] = 0.5;
  EXPECT_EQ(error_of([&] { (void)mechanism_from_json(f.dump()); }),
            "mechanism.actuator.force_min: must be < force_max");
}

TEST(MechanismFile, WrongTypesAndUnknownFieldsAreNamed) {
  json f = paper_file();
  f["mechanism"]["k"] = "100";
  EXPECT_EQ(error_of([&] { (void)mechanism_from_json(f.dump()); }), "mechanism.k: must be a number");
  f = paper_file();
  f["mechanism"]["actuator"]["lenght_min"] = 0.5;
  EXPECT_EQ(error_of([&] { (void)mechanism_from_json(f.dump()); }), "mechanism.actuator.lenght_min: unknown field");
  f = paper_file();
  f["mechanism"]["platform"]["inertia_body"][1] = json::array({0.0, 0.01});
  EXPECT_EQ(error_of([&] { (void)mechanism_from_json(f.dump()); }),
            "mechanism.platform.inertia_body[1]: must be an array of 3 numbers");
  EXPECT_NE(error_of([&] { (void)mechanism_from_json("{ not json"); }).find("not valid JSON"), std::string::npos);
}

TEST(MechanismFile, UnreadableFileNamesThePath) {
  const std::string message = error_of([] { (void)load_mechanism("/nonexistent/rig.json"); });
  EXPECT_NE(message.find("/nonexistent/rig.json"), std::string::npos) << message;
}

// The optional "model" section of a rig file (what tt-calibrate writes): it round-trips, a file without it
// means the nominal values, and a bad field is named.
TEST(RigFile, ModelSectionRoundTripsAndIsOptional) {
  RigFile rig;
  rig.mechanism = paper_mechanism();
  rig.mechanism.platform.mass = 2.3;
  rig.model.spring_stiffness_scale = Vec3(1.08, 1.0, 0.97);
  rig.model.payload_mass = 0.25;
  ActuatorParams a;
  a.kind = ActuatorKind::servo;
  a.servo.k_a = 8.1e4;
  a.servo.c_a = 655.5;
  a.hydraulic.position_gain = 33.0;
  rig.model.actuator = a;
  const RigFile back = rig_file_from_json(rig_file_to_json(rig, "a test rig"));
  EXPECT_EQ(back.mechanism.platform.mass, 2.3);
  EXPECT_EQ(back.model.spring_stiffness_scale, rig.model.spring_stiffness_scale);
  EXPECT_EQ(back.model.payload_mass, 0.25);
  ASSERT_TRUE(back.model.actuator.has_value());
  EXPECT_EQ(back.model.actuator->kind, ActuatorKind::servo);
  EXPECT_EQ(back.model.actuator->servo.k_a, 8.1e4);
  EXPECT_EQ(back.model.actuator->servo.c_a, 655.5);
  EXPECT_EQ(back.model.actuator->hydraulic.position_gain, 33.0);
  // The mechanism alone reads the same from the extended file; the paper's file has no model section.
  EXPECT_EQ(mechanism_from_json(rig_file_to_json(rig)).platform.mass, 2.3);
  const RigFile paper = load_rig_file(std::filesystem::path(TT_SOURCE_DIR) / "deploy/mechanism/paper_rig.json");
  EXPECT_EQ(paper.model.spring_stiffness_scale, Vec3::Ones());
  EXPECT_EQ(paper.model.payload_mass, 0.0);
  EXPECT_FALSE(paper.model.actuator.has_value());
}

TEST(RigFile, ModelSectionNamesTheBadField) {
  const std::string mechanism = mechanism_to_json(paper_mechanism());
  const auto with_model = [&](const std::string& model) {
    std::string text = mechanism;
    text.insert(text.rfind('}'), ", \"model\": " + model);
    return error_of([&] { (void)rig_file_from_json(text); });
  };
  EXPECT_EQ(with_model(R"({"spring_stiffness_scale": [1, 0, 1]})"),
            "model.spring_stiffness_scale[1]: must be finite and > 0");
  EXPECT_EQ(with_model(R"({"spring_stiffness_scale": [1, 1]})"), "model.spring_stiffness_scale: must be an array of 3 numbers");
  EXPECT_EQ(with_model(R"({"payload": 1})"), "model.payload: unknown field");
  EXPECT_EQ(with_model(R"({"actuator": {"kind": "pneumatic"}})"),
            "model.actuator.kind: must be \"rigid\", \"servo\" or \"hydraulic\"");
  EXPECT_EQ(with_model(R"({"actuator": {"kind": "servo", "servo": {"ka": 1}}})"), "model.actuator.servo.ka: unknown field");
  EXPECT_EQ(with_model(R"({"actuator": {"kind": "servo", "servo": {"k_a": -1}}})"),
            "model: actuator.k_a must be finite and > 0");
  EXPECT_EQ(with_model(R"({"actuator": {"kind": "hydraulic", "hydraulic": {"valve": 1}}})"),
            "model.actuator.hydraulic.valve: unknown field");
}

}  // namespace
}  // namespace tt
