// The solution judgement of the in-house solver: the multipliers and residuals of an iterate,
// taken from the problem's own data, and the status they earn. It never trusts the iteration:
// a point is `solved` only if the original rows, bounds and stationarity say so.
#pragma once

#include <Eigen/Core>

#include "active_set_dual.hpp"
#include "active_set_least_distance.hpp"
#include "hitask/core/qp_options.hpp"
#include "hitask/core/qp_problem.hpp"
#include "hitask/core/qp_solution.hpp"
#include "hitask/solvers/active_set_settings.hpp"

namespace hitask::detail {

class SolutionJudgement {
 public:
  void setup(QpDims capacity, const QpOptions& options, const ActiveSetSettings& settings);

  /// s gets x (the first n entries of `x`), the working set and its multipliers (row ones
  /// unscaled), the objective and the residuals of that point.
  void fill(const QpProblem& p, const LeastDistanceForm& form, const DualActiveSet& dual,
            const Eigen::VectorXd& x, QpSolution& s, int iterations);
  /// The status of the filled s: solved within the tolerances, solved_inaccurate within
  /// inaccurate_factor of them, else numerical_error (`converged`) or iteration_limit. x is
  /// first projected onto [lb, ub] (and judged there) if rounding left it outside.
  void judge(const QpProblem& p, const LeastDistanceForm& form, QpSolution& s, bool converged);
  /// True if x (inside [lb, ub]) meets every row of p to the primal tolerance (relative to the
  /// row's norm, as the status is judged) or to the rounding of C(i, :) x itself, whichever is
  /// larger: an infeasibility smaller than that rounding cannot be told from none.
  bool satisfies_constraints(const QpProblem& p, const LeastDistanceForm& form,
                             Eigen::Ref<const Eigen::VectorXd> x);

  /// A failed verdict: the status, and x projected onto [lb, ub] (the safe answer).
  static void fail(const QpProblem& p, QpSolution& s, QpStatus status);

 private:
  // Violation of row i of p by its scaled value v (scaled C(i, :) x), in the row's scaled units.
  static double scaled_row_violation(const QpProblem& p, const LeastDistanceForm& form, int i,
                                     double v);
  // Objective and residuals of s.x() with the multipliers in s; `values` holds the scaled C x
  // of s.x() followed by s.x() itself.
  void residuals(const QpProblem& p, const LeastDistanceForm& form, QpSolution& s,
                 const double* values);
  void project_and_recheck(const QpProblem& p, const LeastDistanceForm& form, QpSolution& s);

  double primal_tolerance_ = 0.0;
  double dual_tolerance_ = 0.0;
  double inaccurate_factor_ = 0.0;
  double row_rounding_ = 0.0;
  Eigen::VectorXd row_values_;     // scaled C x, then x, of a projected x
  Eigen::VectorXd row_magnitude_;  // sum_j |C_ij x_j| per row (satisfies_constraints())
  // Largest violation relative to max(1, |C(i, :)|) (rows) or absolute (bounds).
  double scaled_primal_residual_ = 0.0;
  bool inside_bounds_ = false;  // the last residuals() found x in [lb, ub]
  // fill(): the largest multiplier of the wrong sign for its member's side, and whether any
  // member is a row (else C'y is zero).
  double multiplier_sign_error_ = 0.0;
  bool any_row_multiplier_ = false;
};

}  // namespace hitask::detail
