// The result of one solve, preallocated like the problem.
#pragma once

#include <Eigen/Core>

#include "hitask/core/active_set.hpp"
#include "hitask/core/qp_check.hpp"
#include "hitask/core/qp_status.hpp"

namespace hitask {

/// Multiplier convention, the same for every backend: with y for the rows and z for the bounds,
///
///   H x + g + C'y + z = 0,
///
/// y(i) > 0 only where row i is at its upper bound, y(i) < 0 only where it is at its lower bound
/// (likewise z for the bounds on x), zero where inactive.
class QpSolution {
 public:
  using VectorView = Eigen::VectorBlock<Eigen::VectorXd>;
  using ConstVectorView = Eigen::VectorBlock<const Eigen::VectorXd>;

  QpSolution() = default;
  explicit QpSolution(QpDims capacity) { reserve(capacity); }

  /// Allocates for `capacity`; dims() = capacity, x = 0, multipliers 0, status not_run.
  void reserve(QpDims capacity);
  /// Changes the active size without allocating (throws InvalidArgument beyond capacity).
  void resize(QpDims dims);
  /// Resets to x = 0, multipliers 0, everything inactive, status not_run (no allocation).
  void reset();
  /// Resets as reset() does, then status invalid_problem with `defect`: what a backend returns
  /// for a problem it refuses (no allocation).
  void reject(ProblemDefect problem_defect);

  QpDims dims() const { return dims_; }
  QpDims capacity() const { return capacity_; }

  VectorView x() { return x_.head(dims_.variables); }
  ConstVectorView x() const { return x_.head(dims_.variables); }
  VectorView row_multipliers() { return y_.head(dims_.rows); }
  ConstVectorView row_multipliers() const { return y_.head(dims_.rows); }
  VectorView bound_multipliers() { return z_.head(dims_.variables); }
  ConstVectorView bound_multipliers() const { return z_.head(dims_.variables); }

  ActiveSet active;
  QpStatus status = QpStatus::not_run;
  /// Backend iterations (active-set changes for the in-house solver).
  int iterations = 0;
  /// 1/2 x'Hx + g'x at x.
  double objective = 0.0;
  /// Largest violation of a row or bound at x (absolute).
  double primal_residual = 0.0;
  /// Largest entry of |Hx + g + C'y + z| (absolute).
  double dual_residual = 0.0;
  /// Set when status == invalid_problem: what is wrong with the input and where.
  ProblemDefect defect;

 private:
  QpDims dims_;
  QpDims capacity_;
  Eigen::VectorXd x_;
  Eigen::VectorXd y_;
  Eigen::VectorXd z_;
};

}  // namespace hitask
