// The joint-impedance ("indirect force") controller relations, paper eq. (1) and Table I:
//   tau = K (q_v - q),   h = (J(q)^T)^+ tau.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <string>
#include <vector>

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
  ///
  /// `columns`: the joints J can have nonzeros at (a frame's path, RobotModel::frame_joints),
  /// strictly increasing, each in [0, dof); J must be zero in every other column, and update()
  /// reads only these, so that one frame of a large tree costs its path, not the tree. Empty:
  /// every joint. Throws InvalidArgument on a column out of range or out of order.
  explicit WrenchEstimator(int dof, double damping = 1e-3, std::vector<int> columns = {});

  /// Recomputes the map and the estimate for J = J(q) and the current deflection. No allocation
  /// and no throw; expects J of size 6 x dof, K dof x dof, q_v and q of size dof.
  void update(const Jacobian& jacobian_at_q, const Eigen::MatrixXd& K,
              const Eigen::Ref<const Eigen::VectorXd>& q_v,
              const Eigen::Ref<const Eigen::VectorXd>& q);
  /// The same with K's shape given: `diagonal_stiffness` must equal is_diagonal(K) (numeric.hpp).
  /// A caller that updates the estimators of many frames with one K checks it once.
  void update(const Jacobian& jacobian_at_q, const Eigen::MatrixXd& K, bool diagonal_stiffness,
              const Eigen::Ref<const Eigen::VectorXd>& q_v,
              const Eigen::Ref<const Eigen::VectorXd>& q);

  /// (J^T)^+ K, 6 x n: the wrench Jacobian with respect to q_v (paper Table I).
  const Eigen::Matrix<double, 6, Eigen::Dynamic>& map() const { return map_; }
  /// h = (J^T)^+ K (q_v - q).
  const Vector6d& wrench() const { return wrench_; }
  /// Smallest over largest singular value of J, in [0, 1]; 0 means singular. The singular values
  /// come from the eigenvalues of J J^T, so values below about 1e-8 are not resolved. Computed on
  /// the first call after `update()` (fixed size: no allocation, no throw), so a cycle that does
  /// not ask for it does not pay for the eigenvalues. Not safe to call from two threads at once.
  double conditioning() const {
    ensure_singular_values();
    return conditioning_;
  }
  /// Smallest singular value of J (the min(6, n)-th). Computed lazily like `conditioning()`.
  double smallest_singular_value() const {
    ensure_singular_values();
    return smallest_singular_value_;
  }
  int dof() const { return dof_; }
  double damping() const { return damping_; }
  /// True if the last `update()` took the eigendecomposition path (J J^T + lambda^2 I too close
  /// to singular for its Cholesky factor, e.g. a rank-deficient J without damping); false if it
  /// used the Cholesky factor. For tests and diagnostics.
  bool used_eigen_path() const { return used_eigen_path_; }

 private:
  void ensure_singular_values() const;
  void set_singular_values(const Vector6d& ascending_eigenvalues) const;

  int dof_;
  double damping_;
  std::vector<int> columns_;  // the joints update() reads: the path, or all of them
  Eigen::Matrix<double, 6, Eigen::Dynamic> map_;
  Eigen::Matrix<double, 6, Eigen::Dynamic> pinv_transpose_;  // (J^T)^+, 6 x n; coupled K only
  Eigen::VectorXd deflection_;
  Eigen::VectorXd torque_;
  // (J^T)^+ = (J J^T + lambda^2 I)^-1 J. The inverse comes from the Cholesky factor of
  // J J^T + lambda^2 I when that is safely positive definite; otherwise from
  // J J^T = U diag(sigma^2) U^T as U diag(1 / (sigma^2 + lambda^2)) U^T, dropping directions
  // with sigma^2 at rounding level. Everything is fixed 6 x 6, so no allocation.
  Eigen::Matrix<double, 6, 6> jjt_ = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 6> inverse_ = Eigen::Matrix<double, 6, 6>::Zero();
  mutable Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eigen_;
  Vector6d wrench_ = Vector6d::Zero();
  bool used_eigen_path_ = true;
  bool map_coupled_ = false;  // map_ was last a coupled K's product (dense in every column)
  mutable bool singular_values_current_ = true;  // true for the all-zero initial state
  mutable double conditioning_ = 0.0;
  mutable double smallest_singular_value_ = 0.0;
};

}  // namespace hitask
