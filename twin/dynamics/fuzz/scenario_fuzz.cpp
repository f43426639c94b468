// libFuzzer target of tt::dynamics::parse_scenario (the scenario file of tt-twin --offline,
// twin/dynamics/README.md): any text gives std::invalid_argument naming the member (the documented error) or a
// Scenario that a run can start from: a model that validates, a finite initial state with a unit quaternion,
// a positive finite duration and output interval. Any other exception, a crash, a hang, an out-of-bounds read
// (ASan) or undefined behaviour (UBSan) is a finding. Built by tests/fuzz (a clang sub-build).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string_view>

#include "tt/dynamics/scenario.hpp"

namespace {

[[noreturn]] void broken(const char* what) {
  std::fprintf(stderr, "scenario_fuzz: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  tt::dynamics::Scenario s;
  try {
    s = tt::dynamics::parse_scenario(text);
  } catch (const std::invalid_argument&) {
    return 0;  // the documented refusal
  }
  try {
    tt::dynamics::validate(s.model);
  } catch (const std::invalid_argument&) {
    broken("a parsed scenario's model does not validate");
  }
  if (!(std::isfinite(s.duration) && s.duration > 0.0)) broken("duration not positive and finite");
  if (!(std::isfinite(s.output_every) && s.output_every > 0.0)) broken("output_every not positive and finite");
  const auto& x = s.initial;
  if (!x.r_world.allFinite() || !x.v_world.allFinite() || !x.omega_body.allFinite() ||
      !x.q_world_platform.coeffs().allFinite() || !x.pressure_a.allFinite() || !x.pressure_b.allFinite()) {
    broken("initial state not finite");
  }
  if (std::abs(x.q_world_platform.norm() - 1.0) > 1e-6) broken("initial quaternion not of unit norm");
  return 0;
}
