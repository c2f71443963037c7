#include "hitask/core/frame_kinematics.hpp"

#include <algorithm>
#include <string>

#include "hitask/core/error.hpp"
#include "hitask/core/numeric.hpp"

namespace hitask {

void FrameKinematics::setup(const RobotModel& model, const std::vector<int>& frames,
                            const std::vector<int>& wrench_frames, double wrench_damping) {
  const int count = model.frame_count();
  const int n = model.dof();
  frames_ = frames;
  slot_.assign(static_cast<std::size_t>(count), -1);
  for (std::size_t i = 0; i < frames_.size(); ++i) {
    const int f = frames_[i];
    if (f < 0 || f >= count || slot_[static_cast<std::size_t>(f)] >= 0) {
      throw InvalidArgument("frame kinematics: frame index " + std::to_string(f) +
                            " is out of range [0, " + std::to_string(count) + ") or repeated");
    }
    slot_[static_cast<std::size_t>(f)] = static_cast<int>(i);
  }
  poses_v_.assign(frames_.size(), Pose{});
  poses_.assign(frames_.size(), Pose{});
  jacobians_v_.assign(frames_.size(), Jacobian::Zero(6, n));
  jacobians_.assign(frames_.size(), Jacobian::Zero(6, n));
  wrench_slot_.assign(frames_.size(), -1);
  wrenches_.clear();
  for (int f : wrench_frames) {
    if (f < 0 || f >= count || slot_[static_cast<std::size_t>(f)] < 0) {
      throw InvalidArgument("frame kinematics: wrench frame " + std::to_string(f) +
                            " is not one of the frames");
    }
    int& target = wrench_slot_[slot(f)];
    if (target < 0) {
      target = static_cast<int>(wrenches_.size());
      // The estimate reads the frame's path only: its Jacobian is zero elsewhere.
      wrenches_.emplace_back(std::max(n, 1), wrench_damping, model.frame_joints(f));
    }
  }
}

void FrameKinematics::update(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q_v,
                             const Eigen::Ref<const Eigen::VectorXd>& q,
                             const Eigen::MatrixXd& stiffness) {
  // One check of K for every frame: on a cell of many arms it is as large as the rest.
  update(model, q_v, q, stiffness, !wrenches_.empty() && is_diagonal(stiffness));
}

void FrameKinematics::update(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q_v,
                             const Eigen::Ref<const Eigen::VectorXd>& q,
                             const Eigen::MatrixXd& stiffness, bool diagonal) {
  if (frames_.empty())
    return;
  model.frames_pose_and_jacobian(q_v, frames_, poses_v_, jacobians_v_);
  model.frames_pose_and_jacobian(q, frames_, poses_, jacobians_);
  for (std::size_t i = 0; i < frames_.size(); ++i) {
    if (wrench_slot_[i] >= 0)
      wrenches_[static_cast<std::size_t>(wrench_slot_[i])].update(jacobians_[i], stiffness,
                                                                  diagonal, q_v, q);
  }
}

}  // namespace hitask
