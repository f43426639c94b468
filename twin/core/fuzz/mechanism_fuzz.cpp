// libFuzzer target of tt::mechanism_from_json and tt::rig_file_from_json (the rig file with its optional "model"
// section, twin/core/include/tt/core/mechanism_file.hpp): any text gives std::invalid_argument (the documented
// error) or a Mechanism that validates and round-trips exactly through mechanism_to_json, and a rig file whose
// mechanism is the same and whose model round-trips through rig_file_to_json; any other exception, a crash, a hang, an out-of-bounds read (ASan) or
// undefined behaviour (UBSan) is a finding. Built by tests/fuzz (a clang sub-build).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string_view>

#include "tt/core/mechanism_file.hpp"

namespace {

[[noreturn]] void broken(const char* what) {
  std::fprintf(stderr, "mechanism_fuzz: %s\n", what);
  std::abort();
}

bool same(const tt::Mechanism& a, const tt::Mechanism& b) {
  const auto& x = a.actuator;
  const auto& y = b.actuator;
  return a.d == b.d && a.D == b.D && a.k == b.k && a.spring_damping == b.spring_damping &&
         a.cable_tension_min == b.cable_tension_min && a.condition_number_max == b.condition_number_max &&
         x.length_min == y.length_min && x.length_max == y.length_max && x.force_min == y.force_min &&
         x.force_max == y.force_max && x.speed_max == y.speed_max && x.acceleration_max == y.acceleration_max &&
         a.platform.mass == b.platform.mass && a.platform.inertia_body == b.platform.inertia_body;
}

bool same(const tt::RigModel& a, const tt::RigModel& b) {
  if (a.spring_stiffness_scale != b.spring_stiffness_scale || a.payload_mass != b.payload_mass) return false;
  if (a.actuator.has_value() != b.actuator.has_value()) return false;
  if (!a.actuator) return true;
  const tt::ActuatorParams& x = *a.actuator;
  const tt::ActuatorParams& y = *b.actuator;
  const tt::HydraulicParams& h = x.hydraulic;
  const tt::HydraulicParams& g = y.hydraulic;
  return x.kind == y.kind && x.rigid.baumgarte_beta == y.rigid.baumgarte_beta && x.servo.k_a == y.servo.k_a &&
         x.servo.c_a == y.servo.c_a && h.bore_diameter == g.bore_diameter && h.rod_diameter == g.rod_diameter &&
         h.dead_volume == g.dead_volume && h.bulk_modulus == g.bulk_modulus &&
         h.supply_pressure == g.supply_pressure && h.tank_pressure == g.tank_pressure &&
         h.no_load_speed == g.no_load_speed && h.spool_time_constant == g.spool_time_constant &&
         h.position_gain == g.position_gain && h.feedforward_gain == g.feedforward_gain &&
         h.viscous_friction == g.viscous_friction && h.coulomb_friction == g.coulomb_friction &&
         h.coulomb_speed == g.coulomb_speed && h.pressure_smoothing == g.pressure_smoothing &&
         h.stop_stiffness == g.stop_stiffness && h.stop_damping == g.stop_damping;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  tt::Mechanism m;
  try {
    m = tt::mechanism_from_json(text);
  } catch (const std::invalid_argument&) {
    return 0;  // the documented refusal
  }
  try {
    tt::validate(m);
  } catch (const std::invalid_argument&) {
    broken("a loaded mechanism does not validate");
  }
  if (!same(tt::mechanism_from_json(tt::mechanism_to_json(m)), m)) broken("mechanism_to_json does not round-trip");
  // The same text as a whole rig file: the mechanism read the same, the model section either refused or
  // round-tripping.
  tt::RigFile rig;
  try {
    rig = tt::rig_file_from_json(text);
  } catch (const std::invalid_argument&) {
    return 0;  // a bad "model" section
  }
  if (!same(rig.mechanism, m)) broken("rig_file_from_json reads another mechanism than mechanism_from_json");
  const tt::RigFile back = tt::rig_file_from_json(tt::rig_file_to_json(rig));
  if (!same(back.mechanism, m) || !same(back.model, rig.model)) broken("rig_file_to_json does not round-trip");
  return 0;
}
