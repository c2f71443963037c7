// Copyright (c) hitask contributors. BSD-3-Clause.
#include "hitask/tasks/builtin_tasks.hpp"

#include <Eigen/Geometry>
#include <cassert>
#include <cmath>
#include <utility>

#include "hitask/core/error.hpp"
#include "hitask/tasks/rotation.hpp"

namespace hitask {

namespace {

void check_dof(const Task& task, int expected, int dof) {
  if (dof != expected) {
    throw InvalidArgument("task '" + task.name() + "' (" + std::string(task.type()) +
                          ") was built for " + std::to_string(expected) +
                          " joints but the robot has " + std::to_string(dof));
  }
}

// Every row on the joints of `joints` only.
void on_joints(const std::vector<int>& joints, Eigen::Ref<JacobianPattern> pattern) {
  pattern.setConstant(false);
  for (int j : joints)
    pattern.col(j).setConstant(true);
}

}  // namespace

// --- Cartesian pose ---

CartesianPoseTask::CartesianPoseTask(std::string name, std::string frame)
    : Task(std::move(name), 6) {
  set_frames({std::move(frame)});
}

void CartesianPoseTask::set_reference_orientation(const Eigen::Matrix3d& R_ref) {
  if (!R_ref.allFinite()) {
    throw InvalidArgument("task '" + name() +
                          "': reference orientation has NaN or infinite entries");
  }
  const double orth =
      (R_ref * R_ref.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orth > 1e-9 || std::abs(R_ref.determinant() - 1.0) > 1e-9) {
    throw InvalidArgument("task '" + name() +
                          "': reference orientation must be a rotation matrix (orthonormal, det +1 "
                          "to 1e-9)");
  }
  reference_ = R_ref;
  initial_reference_ = false;
  reference_pending_ = false;
}

void CartesianPoseTask::use_initial_orientation() {
  initial_reference_ = true;
  reference_pending_ = true;
}

void CartesianPoseTask::capture_reference(const TaskContext& context) {
  if (!initial_reference_)
    return;
  reference_ = context.pose_v_of(frame_indices()[0]).rotation;
  reference_pending_ = false;
}

void CartesianPoseTask::evaluate(const TaskContext& context, Eigen::Ref<Eigen::VectorXd> sigma,
                                 Eigen::Ref<Eigen::MatrixXd> jacobian) {
  const int frame = frame_indices()[0];
  const Pose& pose = context.pose_v_of(frame);
  sigma.head<3>() = pose.position;
  const Eigen::Matrix3d error = pose.rotation * reference_.transpose();
  sigma.tail<3>() = rotation_vector(error);
  jacobian = context.jacobian_v_of(frame);
}

// --- joint position ---

JointPositionTask::JointPositionTask(std::string name, int dof) : Task(std::move(name), dof) {}

void JointPositionTask::prepare(int dof) {
  check_dof(*this, full_dimension(), dof);
  Task::prepare(dof);
}

void JointPositionTask::evaluate(const TaskContext& context, Eigen::Ref<Eigen::VectorXd> sigma,
                                 Eigen::Ref<Eigen::MatrixXd> jacobian) {
  sigma = context.q_v;
  jacobian.setIdentity();
}

bool JointPositionTask::evaluate_selected(const TaskContext& context, const Eigen::VectorXi& rows,
                                          Eigen::Ref<Eigen::VectorXd> sigma,
                                          Eigen::Ref<Eigen::MatrixXd> jacobian) {
  // Row i is the unit row of joint rows(i): an n x n identity for a few joints of a large cell
  // is not formed.
  jacobian.setZero();
  for (Eigen::Index i = 0; i < rows.size(); ++i) {
    sigma(i) = context.q_v(rows(i));
    jacobian(i, rows(i)) = 1.0;
  }
  return true;
}

void CartesianPoseTask::jacobian_pattern(const TaskStructureContext& context,
                                         Eigen::Ref<JacobianPattern> pattern) const {
  on_joints(context.frame_joints(frame_indices()[0]), pattern);
}

void JointPositionTask::jacobian_pattern(const TaskStructureContext&,
                                         Eigen::Ref<JacobianPattern> pattern) const {
  pattern.setConstant(false);
  pattern.diagonal().setConstant(true);
}

// --- wrench ---

WrenchTask::WrenchTask(std::string name, std::string frame) : Task(std::move(name), 6) {
  set_frames({std::move(frame)});
}

void WrenchTask::evaluate(const TaskContext& context, Eigen::Ref<Eigen::VectorXd> sigma,
                          Eigen::Ref<Eigen::MatrixXd> jacobian) {
  const WrenchEstimator& wrench = context.wrench_of(frame_indices()[0]);
  assert(wrench.map().cols() == jacobian.cols());
  sigma = wrench.wrench();
  jacobian = wrench.map();
}

void WrenchTask::jacobian_pattern(const TaskStructureContext& context,
                                  Eigen::Ref<JacobianPattern> pattern) const {
  pattern.setConstant(false);
  const Eigen::MatrixXd& K = context.stiffness;
  for (int p : context.frame_joints(frame_indices()[0])) {
    for (Eigen::Index c = 0; c < K.cols(); ++c) {
      if (K(p, c) != 0.0)
        pattern.col(c).setConstant(true);
    }
  }
}

// --- joint torque ---

JointTorqueTask::JointTorqueTask(std::string name, int dof) : Task(std::move(name), dof) {}

void JointTorqueTask::prepare(int dof) {
  check_dof(*this, full_dimension(), dof);
  Task::prepare(dof);
}

void JointTorqueTask::evaluate(const TaskContext& context, Eigen::Ref<Eigen::VectorXd> sigma,
                               Eigen::Ref<Eigen::MatrixXd> jacobian) {
  assert(context.stiffness.rows() == sigma.size() && context.stiffness.cols() == sigma.size());
  sigma.noalias() = context.stiffness * context.q_v;
  sigma.noalias() -= context.stiffness * context.q;
  jacobian = context.stiffness;
}

void JointTorqueTask::jacobian_pattern(const TaskStructureContext& context,
                                       Eigen::Ref<JacobianPattern> pattern) const {
  pattern = (context.stiffness.array() != 0.0);
}

}  // namespace hitask
