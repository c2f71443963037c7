// Small helpers shared by the robot-model tests.
#pragma once

#include <Eigen/Geometry>
#include <random>

#include "hitask/core/robot_model.hpp"

namespace hitask::test {

/// A configuration drawn uniformly inside the position limits.
inline Eigen::VectorXd random_q(const JointLimits& limits, std::mt19937& rng) {
  Eigen::VectorXd q(limits.size());
  for (int j = 0; j < q.size(); ++j) {
    std::uniform_real_distribution<double> u(limits.position_min(j), limits.position_max(j));
    q(j) = u(rng);
  }
  return q;
}

/// Rotation vector (axis * angle) of a rotation matrix.
inline Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

}  // namespace hitask::test
