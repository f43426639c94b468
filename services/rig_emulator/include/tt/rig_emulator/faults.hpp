#pragma once
// Fault injection of tt-rig-emulator: what goes wrong, on which axis or spring, when (seconds since start).
// Spec text (command line --fault, or one per line in a --faults file, '#' starts a comment):
//   refuse@T[+D]      refuse new connections from T (for D seconds; default: for good)
//   drop@T            close every open connection at T
//   latency:MS@T[+D]  delay every reply by MS milliseconds from T (for D seconds)
//   freeze:AXIS@T     the axis's length transducer stops updating (its registers keep their last value)
//   stick:AXIS@T      the axis's servo valve sticks: the axis stops following its target
//   break:SPRING@T    spring SPRING (0..2, joins b_i to p_i) breaks: its stiffness goes to 0
//   hang@T            the controller's cycle stops (heartbeat frozen) while Modbus still answers
//   corrupt:AXIS@T    the axis's length register reads 0x7FFFFFFF um (a malformed, out-of-range value)
//   weaken:SPRING:LOSS@T   spring SPRING loses the fraction LOSS (0..1) of its stiffness
//   payload:KG@T           a mass of KG is fixed to the platform at its centroid
//   leak:AXIS:RATE@T       the axis's cylinder leaks across its piston, Q = c (p_A - p_B), c growing at RATE
//                          [m^3/(s Pa) per s] from T
//   drift:AXIS:RATE@T      the axis's length transducer drifts at RATE [m/s] from T (reads long for RATE > 0);
//                          the position loop follows the drifting reading, so the cylinder moves the other way

#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace tt::rig_emulator {

struct Fault {
  enum class Kind { refuse, drop, latency, freeze, stick, break_spring, hang, corrupt, weaken, payload, leak, drift };
  Kind kind{Kind::drop};
  int index{0};               ///< axis or spring for freeze, stick, break, weaken, leak, drift
  double size{0.0};           ///< weaken: stiffness fraction lost; payload [kg]; leak [m^3/(s Pa) per s]; drift [m/s]
  double latency_s{0.0};      ///< for latency [s]
  double at_s{0.0};           ///< start, seconds since the emulator started [s]
  double duration_s{std::numeric_limits<double>::infinity()};  ///< refuse, latency [s]
  std::string text{};         ///< the spec it came from, for logs

  [[nodiscard]] bool active(double t_s) const { return t_s >= at_s && t_s < at_s + duration_s; }
};

/// Throws std::invalid_argument naming the spec and what is wrong with it.
[[nodiscard]] Fault parse_fault(const std::string& spec);
/// One spec per line; blank lines and '#' comments skipped. Errors name the file and line.
[[nodiscard]] std::vector<Fault> load_faults(const std::filesystem::path& path);

}  // namespace tt::rig_emulator
