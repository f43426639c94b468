#include "tt/core/kinematics.hpp"

#include <cmath>

#include <Eigen/LU>

namespace tt {

Vec3 platform_node(const Mechanism& mechanism, const Pose& pose, int i) {
  return pose.r_world + pose.A_world_platform * mechanism.platform_node_local(i);
}

Vec3 actuator_lengths(const Mechanism& mechanism, const Pose& pose) {
  Vec3 length;
  for (int i = 0; i < 3; ++i) {
    length(i) = (platform_node(mechanism, pose, i + 1) - mechanism.base_node(i)).norm();
  }
  return length;
}

Loading inverse_kinematics(const Mechanism& mechanism, const Vec3& r_world) {
  // Eq. 30 is |r + U_{i+1} - b_i|^2 expanded; the vector form is the same number with fewer roundings.
  Loading out;
  for (int i = 0; i < 3; ++i) {
    out.length(i) = (r_world + mechanism.platform_node_local(i + 1) - mechanism.base_node(i)).norm();
  }
  out.force = mechanism.k * out.length;                     // eq. 24
  out.tension = Vec3::Constant(mechanism.k * mechanism.D);  // node balances do not contain r (PHYSICS.md §2)
  return out;
}

std::optional<Vec3> forward_kinematics(const Mechanism& mechanism, const Vec3& length) {
  if (!length.allFinite() || !(length.minCoeff() > 0.0)) return std::nullopt;
  // With A = I, |r - c_i| = l_i where c_i = b_i - U_{i+1} lie in the plane z = 0: subtracting sphere 0 from
  // spheres 1 and 2 leaves two linear equations in (x, y); z follows from sphere 0.
  Vec3 c[3];
  for (int i = 0; i < 3; ++i) c[i] = mechanism.base_node(i) - mechanism.platform_node_local(i + 1);
  Eigen::Matrix2d M;
  Eigen::Vector2d rhs;
  for (int j = 1; j < 3; ++j) {
    M.row(j - 1) = 2.0 * (c[j] - c[0]).head<2>().transpose();
    rhs(j - 1) = length(0) * length(0) - length(j) * length(j) + c[j].squaredNorm() - c[0].squaredNorm();
  }
  const double det = M.determinant();
  if (!(std::abs(det) > 0.0)) return std::nullopt;
  const Eigen::Vector2d xy = M.inverse() * rhs;
  const double z2 = length(0) * length(0) - (xy - c[0].head<2>()).squaredNorm();
  if (!(z2 > 0.0)) return std::nullopt;  // z = 0 is the singular base-plane pose, not an equilibrium we serve
  return Vec3(xy(0), xy(1), std::sqrt(z2));
}

Vec3 euler_zyx(const Mat3& A) {
  // A = Rz(psi) Ry(theta) Rx(phi): A(2,0) = -sin theta, A(1,0)/A(0,0) = tan psi, A(2,1)/A(2,2) = tan phi.
  const double psi = std::atan2(A(1, 0), A(0, 0));
  const double theta = std::atan2(-A(2, 0), std::hypot(A(0, 0), A(1, 0))) + 0.0;  // + 0.0: no "-0" output
  const double phi = std::atan2(A(2, 1), A(2, 2));
  return {psi, theta, phi};
}

Mat3 rotation_from_euler_zyx(const Vec3& psi_theta_phi) {
  const double cps = std::cos(psi_theta_phi(0)), sps = std::sin(psi_theta_phi(0));
  const double cth = std::cos(psi_theta_phi(1)), sth = std::sin(psi_theta_phi(1));
  const double cph = std::cos(psi_theta_phi(2)), sph = std::sin(psi_theta_phi(2));
  Mat3 A;
  A << cps * cth, cps * sth * sph - sps * cph, cps * sth * cph + sps * sph,  //
      sps * cth, sps * sth * sph + cps * cph, sps * sth * cph - cps * sph,   //
      -sth, cth * sph, cth * cph;
  return A;
}

}  // namespace tt
