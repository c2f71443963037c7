// Copyright (c) hitask contributors. BSD-3-Clause.
// Small SO(3) helpers used by the pose task and its tests.
#pragma once

#include <Eigen/Core>

namespace hitask {

/// The rotation vector (angle-axis log) of a rotation matrix: angle in [0, pi] times the unit
/// axis. Accurate for small angles; at exactly pi the sign of the axis is arbitrary.
Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& R);

/// The rotation matrix exp([phi]x) of a rotation vector.
Eigen::Matrix3d rotation_from_vector(const Eigen::Vector3d& phi);

/// Inverse of the left Jacobian of SO(3) at phi (|phi| < pi): if R(t) = exp([phi(t)]x) turns with
/// angular velocity omega in base axes (Rdot = [omega]x R), then phidot = J_l^-1(phi) omega.
/// J_l^-1(phi) = I - [phi]x / 2 + (1/theta^2 - (1 + cos theta) / (2 theta sin theta)) [phi]x^2.
Eigen::Matrix3d so3_left_jacobian_inverse(const Eigen::Vector3d& phi);

/// R = Rz(yaw) Ry(pitch) Rx(roll), angles in rad (roll about base x first, then pitch about base
/// y, then yaw about base z).
Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw);

}  // namespace hitask
