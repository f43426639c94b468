#include "tt/core/limits.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/SVD>

#include "tt/core/statics_jacobian.hpp"

namespace tt {
namespace {

template <class... Args> std::string format(const char* pattern, Args... args) {
  char buffer[192];
  std::snprintf(buffer, sizeof buffer, pattern, args...);
  return buffer;
}

}  // namespace

void check_stroke(const Mechanism& mechanism, Quantity quantity, const Vec3& length, LimitViolations& out) {
  const ActuatorLimits& lim = mechanism.actuator;
  for (int i = 0; i < 3; ++i) {
    if (length[i] < lim.length_min) out.push_back({Limit::stroke_min, quantity, i, length[i], lim.length_min});
    if (length[i] > lim.length_max) out.push_back({Limit::stroke_max, quantity, i, length[i], lim.length_max});
  }
}

void check_speed(const Mechanism& mechanism, Quantity quantity, const Vec3& rate, LimitViolations& out) {
  for (int i = 0; i < 3; ++i)
    if (std::abs(rate[i]) > mechanism.actuator.speed_max)
      out.push_back({Limit::speed_max, quantity, i, rate[i], mechanism.actuator.speed_max});
}

void check_acceleration(const Mechanism& mechanism, const Vec3& acceleration, LimitViolations& out) {
  for (int i = 0; i < 3; ++i)
    if (std::abs(acceleration[i]) > mechanism.actuator.acceleration_max)
      out.push_back({Limit::acceleration_max, Quantity::length_acceleration, i, acceleration[i],
                     mechanism.actuator.acceleration_max});
}

void check_forces(const Mechanism& mechanism, const Vec3& force, LimitViolations& out) {
  const ActuatorLimits& lim = mechanism.actuator;
  for (int i = 0; i < 3; ++i) {
    if (force[i] < lim.force_min || !(force[i] > 0.0))
      out.push_back({Limit::force_min, Quantity::force, i, force[i], lim.force_min});
    if (force[i] > lim.force_max) out.push_back({Limit::force_max, Quantity::force, i, force[i], lim.force_max});
  }
}

void check_tensions(const Mechanism& mechanism, const Vec3& tension, LimitViolations& out) {
  for (int i = 0; i < 3; ++i)
    if (!(tension[i] > mechanism.cable_tension_min) || !(tension[i] > 0.0))
      out.push_back({Limit::cable_slack, Quantity::tension, i, tension[i], mechanism.cable_tension_min});
}

double condition_number(const Mechanism& mechanism, const Pose& pose) {
  const Vec3 sv = Eigen::JacobiSVD<Mat3>(actuator_jacobian(mechanism, pose)).singularValues();
  return sv(2) > 0.0 ? sv(0) / sv(2) : std::numeric_limits<double>::infinity();
}

void check_conditioning(const Mechanism& mechanism, double condition_number, LimitViolations& out) {
  if (!(condition_number <= mechanism.condition_number_max))
    out.push_back({Limit::singular, Quantity::condition_number, -1, condition_number, mechanism.condition_number_max});
}

const char* to_string(Limit limit) {
  switch (limit) {
    case Limit::no_equilibrium: return "no_equilibrium";
    case Limit::below_base: return "below_base";
    case Limit::stroke_min: return "stroke_min";
    case Limit::stroke_max: return "stroke_max";
    case Limit::speed_max: return "speed_max";
    case Limit::acceleration_max: return "acceleration_max";
    case Limit::force_min: return "force_min";
    case Limit::force_max: return "force_max";
    case Limit::cable_slack: return "cable_slack";
    case Limit::unstable: return "unstable";
    case Limit::singular: return "singular";
    case Limit::not_finite: return "not_finite";
  }
  return "unknown";
}

const char* to_string(Quantity quantity) {
  switch (quantity) {
    case Quantity::none: return "";
    case Quantity::centroid: return "centroid";
    case Quantity::length: return "length";
    case Quantity::length_commanded: return "length_commanded";
    case Quantity::length_rate: return "length_rate";
    case Quantity::length_rate_commanded: return "length_rate_commanded";
    case Quantity::length_acceleration: return "length_acceleration";
    case Quantity::force: return "force";
    case Quantity::tension: return "cable tension";
    case Quantity::condition_number: return "condition number of dl/dr";
  }
  return "";
}

std::string name(const LimitViolation& v) {
  std::string out = to_string(v.limit);
  if (v.index >= 0) out += "[" + std::to_string(v.index) + "]";
  return out;
}

std::string names(const LimitViolations& violations, const char* separator) {
  std::string out;
  for (std::size_t i = 0; i < violations.size(); ++i) {
    if (i > 0) out += separator;
    out += name(violations[i]);
  }
  return out;
}

std::string describe(const LimitViolation& v) {
  const char* q = to_string(v.quantity);
  const int i = v.index;
  switch (v.limit) {
    case Limit::no_equilibrium: return "no static equilibrium under the load at the centroid";
    case Limit::below_base: return "centroid at or below the base plane";
    case Limit::unstable: return "static equilibrium at the centroid is unstable";
    case Limit::not_finite: return "NaN or infinity in " + std::string(*q ? q : "the input");
    case Limit::stroke_min: return format("%s[%d] = %.5f m < length_min %.5f m", q, i, v.value, v.bound);
    case Limit::stroke_max: return format("%s[%d] = %.5f m > length_max %.5f m", q, i, v.value, v.bound);
    case Limit::speed_max: return format("|%s[%d]| = %.4f m/s > speed_max %.4f m/s", q, i, std::abs(v.value), v.bound);
    case Limit::acceleration_max:
      return format("|%s[%d]| = %.3f m/s^2 > acceleration_max %.3f m/s^2", q, i, std::abs(v.value), v.bound);
    case Limit::force_min: return format("%s[%d] = %.3f N < force_min %.3f N (must push)", q, i, v.value, v.bound);
    case Limit::force_max: return format("%s[%d] = %.3f N > force_max %.3f N", q, i, v.value, v.bound);
    case Limit::cable_slack: return format("%s[%d] = %.3f N <= cable_tension_min %.3f N", q, i, v.value, v.bound);
    case Limit::singular: return format("%s %.4g > %.4g", q, v.value, v.bound);
  }
  return name(v);
}

}  // namespace tt
