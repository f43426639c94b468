#include "tt/dds/clock.hpp"

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace tt::dds {

std::int64_t wall_now_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::int64_t steady_now_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::int64_t wall_ns_of_steady(std::int64_t steady_ns) noexcept {
  const std::int64_t wall = wall_now_ns();
  return steady_ns + (wall - steady_now_ns());
}

TimeBase parse_time_base(std::string_view text) {
  if (text == "wall") return TimeBase::wall;
  if (text == "sim") return TimeBase::sim;
  throw std::invalid_argument("time base '" + std::string{text} + "': expected 'wall' or 'sim'");
}

TimeBase time_base_from(const std::optional<std::string>& option) {
  if (option) return parse_time_base(*option);
  const char* env = std::getenv("TT_TIME_BASE");
  if (env == nullptr) return TimeBase::wall;
  try {
    return parse_time_base(env);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("$TT_TIME_BASE: ") + e.what());
  }
}

std::string_view to_string(TimeBase base) noexcept { return base == TimeBase::wall ? "wall" : "sim"; }

bool Clock::set_sim_ns(std::int64_t t_ns) noexcept {
  if (base_ != TimeBase::sim) return false;
  std::int64_t current = sim_ns_.load(std::memory_order_relaxed);
  while (t_ns >= current) {
    if (sim_ns_.compare_exchange_weak(current, t_ns, std::memory_order_release, std::memory_order_relaxed)) {
      return true;
    }
  }
  return false;
}

}  // namespace tt::dds
