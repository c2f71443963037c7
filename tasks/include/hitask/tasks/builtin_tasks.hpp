// Copyright (c) hitask contributors. BSD-3-Clause.
// The four basic task types of the paper's Table I. All Jacobians are with respect to the virtual
// set point q_v.
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>

#include "hitask/core/task.hpp"

namespace hitask {

/// Cartesian pose of the tool of the virtual robot, full variable (6 rows)
///   sigma = [p(q_v); sigma_o],   sigma_o = rotation vector of R(q_v) R_ref^T (base axes),
///   A     = J(q_v)               (linear rows, then angular rows).
/// The rate of sigma_o equals the angular velocity only at sigma_o = 0; in general
/// d sigma_o / dt = J_l^-1(sigma_o) omega (left Jacobian of SO(3)), which differs from omega by
/// O(|sigma_o|) (|J_l^-1 - I| <= |sigma_o| / 2 + O(|sigma_o|^2)). Using the angular rows of J
/// (docs/tasks.md) keeps the orientation error convergent: it only changes the effective
/// gain by that factor.
/// Reference orientation R_ref: "initial" by default (captured from FK(q_v) at the first
/// fill_rows(), or by capture_reference()), or a fixed matrix. Position rows need no reference.
class CartesianPoseTask : public Task {
 public:
  static constexpr std::string_view kType = "cartesian_pose";

  /// `frame`: the robot frame whose pose this is; "" (the default) is the tool frame.
  explicit CartesianPoseTask(std::string name, std::string frame = "");
  std::string_view type() const override { return kType; }

  /// Fixed reference orientation (orthonormal, det +1 to 1e-9; throws InvalidArgument otherwise).
  void set_reference_orientation(const Eigen::Matrix3d& R_ref);
  /// Makes the reference "initial": pending until the next fill_rows()/capture_reference().
  void use_initial_orientation();
  /// True when the reference is "initial" (captured or pending) rather than fixed.
  bool reference_is_initial() const { return initial_reference_; }
  const Eigen::Matrix3d& reference_orientation() const { return reference_; }

  bool needs_reference() const override { return reference_pending_; }
  /// R_ref <- R(q_v) of the context (only when the reference is "initial"; a fixed reference is
  /// kept).
  void capture_reference(const TaskContext& context) override;
  /// Every row on the joints of the frame's path.
  void jacobian_pattern(const TaskStructureContext& context,
                        Eigen::Ref<JacobianPattern> pattern) const override;

 protected:
  void evaluate(const TaskContext& context, Eigen::Ref<Eigen::VectorXd> sigma,
                Eigen::Ref<Eigen::MatrixXd> jacobian) override;

 private:
  Eigen::Matrix3d reference_ = Eigen::Matrix3d::Identity();
  bool initial_reference_ = true;
  bool reference_pending_ = true;
};

/// Joint position of the virtual robot: sigma = q_v (rad), A = I_n. Full dimension n.
class JointPositionTask : public Task {
 public:
  static constexpr std::string_view kType = "joint_position";

  JointPositionTask(std::string name, int dof);
  std::string_view type() const override { return kType; }
  /// Throws InvalidArgument unless dof equals the constructor's.
  void prepare(int dof) override;
  /// Row j on joint j alone (A = I).
  void jacobian_pattern(const TaskStructureContext& context,
                        Eigen::Ref<JacobianPattern> pattern) const override;

 protected:
  void evaluate(const TaskContext& context, Eigen::Ref<Eigen::VectorXd> sigma,
                Eigen::Ref<Eigen::MatrixXd> jacobian) override;
  bool evaluate_selected(const TaskContext& context, const Eigen::VectorXi& rows,
                         Eigen::Ref<Eigen::VectorXd> sigma,
                         Eigen::Ref<Eigen::MatrixXd> jacobian) override;
};

/// Static wrench (force N, then torque Nm; base axes, at the frame's origin) that the robot
/// exerts on its environment at its frame (the tool frame by default): sigma = h =
/// (J_f(q)^T)^+ K (q_v - q), A = (J_f(q)^T)^+ K, read from the context's wrench estimate at that
/// frame (updated for this cycle). J_f is zero outside the joints on the frame's path, so only
/// their torques count (docs/tasks.md, "Frames"). q is the physical position, so only q_v moves
/// the wrench. Full dimension 6.
class WrenchTask : public Task {
 public:
  static constexpr std::string_view kType = "wrench";

  /// `frame`: the robot frame the wrench acts at; "" (the default) is the tool frame.
  explicit WrenchTask(std::string name, std::string frame = "");
  std::string_view type() const override { return kType; }
  bool reads_wrench() const override { return true; }
  /// The joints coupled by K to those on the frame's path (A = (J_f^T)^+ K).
  void jacobian_pattern(const TaskStructureContext& context,
                        Eigen::Ref<JacobianPattern> pattern) const override;

 protected:
  void evaluate(const TaskContext& context, Eigen::Ref<Eigen::VectorXd> sigma,
                Eigen::Ref<Eigen::MatrixXd> jacobian) override;
};

/// Static joint torque of the impedance law: sigma = tau = K (q_v - q) (Nm), A = K. Full
/// dimension n.
class JointTorqueTask : public Task {
 public:
  static constexpr std::string_view kType = "joint_torque";

  JointTorqueTask(std::string name, int dof);
  std::string_view type() const override { return kType; }
  /// Throws InvalidArgument unless dof equals the constructor's.
  void prepare(int dof) override;
  /// K's pattern (A = K).
  void jacobian_pattern(const TaskStructureContext& context,
                        Eigen::Ref<JacobianPattern> pattern) const override;

 protected:
  void evaluate(const TaskContext& context, Eigen::Ref<Eigen::VectorXd> sigma,
                Eigen::Ref<Eigen::MatrixXd> jacobian) override;
};

}  // namespace hitask
