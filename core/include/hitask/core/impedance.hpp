// The joint-impedance ("indirect force") controller relations, paper eq. (1) and Table I:
//   tau = K (q_v - q),   h = (J(q)^T)^+ tau.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <string>

#include "hitask/core/robot_model.hpp"

namespace hitask {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Throws InvalidArgument (prefixed by `what`) unless K is n x n, finite, symmetric and
/// positive definite.
void validate_stiffness(const Eigen::MatrixXd& K, int n, const std::string& what = "stiffness K");

/// tau = K (q_v - q). No allocation.
void joint_torque(const Eigen::MatrixXd& K, const Eigen::Ref<const Eigen::VectorXd>& q_v,
                  const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> tau);

/// Static wrench estimate from the impedance torque. The robot exerts h (force then torque, base
/// axes, at the tool point) on its environment when tau = J(q)^T h. Near a singularity J^T has no
/// good inverse; a damped pseudo-inverse keeps h bounded and `conditioning()` reports how far
/// from singular the arm is, so callers can tell when h is unreliable.
class WrenchEstimator {
 public:
  /// `damping` (>= 0) is the Tikhonov factor lambda of (J J^T + lambda^2 I)^-1 J, in the units of
  /// J's singular values. Throws InvalidArgument if dof < 1 or damping is negative or not finite.
  explicit WrenchEstimator(int dof, double damping = 1e-3);

  /// Recomputes the map and the estimate for J = J(q) and the current deflection. No allocation
  /// and no throw; expects J of size 6 x dof, K dof x dof, q_v and q of size dof.
  void update(const Jacobian& jacobian_at_q, const Eigen::MatrixXd& K,
              const Eigen::Ref<const Eigen::VectorXd>& q_v,
              const Eigen::Ref<const Eigen::VectorXd>& q);

  /// (J^T)^+ K, 6 x n: the wrench Jacobian with respect to q_v (paper Table I).
  const Eigen::Matrix<double, 6, Eigen::Dynamic>& map() const { return map_; }
  /// h = (J^T)^+ K (q_v - q).
  const Vector6d& wrench() const { return wrench_; }
  /// Smallest over largest singular value of J, in [0, 1]; 0 means singular. The singular values
  /// come from the eigenvalues of J J^T, so values below about 1e-8 are not resolved.
  double conditioning() const { return conditioning_; }
  /// Smallest singular value of J (the min(6, n)-th).
  double smallest_singular_value() const { return smallest_singular_value_; }
  int dof() const { return dof_; }
  double damping() const { return damping_; }

 private:
  int dof_;
  double damping_;
  Eigen::Matrix<double, 6, Eigen::Dynamic> map_;
  Eigen::Matrix<double, 6, Eigen::Dynamic> pinv_transpose_;  // (J^T)^+, 6 x n
  Eigen::VectorXd deflection_;
  Eigen::VectorXd torque_;
  // J J^T = U diag(sigma^2) U^T (fixed 6 x 6, so no allocation);
  // (J^T)^+ = U diag(1 / (sigma^2 + lambda^2)) U^T J.
  Eigen::Matrix<double, 6, 6> jjt_ = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 6> inverse_ = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eigen_;
  Vector6d wrench_ = Vector6d::Zero();
  double conditioning_ = 0.0;
  double smallest_singular_value_ = 0.0;
};

}  // namespace hitask
