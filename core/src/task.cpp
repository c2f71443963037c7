// Copyright (c) hitask contributors. BSD-3-Clause.
#include "hitask/core/task.hpp"

#include <cassert>
#include <cmath>
#include <utility>

#include "hitask/core/error.hpp"
#include "hitask/core/numeric.hpp"

namespace hitask {

namespace {

std::string prefix(const std::string& name) {
  return "task '" + name + "': ";
}

}  // namespace

Task::Task(std::string name, int full_dimension)
    : name_(std::move(name)), full_dimension_(full_dimension) {
  if (full_dimension < 1) {
    throw InvalidArgument(prefix(name_) + "full dimension must be >= 1, got " +
                          std::to_string(full_dimension));
  }
  subspace_ = Eigen::MatrixXd::Identity(full_dimension, full_dimension);
  sigma_min_ = Eigen::VectorXd::Zero(full_dimension);
  sigma_max_ = Eigen::VectorXd::Zero(full_dimension);
  gain_ = Eigen::VectorXd::Ones(full_dimension);
  update_selection();
}

void Task::update_selection() {
  selected_.resize(subspace_.rows());
  is_selection_ = true;
  for (Eigen::Index i = 0; i < subspace_.rows() && is_selection_; ++i) {
    int one = -1;
    for (Eigen::Index k = 0; k < subspace_.cols(); ++k) {
      const double v = subspace_(i, k);
      if (v == 1.0 && one < 0) {
        one = static_cast<int>(k);
      } else if (v != 0.0) {
        one = -1;
        break;
      }
    }
    if (one < 0)
      is_selection_ = false;
    else
      selected_(i) = one;
  }
}

void Task::set_frames(std::vector<std::string> frames) {
  frame_indices_.assign(frames.size(), -1);
  frames_ = std::move(frames);
}

void Task::bind_frames(std::vector<int> indices) {
  if (indices.size() != frames_.size()) {
    throw InvalidArgument(prefix(name_) + "reads " + std::to_string(frames_.size()) +
                          " frames, got " + std::to_string(indices.size()) + " indices");
  }
  frame_indices_ = std::move(indices);
}

void Task::prepare(int dof) {
  if (dof < 1) {
    throw InvalidArgument(prefix(name_) + "the robot must have at least one joint, got " +
                          std::to_string(dof));
  }
  dof_ = dof;
  full_sigma_.resize(full_dimension_);
  full_sigma_.setZero();
  full_jacobian_.resize(full_dimension_, dof);
  full_jacobian_.setZero();
}

void Task::set_subspace(const Eigen::MatrixXd& S) {
  if (S.cols() != full_dimension_) {
    throw InvalidArgument(prefix(name_) + "subspace S must have " +
                          std::to_string(full_dimension_) +
                          " columns (the full task dimension), got " + std::to_string(S.cols()));
  }
  if (S.rows() < 1 || S.rows() > full_dimension_) {
    throw InvalidArgument(prefix(name_) + "subspace S must have between 1 and " +
                          std::to_string(full_dimension_) + " rows, got " +
                          std::to_string(S.rows()));
  }
  if (!S.allFinite()) {
    throw InvalidArgument(prefix(name_) + "subspace S contains NaN or infinite entries");
  }
  const Eigen::MatrixXd gram = S * S.transpose();
  const double error = (gram - Eigen::MatrixXd::Identity(S.rows(), S.rows())).cwiseAbs().maxCoeff();
  if (error > 1e-9) {
    throw InvalidArgument(prefix(name_) + "subspace S must have orthonormal rows (|S S^T - I| = " +
                          std::to_string(error) + ", tolerance 1e-9)");
  }
  const bool resized = S.rows() != subspace_.rows();
  subspace_ = S;
  ++structure_revision_;
  update_selection();
  if (resized) {
    sigma_min_ = Eigen::VectorXd::Zero(S.rows());
    sigma_max_ = Eigen::VectorXd::Zero(S.rows());
    gain_ = Eigen::VectorXd::Ones(S.rows());
  }
}

void Task::set_bounds(const Eigen::Ref<const Eigen::VectorXd>& sigma_min,
                      const Eigen::Ref<const Eigen::VectorXd>& sigma_max) {
  const Eigen::Index m = subspace_.rows();
  if (sigma_min.size() != m || sigma_max.size() != m) {
    throw InvalidArgument(prefix(name_) + "bounds must have " + std::to_string(m) +
                          " entries (the subspace rows), got " + std::to_string(sigma_min.size()) +
                          " and " + std::to_string(sigma_max.size()));
  }
  for (Eigen::Index i = 0; i < m; ++i) {
    const std::string row = " of row " + std::to_string(i + 1);
    if (std::isnan(sigma_min(i)) || std::isnan(sigma_max(i))) {
      throw InvalidArgument(prefix(name_) + "bound" + row + " is NaN");
    }
    if (sigma_min(i) == kInfinity || sigma_max(i) == -kInfinity) {
      throw InvalidArgument(prefix(name_) + "bound" + row +
                            " is unsatisfiable (sigma_min = +inf or sigma_max = -inf)");
    }
    if (sigma_min(i) > sigma_max(i)) {
      throw InvalidArgument(prefix(name_) + "sigma_min" + row + " (" +
                            std::to_string(sigma_min(i)) + ") is greater than sigma_max (" +
                            std::to_string(sigma_max(i)) + ")");
    }
  }
  sigma_min_ = sigma_min;
  sigma_max_ = sigma_max;
}

void Task::set_gain(const Eigen::Ref<const Eigen::VectorXd>& lambda) {
  const Eigen::Index m = subspace_.rows();
  if (lambda.size() != m) {
    throw InvalidArgument(prefix(name_) + "gain Lambda must have " + std::to_string(m) +
                          " entries (the subspace rows), got " + std::to_string(lambda.size()));
  }
  for (Eigen::Index i = 0; i < m; ++i) {
    if (!std::isfinite(lambda(i)) || !(lambda(i) > 0.0)) {
      throw InvalidArgument(prefix(name_) + "gain Lambda of row " + std::to_string(i + 1) +
                            " must be finite and > 0 (1/s), got " + std::to_string(lambda(i)));
    }
  }
  gain_ = lambda;
}

void Task::set_gain(double lambda) {
  if (!std::isfinite(lambda) || !(lambda > 0.0)) {
    throw InvalidArgument(prefix(name_) + "gain Lambda must be finite and > 0 (1/s), got " +
                          std::to_string(lambda));
  }
  gain_.setConstant(lambda);
}

bool Task::evaluate_selected(const TaskContext&, const Eigen::VectorXi&,
                             Eigen::Ref<Eigen::VectorXd>, Eigen::Ref<Eigen::MatrixXd>) {
  return false;
}

void Task::fill_rows(const TaskContext& context, Eigen::Ref<Eigen::MatrixXd> A,
                     Eigen::Ref<Eigen::VectorXd> sd_min, Eigen::Ref<Eigen::VectorXd> sd_max,
                     Eigen::Ref<Eigen::VectorXd> sigma) {
  assert(dof_ > 0 && context.q_v.size() == dof_ && "Task::prepare(n) must be called first");
  assert(A.rows() == rows() && A.cols() == dof_);
  assert(sd_min.size() == rows() && sd_max.size() == rows() && sigma.size() == rows());
  if (needs_reference())
    capture_reference(context);
  // A selection of a few rows of a large full task is evaluated row by row where the type can.
  if (!is_selection_ || !evaluate_selected(context, selected_, sigma, A)) {
    evaluate(context, full_sigma_, full_jacobian_);
    if (is_selection_) {
      for (Eigen::Index i = 0; i < selected_.size(); ++i) {
        A.row(i) = full_jacobian_.row(selected_(i));
        sigma(i) = full_sigma_(selected_(i));
      }
    } else {
      // Coefficient-based: these products are far too small for the blocked GEMM kernel.
      A.noalias() = subspace_.lazyProduct(full_jacobian_);
      sigma.noalias() = subspace_.lazyProduct(full_sigma_);
    }
  }
  sd_min = gain_.cwiseProduct(sigma_min_ - sigma);
  sd_max = gain_.cwiseProduct(sigma_max_ - sigma);
}

void Task::jacobian_pattern(const TaskStructureContext& context,
                            Eigen::Ref<JacobianPattern> pattern) const {
  (void)context;
  (void)pattern;
}

void Task::row_pattern(const JacobianPattern& full, Eigen::Ref<JacobianPattern> rows) const {
  rows.setConstant(false);
  for (Eigen::Index k = 0; k < subspace_.cols(); ++k) {
    for (Eigen::Index i = 0; i < subspace_.rows(); ++i) {
      if (subspace_(i, k) != 0.0)
        rows.row(i) = rows.row(i).array() || full.row(k).array();
    }
  }
}

}  // namespace hitask
