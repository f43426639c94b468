#pragma once
// The checks every model's validate() is written with: a value is positive or non-negative only when it is
// finite, and a failed check throws std::invalid_argument with the caller's message.

#include <cmath>
#include <stdexcept>
#include <string>

namespace tt {

inline void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

[[nodiscard]] inline bool positive(double x) { return std::isfinite(x) && x > 0.0; }
[[nodiscard]] inline bool non_negative(double x) { return std::isfinite(x) && x >= 0.0; }

}  // namespace tt
