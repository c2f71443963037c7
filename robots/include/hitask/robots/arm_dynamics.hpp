// Rigid-body dynamics of a serial arm, as the simulator needs them:
//   M(q) qdd + c(q, qd) + g(q) = tau + J(q)^T f_tool.
#pragma once

#include <Eigen/Core>

#include "hitask/core/robot_model.hpp"

namespace hitask {

class ArmDynamics {
 public:
  virtual ~ArmDynamics() = default;

  /// The arm's kinematics (tool pose and Jacobian for contact forces).
  virtual const RobotModel& kinematics() const = 0;
  int dof() const { return kinematics().dof(); }

  /// Joint-space mass matrix M(q), n x n.
  virtual void mass_matrix(const Eigen::Ref<const Eigen::VectorXd>& q,
                           Eigen::MatrixXd& M) const = 0;
  /// Coriolis and centrifugal torques c(q, qd).
  virtual void coriolis(const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& qd,
                        Eigen::Ref<Eigen::VectorXd> c) const = 0;
  /// Gravity torques g(q).
  virtual void gravity(const Eigen::Ref<const Eigen::VectorXd>& q,
                       Eigen::Ref<Eigen::VectorXd> g) const = 0;
};

}  // namespace hitask
