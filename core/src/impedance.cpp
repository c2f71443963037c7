#include "hitask/core/impedance.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "hitask/core/error.hpp"
#include "hitask/core/numeric.hpp"

namespace hitask {

void validate_stiffness(const Eigen::MatrixXd& K, int n, const std::string& what) {
  if (K.rows() != n || K.cols() != n) {
    throw InvalidArgument(what + ": is " + std::to_string(K.rows()) + " x " +
                          std::to_string(K.cols()) + ", expected " + std::to_string(n) + " x " +
                          std::to_string(n) + " (one row and column per joint)");
  }
  for (Eigen::Index r = 0; r < K.rows(); ++r) {
    for (Eigen::Index c = 0; c < K.cols(); ++c) {
      if (!std::isfinite(K(r, c))) {
        throw InvalidArgument(what + ": entry (" + std::to_string(r + 1) + ", " +
                              std::to_string(c + 1) + ") is not finite");
      }
    }
  }
  if (n == 0)
    return;
  const double scale = K.cwiseAbs().maxCoeff();
  for (Eigen::Index r = 0; r < K.rows(); ++r) {
    for (Eigen::Index c = r + 1; c < K.cols(); ++c) {
      if (std::abs(K(r, c) - K(c, r)) > 1e-12 * std::max(scale, 1.0)) {
        std::ostringstream msg;
        msg << what << ": not symmetric: entry (" << r + 1 << ", " << c + 1 << ") = " << K(r, c)
            << " but (" << c + 1 << ", " << r + 1 << ") = " << K(c, r);
        throw InvalidArgument(msg.str());
      }
    }
  }
  const Eigen::VectorXd eig =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(K, Eigen::EigenvaluesOnly).eigenvalues();
  if (!(eig.minCoeff() > 0.0) || Eigen::LLT<Eigen::MatrixXd>(K).info() != Eigen::Success) {
    std::ostringstream msg;
    msg << what << ": not positive definite (smallest eigenvalue " << eig.minCoeff()
        << "; a joint stiffness must be > 0 Nm/rad)";
    throw InvalidArgument(msg.str());
  }
}

void joint_torque(const Eigen::MatrixXd& K, const Eigen::Ref<const Eigen::VectorXd>& q_v,
                  const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> tau) {
  // Column by column, so that no temporary for (q_v - q) is created.
  tau.setZero();
  for (Eigen::Index j = 0; j < K.cols(); ++j)
    tau += K.col(j) * (q_v(j) - q(j));
}

WrenchEstimator::WrenchEstimator(int dof, double damping, std::vector<int> columns)
    : dof_(dof),
      damping_(damping),
      columns_(std::move(columns)),
      map_(6, std::max(dof, 0)),
      pinv_transpose_(6, std::max(dof, 0)),
      deflection_(std::max(dof, 0)),
      torque_(std::max(dof, 0)) {
  if (dof < 1) {
    throw InvalidArgument("WrenchEstimator: dof must be >= 1, got " + std::to_string(dof));
  }
  if (!std::isfinite(damping) || damping < 0.0) {
    throw InvalidArgument("WrenchEstimator: damping must be finite and >= 0, got " +
                          std::to_string(damping));
  }
  for (std::size_t k = 0; k < columns_.size(); ++k) {
    const int c = columns_[k];
    if (c < 0 || c >= dof || (k > 0 && c <= columns_[k - 1])) {
      throw InvalidArgument(
          "WrenchEstimator: columns must be strictly increasing joint indices "
          "in [0, " +
          std::to_string(dof) + "), got " + std::to_string(c) + " at position " +
          std::to_string(k));
    }
  }
  if (columns_.empty()) {
    columns_.resize(static_cast<std::size_t>(dof));
    for (int j = 0; j < dof; ++j)
      columns_[static_cast<std::size_t>(j)] = j;
  }
  map_.setZero();  // the columns off the path stay zero
  pinv_transpose_.setZero();
  deflection_.setZero();
  torque_.setZero();
}

namespace {

// Largest bound on cond(J J^T + lambda^2 I) (its trace times the Frobenius norm of its inverse,
// an upper bound of the 2-norm condition number) for which the Cholesky path is taken. Below it
// every eigenvalue of the factor is far above the eigen path's cutoff (16 eps times the largest),
// so both paths compute the same inverse up to rounding.
constexpr double kCholeskyConditionLimit = 1e10;

using Matrix6d = Eigen::Matrix<double, 6, 6>;

// The lower Cholesky factor L of a symmetric 6 x 6 matrix A = L L^T; false if a pivot is not
// positive (or NaN), as for Eigen::LLT. Plain fixed-size loops, like the inverse below: Eigen's
// LLT goes through its general unblocked kernel, which costs several times the arithmetic here.
bool cholesky_factor(const Matrix6d& a, Matrix6d& l) {
  l.setZero();
  for (int j = 0; j < 6; ++j) {
    double pivot = a(j, j);
    for (int k = 0; k < j; ++k)
      pivot -= l(j, k) * l(j, k);
    if (!(pivot > 0.0))
      return false;
    const double diagonal = std::sqrt(pivot);
    const double diagonal_inverse = 1.0 / diagonal;  // one division per column, not per entry
    l(j, j) = diagonal;
    for (int i = j + 1; i < 6; ++i) {
      double s = a(i, j);
      for (int k = 0; k < j; ++k)
        s -= l(i, k) * l(j, k);
      l(i, j) = s * diagonal_inverse;
    }
  }
  return true;
}

// A^-1 = L^-T L^-1 for A = L L^T, L lower triangular. Plain fixed-size loops: Eigen's triangular
// solve with a matrix right-hand side goes through its blocked kernels, which cost more than the
// arithmetic at this size.
Matrix6d inverse_from_cholesky(const Matrix6d& l) {
  Matrix6d l_inv = Matrix6d::Zero();
  for (int j = 0; j < 6; ++j)  // independent divisions first, so that they overlap
    l_inv(j, j) = 1.0 / l(j, j);
  for (int j = 0; j < 6; ++j) {
    for (int i = j + 1; i < 6; ++i) {
      double s = 0.0;
      for (int k = j; k < i; ++k)
        s += l(i, k) * l_inv(k, j);
      l_inv(i, j) = -s * l_inv(i, i);
    }
  }
  return l_inv.transpose().lazyProduct(l_inv);
}

}  // namespace

void WrenchEstimator::set_singular_values(const Vector6d& ev) const {
  // ev ascending: sigma_k^2 of J, 6 - n zeros if n < 6.
  const int rank = std::min(6, dof_);
  const double largest = std::sqrt(std::max(ev(5), 0.0));
  smallest_singular_value_ = std::sqrt(std::max(ev(6 - rank), 0.0));
  conditioning_ = largest > 0.0 ? smallest_singular_value_ / largest : 0.0;
  singular_values_current_ = true;
}

void WrenchEstimator::ensure_singular_values() const {
  if (singular_values_current_)
    return;
  eigen_.compute(jjt_, Eigen::EigenvaluesOnly);
  set_singular_values(eigen_.eigenvalues());
}

void WrenchEstimator::update(const Jacobian& jacobian_at_q, const Eigen::MatrixXd& K,
                             const Eigen::Ref<const Eigen::VectorXd>& q_v,
                             const Eigen::Ref<const Eigen::VectorXd>& q) {
  update(jacobian_at_q, K, is_diagonal(K), q_v, q);
}

void WrenchEstimator::update(const Jacobian& jacobian_at_q, const Eigen::MatrixXd& K,
                             bool diagonal_stiffness, const Eigen::Ref<const Eigen::VectorXd>& q_v,
                             const Eigen::Ref<const Eigen::VectorXd>& q) {
  eigen_assert(jacobian_at_q.cols() == dof_ && K.rows() == dof_ && K.cols() == dof_);
  eigen_assert(q_v.size() == dof_ && q.size() == dof_);
  // Column by column with fixed-size 6-vectors throughout: Eigen's lazy products with the
  // dynamic inner dimension n evaluate each entry as its own short dot product.
  jjt_.setZero();
  for (const int j : columns_) {
    const Vector6d column = jacobian_at_q.col(j);
    jjt_.noalias() += column * column.transpose();
  }
  const double lambda2 = damping_ * damping_;

  // (J J^T + lambda^2 I)^-1 from its Cholesky factor when it is safely positive definite.
  Matrix6d damped = jjt_;
  damped.diagonal().array() += lambda2;
  Matrix6d factor;
  bool cholesky = false;
  if (cholesky_factor(damped, factor)) {
    inverse_ = inverse_from_cholesky(factor);
    const double bound = damped.trace() * inverse_.norm();
    cholesky = bound <= kCholeskyConditionLimit;  // false for NaN as well
  }
  used_eigen_path_ = !cholesky;
  if (cholesky) {
    singular_values_current_ = false;
  } else {
    eigen_.compute(jjt_);
    const Vector6d& ev = eigen_.eigenvalues();  // ascending
    const Eigen::Matrix<double, 6, 6>& U = eigen_.eigenvectors();
    set_singular_values(ev);
    // Without damping, directions with sigma^2 at rounding level are dropped (the
    // pseudo-inverse of a rank-deficient J).
    const double cutoff = 16.0 * std::numeric_limits<double>::epsilon() * std::max(ev(5), 0.0);
    Vector6d gain;
    for (int k = 0; k < 6; ++k) {
      const double d = std::max(ev(k), 0.0) + lambda2;
      gain(k) = d > cutoff && d > 0.0 ? 1.0 / d : 0.0;
    }
    inverse_.noalias() = U.lazyProduct(gain.asDiagonal() * U.transpose());
  }
  deflection_ = q_v - q;
  // A diagonal K, the usual case: the columns are scaled, no product.
  if (diagonal_stiffness)
    torque_ = K.diagonal().cwiseProduct(deflection_);
  else
    torque_.noalias() = K.lazyProduct(deflection_);
  wrench_.setZero();
  if (diagonal_stiffness && map_coupled_) {
    map_.setZero();  // a coupled K's product filled the columns off the path
    map_coupled_ = false;
  }
  for (const int j : columns_) {
    const Vector6d column = inverse_.lazyProduct(jacobian_at_q.col(j));
    wrench_ += column * torque_(j);
    if (diagonal_stiffness)
      map_.col(j) = column * K(j, j);
    else
      pinv_transpose_.col(j) = column;  // kept only for the product with a coupled K
  }
  if (!diagonal_stiffness) {
    map_.noalias() = pinv_transpose_.lazyProduct(K);
    map_coupled_ = true;
  }
}

}  // namespace hitask
