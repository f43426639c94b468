#pragma once
// Instants and durations travel as integer nanoseconds (message stamps, the steady clock) and are computed
// with in seconds: the two conversions, written once.

#include <cmath>
#include <cstdint>

namespace tt {

[[nodiscard]] constexpr double seconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }
/// Rounded to the nearest nanosecond.
[[nodiscard]] inline std::int64_t nanoseconds(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

}  // namespace tt
