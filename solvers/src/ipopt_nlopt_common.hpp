// Helpers shared by the Ipopt and NLopt adapters (private to hitask::solvers): the active set
// read off a finished point, and the residual bookkeeping every solution gets.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "hitask/core/qp_check.hpp"
#include "hitask/core/qp_options.hpp"
#include "hitask/core/qp_problem.hpp"
#include "hitask/core/qp_solution.hpp"

namespace hitask::detail {

/// Distance below which a row or bound counts as active in the ActiveSet reported by the
/// library backends: 1e3 * primal_tolerance, relative to the problem scale (1 + largest entry,
/// see KktResiduals::scale), but never below 1e-9. Interior-point iterates (Ipopt) sit at
/// distance ~ mu / multiplier from their active constraints, NLopt's iterates satisfy active
/// constraints only approximately; both are far inside this band.
inline double active_distance_tolerance(const QpOptions& options, double scale) {
  return std::max(1e3 * options.primal_tolerance * scale, 1e-9);
}

/// Side of a two-sided constraint lo <= v <= hi with multiplier `mult` (> 0 at the upper side).
/// A side is active when v is within `tol` of it; when both are (a narrow band), the
/// multiplier's sign decides. Equal bounds give `equality`.
inline ActiveSide classify_side(double v, double lo, double hi, double mult, double tol) {
  if (lo == hi)
    return ActiveSide::equality;
  const bool at_lower = std::isfinite(lo) && v - lo <= tol;
  const bool at_upper = std::isfinite(hi) && hi - v <= tol;
  if (at_lower && at_upper)
    return mult >= 0.0 ? ActiveSide::upper : ActiveSide::lower;
  if (at_lower)
    return ActiveSide::lower;
  if (at_upper)
    return ActiveSide::upper;
  return ActiveSide::inactive;
}

/// Fills solution.active from x and the multipliers already stored in `solution`, and the
/// objective and residual fields, in either form. `work` is workspace of at least
/// problem.variables() + problem.rows() entries. Returns the residuals. No allocation.
inline KktResiduals finish_solution(const QpProblem& problem, const QpOptions& options,
                                    QpSolution& solution, Eigen::Ref<Eigen::VectorXd> work) {
  const int n = problem.variables();
  const int m = problem.rows();
  const auto x = solution.x();
  const KktResiduals r = kkt_residuals(problem, x, solution.row_multipliers(),
                                       solution.bound_multipliers(), work.head(n + m));
  const double tol = active_distance_tolerance(options, r.scale);
  auto Cx = work.head(m);
  problem.multiply_C(x, Cx);
  for (int i = 0; i < m; ++i) {
    solution.active.set_row(i, classify_side(Cx(i), problem.lbC()(i), problem.ubC()(i),
                                             solution.row_multipliers()(i), tol));
  }
  for (int j = 0; j < n; ++j) {
    solution.active.set_bound(j, classify_side(x(j), problem.lb()(j), problem.ub()(j),
                                               solution.bound_multipliers()(j), tol));
  }
  solution.objective = problem.objective(x);
  solution.primal_residual = r.primal;
  solution.dual_residual = r.stationarity;
  return r;
}

/// The statuses that are not `solved` must not hand out a point outside the box, and no status
/// may hand out NaN. Zeroes non-finite multipliers. No allocation.
inline void sanitize_failed_point(const QpProblem& problem, QpSolution& solution) {
  project_onto_bounds(problem, solution.x());
  for (int i = 0; i < problem.rows(); ++i) {
    if (!std::isfinite(solution.row_multipliers()(i)))
      solution.row_multipliers()(i) = 0.0;
  }
  for (int j = 0; j < problem.variables(); ++j) {
    if (!std::isfinite(solution.bound_multipliers()(j)))
      solution.bound_multipliers()(j) = 0.0;
  }
}

/// What solve() does when the library threw (std::bad_alloc and the like): a finite point in
/// the bounds, status numerical_error. Never throws.
inline QpStatus fail_after_exception(const QpProblem& problem, QpSolution& solution) noexcept {
  try {
    if (solution.capacity().holds(problem.dims())) {
      solution.resize(problem.dims());
      sanitize_failed_point(problem, solution);
    }
  } catch (...) {
  }
  solution.status = QpStatus::numerical_error;
  return solution.status;
}

/// The checks every solve starts with: the problem must fit the solution's capacity, be in a
/// form the backend takes (the sparse one only if `takes_sparse`), fit the backend's capacity
/// and (if options.validate_problem) be well formed. On failure the solution is reset (x = 0),
/// its status set to invalid_problem with the defect, and false returned. No allocation.
inline bool accept_problem(const QpProblem& problem, QpDims capacity, const QpOptions& options,
                           QpSolution& solution, bool takes_sparse) {
  if (!solution.capacity().holds(problem.dims())) {
    solution.reset();
    solution.status = QpStatus::invalid_problem;
    solution.defect = ProblemDefect{DefectKind::dims_exceed_capacity, -1, -1};
    return false;
  }
  solution.resize(problem.dims());
  solution.reset();
  ProblemDefect defect;
  if (!takes_sparse && problem.is_sparse()) {
    defect = dense_form_defect(problem);  // refused before anything reads H or C
  } else if (!capacity.holds(problem.dims())) {
    defect = ProblemDefect{DefectKind::dims_exceed_capacity, -1, -1};
  } else if (options.validate_problem) {
    defect = find_defect(problem);
  }
  if (defect) {
    solution.status = QpStatus::invalid_problem;
    solution.defect = defect;
    return false;
  }
  return true;
}

/// True if every variable is fixed (lb == ub), including the empty problem: nothing is left to
/// optimize and both libraries refuse such problems.
inline bool all_variables_fixed(const QpProblem& problem) {
  for (int j = 0; j < problem.variables(); ++j) {
    if (problem.lb()(j) != problem.ub()(j))
      return false;
  }
  return true;
}

/// Solves a problem whose variables are all fixed, in either form: x = lb, y = 0,
/// z = -(H x + g); solved if the rows hold within primal_tolerance (absolute), infeasible
/// otherwise. `work` as for finish_solution. No allocation.
inline QpStatus solve_all_fixed(const QpProblem& problem, const QpOptions& options,
                                QpSolution& solution, Eigen::Ref<Eigen::VectorXd> work) {
  solution.x() = problem.lb();
  solution.row_multipliers().setZero();
  problem.multiply_H(solution.x(), solution.bound_multipliers());
  solution.bound_multipliers() = -solution.bound_multipliers() - problem.g();
  solution.iterations = 0;
  const KktResiduals r = finish_solution(problem, options, solution, work);
  solution.status = r.primal <= options.primal_tolerance ? QpStatus::solved : QpStatus::infeasible;
  return solution.status;
}

}  // namespace hitask::detail
