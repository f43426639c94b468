#include "tt/core/mechanism.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

namespace tt {
namespace {

// Unit directions of the node angles, exact: g_i = 2 pi i / 3 (base) and g_i + pi/6 (platform). A table keeps
// the closed forms free of trigonometric calls, which would dominate their cost.
constexpr double kHalfSqrt3 = 0.5 * std::numbers::sqrt3;
constexpr double kBaseDir[3][2] = {{1.0, 0.0}, {-0.5, kHalfSqrt3}, {-0.5, -kHalfSqrt3}};
constexpr double kPlatformDir[3][2] = {{kHalfSqrt3, 0.5}, {-kHalfSqrt3, 0.5}, {0.0, -1.0}};

constexpr int wrap3(int i) { return ((i % 3) + 3) % 3; }

// Throws the error message format shared with the file loader: "<json path>: <what is wrong>".
[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw std::invalid_argument("mechanism." + field + ": " + what);
}

void require_finite(const std::string& field, double value) {
  if (!std::isfinite(value)) fail(field, "must be finite");
}

void require_positive(const std::string& field, double value) {
  require_finite(field, value);
  if (!(value > 0.0)) fail(field, "must be > 0");
}

void require_non_negative(const std::string& field, double value) {
  require_finite(field, value);
  if (!(value >= 0.0)) fail(field, "must be >= 0");
}

}  // namespace

Vec3 Mechanism::base_node(int i) const {
  const int j = wrap3(i);
  return {D * kBaseDir[j][0], D * kBaseDir[j][1], 0.0};
}

Vec3 Mechanism::platform_node_local(int i) const {
  const int j = wrap3(i);
  return {d * kPlatformDir[j][0], d * kPlatformDir[j][1], 0.0};
}

Mechanism paper_mechanism() {
  Mechanism m;
  m.d = 0.2;
  m.D = 0.5;
  m.k = 100.0;
  m.spring_damping = 0.5;
  m.cable_tension_min = 0.0;
  m.condition_number_max = 1e3;
  m.actuator = ActuatorLimits{.length_min = 0.50,
                              .length_max = 1.20,
                              .force_min = 1.0,
                              .force_max = 2000.0,
                              .speed_max = 2.0,
                              .acceleration_max = 30.0};
  m.platform.mass = 2.0;
  const double md2 = m.platform.mass * m.d * m.d;
  m.platform.inertia_body = Vec3(md2 / 8.0, md2 / 8.0, md2 / 4.0).asDiagonal();
  return m;
}

void validate(const Mechanism& m) {
  require_positive("d", m.d);
  require_positive("D", m.D);
  require_positive("k", m.k);
  require_non_negative("spring_damping", m.spring_damping);
  require_non_negative("cable_tension_min", m.cable_tension_min);
  require_finite("condition_number_max", m.condition_number_max);
  if (!(m.condition_number_max > 1.0)) fail("condition_number_max", "must be > 1");

  const ActuatorLimits& a = m.actuator;
  require_positive("actuator.length_min", a.length_min);
  require_finite("actuator.length_max", a.length_max);
  if (!(a.length_min < a.length_max)) fail("actuator.length_min", "must be < length_max");
  require_finite("actuator.force_min", a.force_min);
  require_finite("actuator.force_max", a.force_max);
  if (!(a.force_min < a.force_max)) fail("actuator.force_min", "must be < force_max");
  if (!(a.force_max > 0.0)) fail("actuator.force_max", "must be > 0 (actuators push)");
  require_positive("actuator.speed_max", a.speed_max);
  require_positive("actuator.acceleration_max", a.acceleration_max);

  require_positive("platform.mass", m.platform.mass);
  const Mat3& I = m.platform.inertia_body;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      require_finite("platform.inertia_body[" + std::to_string(r) + "][" + std::to_string(c) + "]", I(r, c));
    }
  }
  if (!I.isApprox(I.transpose(), 1e-12)) fail("platform.inertia_body", "must be symmetric");
  const Vec3 principal = Eigen::SelfAdjointEigenSolver<Mat3>(I, Eigen::EigenvaluesOnly).eigenvalues();
  if (!(principal.minCoeff() > 0.0)) fail("platform.inertia_body", "must be positive definite");
  // A rigid body's principal moments obey the triangle inequality; a violation is a typo, not a plate.
  const double slack = 1e-12 * principal.sum();
  if (principal(0) + principal(1) < principal(2) - slack) {
    fail("platform.inertia_body", "principal moments violate the triangle inequality");
  }
}

}  // namespace tt
