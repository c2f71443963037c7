// Copyright (c) hitask contributors. BSD-3-Clause.
#include "hitask/tasks/rotation.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace hitask {

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

}  // namespace

Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& R) {
  // Through the quaternion: theta = 2 atan2(|v|, w) keeps full precision near 0.
  Eigen::Quaterniond quat(R);
  if (quat.w() < 0.0)
    quat.coeffs() = -quat.coeffs();
  const Eigen::Vector3d v = quat.vec();
  const double s = v.norm();
  if (s < 1e-300)
    return Eigen::Vector3d::Zero();
  const double theta = 2.0 * std::atan2(s, quat.w());
  return (theta / s) * v;
}

Eigen::Matrix3d rotation_from_vector(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  if (theta < 1e-300)
    return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(theta, phi / theta).toRotationMatrix();
}

Eigen::Matrix3d so3_left_jacobian_inverse(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d P = skew(phi);
  double c;
  if (theta < 1e-4) {
    c = 1.0 / 12.0 + theta * theta / 720.0;  // series of the coefficient below
  } else {
    c = 1.0 / (theta * theta) - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta));
  }
  return Eigen::Matrix3d::Identity() - 0.5 * P + c * P * P;
}

Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace hitask
