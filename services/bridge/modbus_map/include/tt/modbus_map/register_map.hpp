#pragma once
// The register map between tt-bridge (Modbus/TCP client) and the rig's hydraulic servo controller (server;
// tt-rig-emulator stands in for it). Documented in services/bridge/REGISTER_MAP.md; this header is its code.
// Pure translation, no transport: encode/decode between register images and engineering values (SI), with
// range checks, so that a malformed or out-of-range register value is rejected and never turned into motion.
//
// Wire conventions: Modbus registers are 16-bit big-endian on the wire (libmodbus converts to host order);
// a 32-bit value occupies two consecutive registers, HIGH word first, two's complement.

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

namespace tt::modbus_map {

inline constexpr std::uint16_t kMapVersion = 1;
inline constexpr int kAxes = 3;

// Holding registers (function codes 03 read, 16 write): what the host commands.
inline constexpr int kHostHeartbeat = 0;         ///< u16, the host adds 1 every cycle (controller watchdog)
inline constexpr int kCommandBase = 16;          ///< axis i's block starts at kCommandBase + i * kCommandStride
inline constexpr int kCommandStride = 8;
inline constexpr int kCmdTargetLength = 0;       ///< int32 [um], 2 registers
inline constexpr int kCmdTargetRate = 2;         ///< int32 [um/s], 2 registers
inline constexpr int kCmdForceFeedforward = 4;   ///< int32 [0.01 N], 2 registers, > 0 compression
inline constexpr int kCmdControlWord = 6;        ///< u16, ControlBit
inline constexpr int kHoldingCount = kCommandBase + kAxes * kCommandStride;  ///< 40

// Input registers (function code 04): what the controller reports.
inline constexpr int kMapVersionRegister = 0;    ///< u16, kMapVersion
inline constexpr int kControllerHeartbeat = 1;   ///< u16, +1 every controller cycle, wraps
inline constexpr int kStatusBase = 16;           ///< axis i's block starts at kStatusBase + i * kStatusStride
inline constexpr int kStatusStride = 16;
inline constexpr int kStLength = 0;              ///< int32 [um]
inline constexpr int kStVelocity = 2;            ///< int32 [um/s]
inline constexpr int kStPressureA = 4;           ///< int32 [Pa], cap side
inline constexpr int kStPressureB = 6;           ///< int32 [Pa], rod side
inline constexpr int kStValveCommand = 8;        ///< int16 [1e-4 of full opening], -10000..10000
inline constexpr int kStStatusWord = 9;          ///< u16, StatusBit
inline constexpr int kStFaultCode = 10;          ///< u16, FaultCode
inline constexpr int kInputCount = kStatusBase + kAxes * kStatusStride;  ///< 64

/// Bits of an axis control word. Any other bit set makes the whole command invalid.
enum ControlBit : std::uint16_t {
  kControlEnable = 1U << 0,  ///< level: axis follows the target while set (enabling needs a rising edge)
  kControlEstop = 1U << 1,   ///< level: e-stop, the axis holds and latches kFaultEstop
  kControlReset = 1U << 2,   ///< rising edge: clears a latched fault; the axis comes back disabled
};
inline constexpr std::uint16_t kControlMask = kControlEnable | kControlEstop | kControlReset;

/// Bits of an axis status word. Any other bit set makes the status invalid.
enum StatusBit : std::uint16_t {
  kStatusEnabled = 1U << 0,  ///< following the target
  kStatusEstop = 1U << 1,    ///< e-stopped
  kStatusFault = 1U << 2,    ///< a fault is latched (fault code != 0)
};
inline constexpr std::uint16_t kStatusMask = kStatusEnabled | kStatusEstop | kStatusFault;

enum class FaultCode : std::uint16_t {
  none = 0,
  estop = 1,              ///< e-stop requested
  following_error = 2,    ///< |target - length| beyond the controller's bound for too long
  stroke_limit = 3,       ///< length outside the stroke
  command_rejected = 4,   ///< a command register out of range or malformed
  host_watchdog = 5,      ///< the host heartbeat stopped while enabled
  internal = 6,           ///< the controller's own failure (the emulator's integrator)
};
inline constexpr std::uint16_t kFaultCodeMax = 6;
[[nodiscard]] std::string to_string(FaultCode code);

// Fixed-point scales.
inline constexpr double kLengthPerCount = 1e-6;     ///< [m]
inline constexpr double kRatePerCount = 1e-6;       ///< [m/s]
inline constexpr double kForcePerCount = 0.01;      ///< [N]
inline constexpr double kPressurePerCount = 1.0;    ///< [Pa]
inline constexpr double kValvePerCount = 1e-4;      ///< [-]
inline constexpr std::int32_t kValveCountMax = 10000;

/// Why a Result has no value: the registers were there but hold what the map does not allow (rejected: every
/// encode and decode failure), or they never arrived (transport: connection, timeout; the Modbus client's).
enum class Failure { transport, rejected };

/// A value or the reason there is none. Periodic paths get this, never an exception.
template <class T>
struct Result {
  std::optional<T> value{};
  std::string error{};  ///< empty when value is set
  Failure failure{Failure::transport};  ///< meaningful only without a value
  [[nodiscard]] bool ok() const { return value.has_value(); }
};

/// What a register is allowed to hold; a value outside is rejected, not clamped.
struct AxisRange {
  double length_min{0.50};       ///< shortest commandable length [m] (the stroke)
  double length_max{1.20};       ///< longest commandable length [m]
  double measured_margin{0.05};  ///< a measured length may lie this far outside the stroke (end stops) [m]
  double speed_max{2.0};         ///< |commanded rate| limit [m/s]
  double velocity_max{10.0};     ///< |measured velocity| plausibility limit [m/s]
  double force_abs_max{1e5};     ///< |feed-forward force| limit [N]
  double pressure_min{-1e6};     ///< plausibility of a chamber pressure [Pa]
  double pressure_max{1e8};      ///< [Pa]
};

/// One axis as the host commands it.
struct AxisCommand {
  double length_target{0.0};      ///< [m]
  double rate_target{0.0};        ///< [m/s]
  double force_feedforward{0.0};  ///< > 0 compression [N]
  std::uint16_t control{0};       ///< ControlBit
};

struct HostCommand {
  std::uint16_t host_heartbeat{0};
  std::array<AxisCommand, kAxes> axis{};
};

/// One axis as the controller reports it.
struct AxisStatus {
  double length{0.0};         ///< [m]
  double velocity{0.0};       ///< [m/s]
  double pressure_a{0.0};     ///< [Pa]
  double pressure_b{0.0};     ///< [Pa]
  double valve_command{0.0};  ///< spool opening, fraction of full [-1, 1]
  std::uint16_t status{0};    ///< StatusBit
  FaultCode fault{FaultCode::none};
};

struct ControllerStatus {
  std::uint16_t heartbeat{0};
  std::array<AxisStatus, kAxes> axis{};
};

using HoldingImage = std::array<std::uint16_t, kHoldingCount>;
using InputImage = std::array<std::uint16_t, kInputCount>;

// 32-bit helpers (high word first).
void put_i32(std::span<std::uint16_t> regs, int at, std::int32_t value);
[[nodiscard]] std::int32_t get_i32(std::span<const std::uint16_t> regs, int at);

/// Host side. Rejects a non-finite value, a length outside the stroke, a rate beyond speed_max, a force beyond
/// force_abs_max, an unknown control bit (the bridge clamps before encoding; this is the last line).
[[nodiscard]] Result<HoldingImage> encode_command(const HostCommand& command, const AxisRange& range);
/// Controller side: the same checks on what arrived (values rounded to counts).
[[nodiscard]] Result<HostCommand> decode_command(std::span<const std::uint16_t> regs, const AxisRange& range);

/// Controller side. Rejects non-finite values and values that do not fit their registers.
[[nodiscard]] Result<InputImage> encode_status(const ControllerStatus& status);
/// Host side. Rejects a wrong map version, a measured length outside stroke +- margin, an implausible velocity
/// or pressure, a valve command beyond full opening, unknown status bits, an unknown fault code, a fault bit
/// inconsistent with the fault code.
[[nodiscard]] Result<ControllerStatus> decode_status(std::span<const std::uint16_t> regs, const AxisRange& range);

}  // namespace tt::modbus_map
