// The frames a task stack reads, evaluated once per cycle: pose and Jacobian at the set point q_v
// and at the robot q, and the wrench estimate at the frames that wrench tasks read.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hitask/core/impedance.hpp"
#include "hitask/core/robot_model.hpp"

namespace hitask {

/// Per-cycle kinematics of a set of model frames. `setup` allocates; `update` and the accessors
/// do not. A frame's Jacobian is zero outside `RobotModel::frame_joints(frame)`, so the wrench
/// estimate at a frame only sees the torques of the joints on its path (docs/tasks.md, "Frames").
class FrameKinematics {
 public:
  /// `frames`: model frame indices (each once, 0 <= f < frame_count()); `wrench_frames`: the ones
  /// whose wrench is estimated, a subset. Throws InvalidArgument on an index out of range or not
  /// in `frames`.
  void setup(const RobotModel& model, const std::vector<int>& frames,
             const std::vector<int>& wrench_frames, double wrench_damping);
  /// Evaluates the frames at q_v and at q and updates the wrench estimates for K (q_v - q).
  void update(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q_v,
              const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::MatrixXd& stiffness);
  /// The same with K's shape given: `diagonal_stiffness` must equal is_diagonal(stiffness)
  /// (numeric.hpp), for a caller whose K is fixed (the check costs n^2).
  void update(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q_v,
              const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::MatrixXd& stiffness,
              bool diagonal_stiffness);

  bool empty() const { return frames_.empty(); }
  const std::vector<int>& frames() const { return frames_; }
  /// Pose and Jacobian of model frame `frame` (one of frames()) at q_v, and at q.
  const Pose& pose_v(int frame) const { return poses_v_[slot(frame)]; }
  const Jacobian& jacobian_v(int frame) const { return jacobians_v_[slot(frame)]; }
  const Pose& pose(int frame) const { return poses_[slot(frame)]; }
  const Jacobian& jacobian(int frame) const { return jacobians_[slot(frame)]; }
  /// The wrench estimate at model frame `frame` (one of the wrench frames).
  const WrenchEstimator& wrench(int frame) const {
    return wrenches_[static_cast<std::size_t>(wrench_slot_[slot(frame)])];
  }

 private:
  std::size_t slot(int frame) const { return static_cast<std::size_t>(slot_[frame]); }

  std::vector<int> frames_;
  std::vector<int> slot_;         // per model frame, its position in frames_ or -1
  std::vector<int> wrench_slot_;  // per frames_ entry, its estimator or -1
  std::vector<Pose> poses_v_;
  std::vector<Pose> poses_;
  std::vector<Jacobian> jacobians_v_;
  std::vector<Jacobian> jacobians_;
  std::vector<WrenchEstimator> wrenches_;
};

}  // namespace hitask
