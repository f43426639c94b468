#pragma once
// IDL fixed arrays (std::array<double, N>) to Eigen and back.

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tt::convert {

[[nodiscard]] inline Eigen::Vector3d to_eigen(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }
[[nodiscard]] inline std::array<double, 3> to_array(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
[[nodiscard]] inline std::array<double, 4> to_wxyz(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }
[[nodiscard]] inline Eigen::Quaterniond from_wxyz(const std::array<double, 4>& a) {
  return Eigen::Quaterniond(a[0], a[1], a[2], a[3]);
}
[[nodiscard]] inline bool all_finite(const std::array<double, 3>& a) {
  return to_eigen(a).allFinite();
}

}  // namespace tt::convert
