// libFuzzer target of tt::mechanism_from_json (the mechanism file, twin/core/include/tt/core/mechanism_file.hpp):
// any text gives std::invalid_argument (the documented error) or a Mechanism that validates and round-trips
// exactly through mechanism_to_json; any other exception, a crash, a hang, an out-of-bounds read (ASan) or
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
  return 0;
}
