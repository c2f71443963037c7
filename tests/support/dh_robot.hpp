// An independent, self-contained standard-DH serial robot for tests and examples: forward
// kinematics by multiplying DH transforms, the geometric Jacobian from the joint axes. Not used by
// the library itself, so it can serve as a reference for the URDF/KDL models.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "hitask/core/robot_model.hpp"

namespace hitask::test {

struct DhJoint {
  double a = 0.0;      // m
  double alpha = 0.0;  // rad
  double d = 0.0;      // m
  double theta_offset = 0.0;
};

class DhRobot : public RobotModel {
 public:
  DhRobot(std::vector<DhJoint> joints, JointLimits limits)
      : joints_(std::move(joints)), limits_(std::move(limits)), frames_(joints_.size() + 1) {
    for (std::size_t i = 0; i < joints_.size(); ++i)
      names_.push_back("joint" + std::to_string(i + 1));
  }

  int dof() const override { return static_cast<int>(joints_.size()); }
  const std::vector<std::string>& joint_names() const override { return names_; }
  const JointLimits& limits() const override { return limits_; }

  void forward_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q, Pose& tool) const override {
    compute_frames(q);
    tool.position = frames_.back().translation();
    tool.rotation = frames_.back().linear();
  }

  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, Jacobian& J) const override {
    compute_frames(q);
    const Eigen::Vector3d tip = frames_.back().translation();
    for (int i = 0; i < dof(); ++i) {
      // Joint i turns about the z axis of frame i-1 (standard DH).
      const Eigen::Vector3d axis = frames_[static_cast<std::size_t>(i)].linear().col(2);
      const Eigen::Vector3d origin = frames_[static_cast<std::size_t>(i)].translation();
      J.block<3, 1>(0, i) = axis.cross(tip - origin);
      J.block<3, 1>(3, i) = axis;
    }
  }

 private:
  void compute_frames(const Eigen::Ref<const Eigen::VectorXd>& q) const {
    frames_[0].setIdentity();
    for (std::size_t i = 0; i < joints_.size(); ++i) {
      const DhJoint& j = joints_[i];
      const double theta = q(static_cast<Eigen::Index>(i)) + j.theta_offset;
      Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
      step.linear() << std::cos(theta), -std::sin(theta) * std::cos(j.alpha),
          std::sin(theta) * std::sin(j.alpha), std::sin(theta), std::cos(theta) * std::cos(j.alpha),
          -std::cos(theta) * std::sin(j.alpha), 0.0, std::sin(j.alpha), std::cos(j.alpha);
      step.translation() << j.a * std::cos(theta), j.a * std::sin(theta), j.d;
      frames_[i + 1] = frames_[i] * step;
    }
  }

  std::vector<DhJoint> joints_;
  JointLimits limits_;
  std::vector<std::string> names_;
  mutable std::vector<Eigen::Isometry3d> frames_;
};

inline double deg(double degrees) {
  return degrees * std::numbers::pi / 180.0;
}

/// The KUKA LBR IV (docs/robots.md; standard DH, a = 0) with its datasheet limits.
inline DhRobot lbr4_dh() {
  const double h = std::numbers::pi / 2;
  std::vector<DhJoint> joints{{0, h, 0.3105, 0}, {0, -h, 0, 0}, {0, -h, 0.400, 0}, {0, h, 0, 0},
                              {0, h, 0.390, 0},  {0, -h, 0, 0}, {0, 0, 0.078, 0}};
  JointLimits limits = JointLimits::unlimited(7);
  const double qmax[] = {170, 120, 170, 120, 170, 120, 170};
  const double vmax[] = {110, 110, 128, 128, 204, 184, 184};
  const double tmax[] = {176, 176, 100, 100, 100, 38, 38};
  for (int i = 0; i < 7; ++i) {
    limits.position_min(i) = -deg(qmax[i]);
    limits.position_max(i) = deg(qmax[i]);
    limits.velocity_max(i) = deg(vmax[i]);
    limits.torque_max(i) = tmax[i];
  }
  return DhRobot(std::move(joints), std::move(limits));
}

}  // namespace hitask::test

namespace hitask::test {

/// The KUKA LBR iiwa 14 R820 (docs/robots.md; standard DH, a = 0) with its datasheet limits.
inline DhRobot iiwa14_dh() {
  const double h = std::numbers::pi / 2;
  std::vector<DhJoint> joints{{0, -h, 0.36, 0}, {0, h, 0, 0}, {0, h, 0.42, 0}, {0, -h, 0, 0},
                              {0, -h, 0.40, 0}, {0, h, 0, 0}, {0, 0, 0.126, 0}};
  JointLimits limits = JointLimits::unlimited(7);
  const double qmax[] = {170, 120, 170, 120, 170, 120, 175};
  const double vmax[] = {85, 85, 100, 75, 130, 135, 135};
  const double tmax[] = {320, 320, 176, 176, 110, 40, 40};
  for (int i = 0; i < 7; ++i) {
    limits.position_min(i) = -deg(qmax[i]);
    limits.position_max(i) = deg(qmax[i]);
    limits.velocity_max(i) = deg(vmax[i]);
    limits.torque_max(i) = tmax[i];
  }
  return DhRobot(std::move(joints), std::move(limits));
}

}  // namespace hitask::test
