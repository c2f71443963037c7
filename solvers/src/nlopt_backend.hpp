// The "nlopt_slsqp" and "nlopt_auglag" QP backends (private to hitask::solvers; reach them
// through make_backend).
//
// What they guarantee, and what they do not:
// - The QP is handed to NLopt as a general smooth problem: the objective with its analytic
//   gradient H x + g, the bounds natively (set_lower_bounds / set_upper_bounds), the rows as
//   vector constraints: the finite upper sides as one set C_i x - ubC_i <= 0, the finite lower
//   sides as another, lbC_i - C_i x <= 0, and the equality rows (lbC == ubC) as equality
//   constraints C_i x - b_i = 0. SLSQP takes all three natively; AUGLAG folds them into an
//   augmented Lagrangian and minimizes each subproblem with LD_LBFGS (bound constrained).
// - NLopt's return code is not trusted: the returned point is checked against the constraints
//   and the estimated KKT conditions (see nlopt_backend.cpp, judge()).
// - NLopt returns no multipliers. The ones reported are *estimates*: least squares on the
//   stationarity condition H x + g + C'y + z = 0 over the rows and bounds that are active at x
//   (within active_distance_tolerance), with multipliers of the wrong sign dropped and the
//   fit repeated. They are good enough for KKT residuals and an ActiveSet, not for sensitivity
//   analysis.
// - Each solve allocates (NLopt's optimizer object, its internal work arrays, the least-squares
//   factorization): the no-allocation guarantee is the in-house backend's only. solve() never
//   throws (NLopt's exceptions, e.g. nlopt::roundoff_limited and nlopt::forced_stop, are caught)
//   and never returns NaN.
// - Warm start: the previous point when the dimensions match (SLSQP and LBFGS are primal
//   methods); the ActiveSet warm start is ignored.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "backend_factories.hpp"
#include "hitask/core/qp_backend.hpp"

namespace hitask::detail {

class NloptBackend final : public QpBackend {
 public:
  explicit NloptBackend(NloptAlgorithm algorithm) : algorithm_(algorithm) {}

  std::string_view name() const noexcept override;
  void setup(QpDims capacity, const QpOptions& options) override;
  QpStatus solve(const QpProblem& problem, QpSolution& solution,
                 const ActiveSet* warm_start = nullptr) noexcept override;
  QpDims capacity() const noexcept override { return capacity_; }

  /// One set of vector constraints handed to NLopt (public for the C callbacks).
  struct ConstraintSet {
    const QpProblem* problem = nullptr;
    std::vector<int> rows;  // row indices
    int kind = 0;           // 0: C x - ubC <= 0, 1: lbC - C x <= 0, 2: C x - lbC = 0
    /// > 0: equality rows sit in the one-sided sets as the band b -+ relax (used when there are
    /// more equality rows than free variables, which SLSQP refuses even when consistent).
    double relax = 0.0;
  };

 private:
  QpStatus solve_unguarded(const QpProblem& problem, QpSolution& solution);
  void estimate_multipliers(const QpProblem& problem, QpSolution& solution);

  NloptAlgorithm algorithm_;
  QpDims capacity_;
  QpOptions options_;
  ConstraintSet upper_, lower_, equal_;
  std::vector<double> x_, lb_, ub_, tol_;
  Eigen::VectorXd Cx_;  // variables() + rows(): C x, and the workspace of finish_solution
  Eigen::VectorXd grad_, start_;
  // Multiplier estimation: the active constraints' columns and their bookkeeping.
  Eigen::MatrixXd active_columns_;
  std::vector<int> active_index_;  // >= 0: row, < 0: bound -(j + 1)
  std::vector<int> active_sign_;   // +1: multiplier >= 0, -1: <= 0, 0: free
  QpDims last_dims_{-1, -1};
};

}  // namespace hitask::detail
