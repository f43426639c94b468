#include "tt/modbus_map/register_map.hpp"

#include <cmath>
#include <limits>

#include <spdlog/fmt/fmt.h>

namespace tt::modbus_map {
namespace {

template <class T>
Result<T> fail(std::string text) {
  return Result<T>{std::nullopt, std::move(text), Failure::rejected};
}

/// Rounds value / scale to an int32 count; nullopt when not finite or beyond int32.
std::optional<std::int32_t> to_counts(double value, double scale) {
  if (!std::isfinite(value)) return std::nullopt;
  const double counts = std::round(value / scale);
  if (counts < static_cast<double>(std::numeric_limits<std::int32_t>::min()) ||
      counts > static_cast<double>(std::numeric_limits<std::int32_t>::max()))
    return std::nullopt;
  return static_cast<std::int32_t>(counts);
}

std::string axis_field(int axis, const char* field) { return fmt::format("axis {} {}", axis, field); }

}  // namespace

std::string to_string(FaultCode code) {
  switch (code) {
    case FaultCode::none: return "none";
    case FaultCode::estop: return "e-stop";
    case FaultCode::following_error: return "following error";
    case FaultCode::stroke_limit: return "stroke limit";
    case FaultCode::command_rejected: return "command rejected";
    case FaultCode::host_watchdog: return "host watchdog";
    case FaultCode::internal: return "internal";
  }
  return "unknown";
}

void put_i32(std::span<std::uint16_t> regs, int at, std::int32_t value) {
  const auto u = static_cast<std::uint32_t>(value);
  regs[static_cast<std::size_t>(at)] = static_cast<std::uint16_t>(u >> 16U);
  regs[static_cast<std::size_t>(at) + 1] = static_cast<std::uint16_t>(u & 0xFFFFU);
}

std::int32_t get_i32(std::span<const std::uint16_t> regs, int at) {
  const std::uint32_t u = (static_cast<std::uint32_t>(regs[static_cast<std::size_t>(at)]) << 16U) |
                          regs[static_cast<std::size_t>(at) + 1];
  return static_cast<std::int32_t>(u);
}

namespace {

// The checks both sides apply to one axis command (engineering values).
std::optional<std::string> check_axis_command(int i, const AxisCommand& a, const AxisRange& range) {
  if (!std::isfinite(a.length_target) || a.length_target < range.length_min - 1e-9 ||
      a.length_target > range.length_max + 1e-9)
    return fmt::format("{} {} m outside the stroke [{}, {}]", axis_field(i, "target length"), a.length_target,
                       range.length_min, range.length_max);
  if (!std::isfinite(a.rate_target) || std::abs(a.rate_target) > range.speed_max + 1e-9)
    return fmt::format("{} {} m/s beyond the speed limit {}", axis_field(i, "target rate"), a.rate_target,
                       range.speed_max);
  if (!std::isfinite(a.force_feedforward) || std::abs(a.force_feedforward) > range.force_abs_max)
    return fmt::format("{} {} N beyond {}", axis_field(i, "feed-forward force"), a.force_feedforward,
                       range.force_abs_max);
  if ((a.control & ~kControlMask) != 0)
    return fmt::format("{} 0x{:04x} has unknown bits", axis_field(i, "control word"), a.control);
  return std::nullopt;
}

}  // namespace

Result<HoldingImage> encode_command(const HostCommand& command, const AxisRange& range) {
  HoldingImage regs{};
  regs[kHostHeartbeat] = command.host_heartbeat;
  for (int i = 0; i < kAxes; ++i) {
    const AxisCommand& a = command.axis[static_cast<std::size_t>(i)];
    if (auto why = check_axis_command(i, a, range)) return fail<HoldingImage>(*why);
    const int base = kCommandBase + i * kCommandStride;
    // Checked above: finite and bounded, so the conversions cannot fail.
    put_i32(regs, base + kCmdTargetLength, *to_counts(a.length_target, kLengthPerCount));
    put_i32(regs, base + kCmdTargetRate, *to_counts(a.rate_target, kRatePerCount));
    put_i32(regs, base + kCmdForceFeedforward, *to_counts(a.force_feedforward, kForcePerCount));
    regs[static_cast<std::size_t>(base + kCmdControlWord)] = a.control;
  }
  return Result<HoldingImage>{regs, {}};
}

Result<HostCommand> decode_command(std::span<const std::uint16_t> regs, const AxisRange& range) {
  if (regs.size() < static_cast<std::size_t>(kHoldingCount))
    return fail<HostCommand>(fmt::format("{} holding registers, need {}", regs.size(), kHoldingCount));
  HostCommand c;
  c.host_heartbeat = regs[kHostHeartbeat];
  for (int i = 0; i < kAxes; ++i) {
    const int base = kCommandBase + i * kCommandStride;
    AxisCommand& a = c.axis[static_cast<std::size_t>(i)];
    a.length_target = get_i32(regs, base + kCmdTargetLength) * kLengthPerCount;
    a.rate_target = get_i32(regs, base + kCmdTargetRate) * kRatePerCount;
    a.force_feedforward = get_i32(regs, base + kCmdForceFeedforward) * kForcePerCount;
    a.control = regs[static_cast<std::size_t>(base + kCmdControlWord)];
    if (regs[static_cast<std::size_t>(base + 7)] != 0)
      return fail<HostCommand>(axis_field(i, "reserved register is not 0"));
    // A disabled axis ignores its targets, so only an enabled one needs them in range; the control word is
    // always checked.
    if ((a.control & ~kControlMask) != 0)
      return fail<HostCommand>(fmt::format("{} 0x{:04x} has unknown bits", axis_field(i, "control word"), a.control));
    if ((a.control & kControlEnable) != 0)
      if (auto why = check_axis_command(i, a, range)) return fail<HostCommand>(*why);
  }
  return Result<HostCommand>{c, {}};
}

Result<InputImage> encode_status(const ControllerStatus& status) {
  InputImage regs{};
  regs[kMapVersionRegister] = kMapVersion;
  regs[kControllerHeartbeat] = status.heartbeat;
  for (int i = 0; i < kAxes; ++i) {
    const AxisStatus& a = status.axis[static_cast<std::size_t>(i)];
    const int base = kStatusBase + i * kStatusStride;
    const auto l = to_counts(a.length, kLengthPerCount);
    const auto v = to_counts(a.velocity, kRatePerCount);
    const auto pa = to_counts(a.pressure_a, kPressurePerCount);
    const auto pb = to_counts(a.pressure_b, kPressurePerCount);
    const auto x = to_counts(a.valve_command, kValvePerCount);
    if (!l || !v || !pa || !pb || !x || std::abs(*x) > kValveCountMax)
      return fail<InputImage>(axis_field(i, "status value not finite or out of its register's range"));
    put_i32(regs, base + kStLength, *l);
    put_i32(regs, base + kStVelocity, *v);
    put_i32(regs, base + kStPressureA, *pa);
    put_i32(regs, base + kStPressureB, *pb);
    regs[static_cast<std::size_t>(base + kStValveCommand)] = static_cast<std::uint16_t>(static_cast<std::int16_t>(*x));
    regs[static_cast<std::size_t>(base + kStStatusWord)] = a.status;
    regs[static_cast<std::size_t>(base + kStFaultCode)] = static_cast<std::uint16_t>(a.fault);
  }
  return Result<InputImage>{regs, {}};
}

Result<ControllerStatus> decode_status(std::span<const std::uint16_t> regs, const AxisRange& range) {
  if (regs.size() < static_cast<std::size_t>(kInputCount))
    return fail<ControllerStatus>(fmt::format("{} input registers, need {}", regs.size(), kInputCount));
  if (regs[kMapVersionRegister] != kMapVersion)
    return fail<ControllerStatus>(
        fmt::format("register map version {} (this bridge speaks {})", regs[kMapVersionRegister], kMapVersion));
  ControllerStatus s;
  s.heartbeat = regs[kControllerHeartbeat];
  for (int i = 0; i < kAxes; ++i) {
    const int base = kStatusBase + i * kStatusStride;
    AxisStatus& a = s.axis[static_cast<std::size_t>(i)];
    a.length = get_i32(regs, base + kStLength) * kLengthPerCount;
    a.velocity = get_i32(regs, base + kStVelocity) * kRatePerCount;
    a.pressure_a = get_i32(regs, base + kStPressureA) * kPressurePerCount;
    a.pressure_b = get_i32(regs, base + kStPressureB) * kPressurePerCount;
    const auto valve = static_cast<std::int16_t>(regs[static_cast<std::size_t>(base + kStValveCommand)]);
    a.valve_command = valve * kValvePerCount;
    a.status = regs[static_cast<std::size_t>(base + kStStatusWord)];
    const std::uint16_t fault = regs[static_cast<std::size_t>(base + kStFaultCode)];
    if (a.length < range.length_min - range.measured_margin || a.length > range.length_max + range.measured_margin)
      return fail<ControllerStatus>(fmt::format("{} {} m outside the stroke [{}, {}] by more than {} m",
                                                axis_field(i, "measured length"), a.length, range.length_min,
                                                range.length_max, range.measured_margin));
    if (std::abs(a.velocity) > range.velocity_max)
      return fail<ControllerStatus>(
          fmt::format("{} {} m/s implausible (limit {})", axis_field(i, "velocity"), a.velocity, range.velocity_max));
    for (const double p : {a.pressure_a, a.pressure_b})
      if (p < range.pressure_min || p > range.pressure_max)
        return fail<ControllerStatus>(fmt::format("{} {} Pa implausible", axis_field(i, "pressure"), p));
    if (std::abs(valve) > kValveCountMax)
      return fail<ControllerStatus>(fmt::format("{} {} beyond full opening", axis_field(i, "valve command"), valve));
    if ((a.status & ~kStatusMask) != 0)
      return fail<ControllerStatus>(fmt::format("{} 0x{:04x} has unknown bits", axis_field(i, "status word"), a.status));
    if (fault > kFaultCodeMax)
      return fail<ControllerStatus>(fmt::format("{} {} unknown", axis_field(i, "fault code"), fault));
    a.fault = static_cast<FaultCode>(fault);
    if (((a.status & kStatusFault) != 0) != (a.fault != FaultCode::none))
      return fail<ControllerStatus>(axis_field(i, "status word fault bit disagrees with the fault code"));
    for (int r = 11; r < kStatusStride; ++r)
      if (regs[static_cast<std::size_t>(base + r)] != 0)
        return fail<ControllerStatus>(axis_field(i, "reserved register is not 0"));
  }
  return Result<ControllerStatus>{s, {}};
}

}  // namespace tt::modbus_map
