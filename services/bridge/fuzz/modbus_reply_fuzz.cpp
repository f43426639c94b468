// libFuzzer target of the register-map decoding of what arrives over Modbus (services/bridge/modbus_map,
// REGISTER_MAP.md): the input is a reply's register block as on the wire (16-bit big-endian registers, any
// count: short, long and garbled replies), decoded as the controller's status (decode_status, the bridge's
// side) and as the host's command (decode_command, the emulator's side). Either a rejection (failure
// `rejected`, an error text) or values within the map's documented ranges that encode back to an image
// decoding to the same values. Never a crash, an out-of-bounds read (ASan) or undefined behaviour (UBSan).
// Built by tests/fuzz (a clang sub-build).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "tt/modbus_map/register_map.hpp"

namespace mm = tt::modbus_map;

namespace {

[[noreturn]] void broken(const char* what) {
  std::fprintf(stderr, "modbus_reply_fuzz: %s\n", what);
  std::abort();
}

template <class T>
void check_rejection(const mm::Result<T>& r) {
  if (r.ok()) return;
  if (r.failure != mm::Failure::rejected) broken("a decode failure that is not `rejected`");
  if (r.error.empty()) broken("a rejection without an error text");
}

bool same(const mm::AxisStatus& a, const mm::AxisStatus& b) {
  return a.length == b.length && a.velocity == b.velocity && a.pressure_a == b.pressure_a &&
         a.pressure_b == b.pressure_b && a.valve_command == b.valve_command && a.status == b.status &&
         a.fault == b.fault;
}

bool same(const mm::AxisCommand& a, const mm::AxisCommand& b) {
  return a.length_target == b.length_target && a.rate_target == b.rate_target &&
         a.force_feedforward == b.force_feedforward && a.control == b.control;
}

void check_status(const mm::ControllerStatus& s, const mm::AxisRange& range) {
  for (const mm::AxisStatus& a : s.axis) {
    if (!(a.length >= range.length_min - range.measured_margin - 1e-9 &&
          a.length <= range.length_max + range.measured_margin + 1e-9)) {
      broken("a decoded length outside stroke +- margin");
    }
    if (!(std::abs(a.velocity) <= range.velocity_max + 1e-9)) broken("a decoded velocity beyond velocity_max");
    if (!(a.pressure_a >= range.pressure_min && a.pressure_a <= range.pressure_max &&
          a.pressure_b >= range.pressure_min && a.pressure_b <= range.pressure_max)) {
      broken("a decoded pressure outside its plausible range");
    }
    if (!(std::abs(a.valve_command) <= 1.0)) broken("a decoded valve command beyond full opening");
    if ((a.status & ~mm::kStatusMask) != 0) broken("a decoded status word with unknown bits");
    if (static_cast<std::uint16_t>(a.fault) > mm::kFaultCodeMax) broken("a decoded unknown fault code");
    if (((a.status & mm::kStatusFault) != 0) != (a.fault != mm::FaultCode::none)) {
      broken("a decoded fault bit inconsistent with the fault code");
    }
  }
  const auto image = mm::encode_status(s);
  if (!image.ok()) broken("a decoded status does not encode");
  const auto again = mm::decode_status(*image.value, range);
  if (!again.ok() || again.value->heartbeat != s.heartbeat) broken("a decoded status does not round-trip");
  for (std::size_t i = 0; i < s.axis.size(); ++i) {
    if (!same(again.value->axis[i], s.axis[i])) broken("a decoded axis status does not round-trip");
  }
}

// A disabled axis ignores its targets (REGISTER_MAP.md), so only an enabled axis's targets must lie in range,
// and only a command whose axes are all enabled must encode again.
void check_command(const mm::HostCommand& c, const mm::AxisRange& range) {
  bool all_enabled = true;
  for (const mm::AxisCommand& a : c.axis) {
    if ((a.control & ~mm::kControlMask) != 0) broken("a decoded control word with unknown bits");
    if ((a.control & mm::kControlEnable) == 0) {
      all_enabled = false;
      continue;
    }
    if (!(a.length_target >= range.length_min - 1e-9 && a.length_target <= range.length_max + 1e-9)) {
      broken("a decoded length target outside the stroke");
    }
    if (!(std::abs(a.rate_target) <= range.speed_max + 1e-9)) broken("a decoded rate beyond speed_max");
    if (!(std::abs(a.force_feedforward) <= range.force_abs_max + 1e-9)) broken("a decoded force beyond its limit");
  }
  const auto image = mm::encode_command(c, range);
  if (!image.ok()) {
    if (all_enabled) broken("a decoded command with every axis enabled does not encode");
    return;
  }
  const auto again = mm::decode_command(*image.value, range);
  if (!again.ok() || again.value->host_heartbeat != c.host_heartbeat) broken("a decoded command does not round-trip");
  for (std::size_t i = 0; i < c.axis.size(); ++i) {
    if (!same(again.value->axis[i], c.axis[i])) broken("a decoded axis command does not round-trip");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint16_t> regs(size / 2);
  for (std::size_t i = 0; i < regs.size(); ++i) {
    regs[i] = static_cast<std::uint16_t>((data[2 * i] << 8) | data[2 * i + 1]);
  }
  const mm::AxisRange range{};
  const auto status = mm::decode_status(regs, range);
  check_rejection(status);
  if (status.ok()) check_status(*status.value, range);
  const auto command = mm::decode_command(regs, range);
  check_rejection(command);
  if (command.ok()) check_command(*command.value, range);
  return 0;
}
