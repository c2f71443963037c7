// The solution judgement of the in-house solver: the multipliers and residuals of an iterate,
// taken from the problem's own data, and the status they earn. It never trusts the iteration:
// a point is `solved` only if the original rows, bounds and stationarity say so.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "active_set_dual.hpp"
#include "active_set_kernels.hpp"
#include "active_set_least_distance.hpp"
#include "hitask/core/numeric.hpp"
#include "hitask/core/qp_check.hpp"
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

// Defined here so that the solve path compiles to one piece with the solver's steps.
inline void SolutionJudgement::setup(QpDims capacity, const QpOptions& options,
                                     const ActiveSetSettings& settings) {
  primal_tolerance_ = options.primal_tolerance;
  dual_tolerance_ = options.dual_tolerance;
  inaccurate_factor_ = settings.inaccurate_factor;
  row_rounding_ = settings.row_rounding;
  row_values_.setZero(capacity.rows + capacity.variables);
  row_magnitude_.setZero(capacity.rows);
}

inline void SolutionJudgement::fail(const QpProblem& p, QpSolution& s, QpStatus status) {
  s.status = status;
  project_onto_bounds(p, s.x());
}

inline double SolutionJudgement::scaled_row_violation(const QpProblem& p,
                                                      const LeastDistanceForm& form, int i,
                                                      double v) {
  const double scale = form.row_scale(i);
  return std::max(scale * p.lbC()(i) - v, v - scale * p.ubC()(i));
}

inline bool SolutionJudgement::satisfies_constraints(const QpProblem& p,
                                                     const LeastDistanceForm& form,
                                                     Eigen::Ref<const Eigen::VectorXd> xs) {
  const int m = p.rows();
  const int n = p.variables();
  const auto C = p.C();
  double* magnitude = row_magnitude_.data();  // sum_j |C_ij x_j|
  for (int i = 0; i < m; ++i)
    magnitude[i] = 0.0;
  for (int j = 0; j < n; ++j) {
    const double xj = std::abs(xs[j]);
    for (int i = 0; i < m; ++i)
      magnitude[i] += std::abs(C(i, j)) * xj;
  }
  form.row_products(xs.data(), row_values_.data());  // scaled C x
  const double rounding = row_rounding_ * (n + 1) * std::numeric_limits<double>::epsilon();
  for (int i = 0; i < m; ++i) {
    const double violation = scaled_row_violation(p, form, i, row_values_[i]);
    const double allowed = std::max(primal_tolerance_, rounding * form.row_scale(i) * magnitude[i]);
    if (!(violation <= allowed))
      return false;
  }
  return true;
}

inline void SolutionJudgement::fill(const QpProblem& p, const LeastDistanceForm& form,
                                    const DualActiveSet& dual, const Eigen::VectorXd& x,
                                    QpSolution& s, int iterations) {
  const int n = p.variables();
  const int m = p.rows();
  s.iterations = iterations;
  s.x() = x.head(n);
  auto y = s.row_multipliers();
  auto z = s.bound_multipliers();
  y.setZero();
  z.setZero();
  // The members' sign errors are taken here, in the one pass over them; residuals() reports them.
  multiplier_sign_error_ = 0.0;
  any_row_multiplier_ = false;
  for (int q = 0; q < dual.size(); ++q) {
    const int k = dual.constraint(q);
    const double mult = dual.multiplier(q);
    if (k < m) {
      y[k] = mult * form.row_scale(k);  // the dual works on the scaled row
      any_row_multiplier_ = true;
    } else {
      z[k - m] = mult;
    }
    if (dual.side(q) == Side::upper)
      multiplier_sign_error_ = std::max(multiplier_sign_error_, -mult);
    if (dual.side(q) == Side::lower)
      multiplier_sign_error_ = std::max(multiplier_sign_error_, mult);
  }
  dual.export_to(s.active, m);
  residuals(p, form, s, dual.values());
}

// Stationarity Hx + g + C'y + z, the multipliers' signs (taken by fill()), and the violations
// of C x and x against the problem's own bounds, absolute (reported) and relative to
// max(1, |C(i, :)|) (judged). One pass over the variables does everything per variable (the
// loops are a few entries long, so their set-up is what a separate pass costs).
inline void SolutionJudgement::residuals(const QpProblem& p, const LeastDistanceForm& form,
                                         QpSolution& s, const double* values) {
  const int n = p.variables();
  const int m = p.rows();
  const auto H = p.H();
  const auto C = p.C();
  const double* xs = s.x().data();
  const double* g = p.g().data();
  const double* lb = p.lb().data();
  const double* ub = p.ub().data();
  const double* y = s.row_multipliers().data();
  const double* z = s.bound_multipliers().data();
  const bool any_row = any_row_multiplier_;
  const bool diagonal = form.diagonal();
  double objective = 0.0;
  double stationarity = 0.0;
  double primal = 0.0;  // the bounds' violations count the same absolute and scaled
  for (int j = 0; j < n; ++j) {
    const double hx = diagonal ? H(j, j) * xs[j] : dot(&H.coeffRef(0, j), xs, n);
    objective += xs[j] * (0.5 * hx + g[j]);
    // C'y by C's contiguous columns: y is zero off the working set.
    double r = hx + (g[j] + z[j]);
    if (any_row)
      r += dot(&C.coeffRef(0, j), y, m);
    stationarity = std::max(stationarity, std::abs(r));
    primal = std::max({primal, lb[j] - values[m + j], values[m + j] - ub[j]});
  }
  inside_bounds_ = !(primal > 0.0);  // so far only the bounds: x needs no projection
  double primal_scaled = primal;
  for (int i = 0; i < m; ++i) {
    // In the row's scaled units; unscaled (one division) only where the row is violated.
    const double violation = scaled_row_violation(p, form, i, values[i]);
    if (violation > 0.0) {
      primal = std::max(primal, violation / form.row_scale(i));
      primal_scaled = std::max(primal_scaled, violation);
    }
  }
  s.objective = objective;
  s.primal_residual = primal;
  scaled_primal_residual_ = primal_scaled;
  s.dual_residual = std::max(stationarity, multiplier_sign_error_);
}

// A bound on x that is not in the working set is only held to the primal tolerance, so x can
// leave [lb, ub] by rounding. QpStatus promises that the bounds hold for solved and
// solved_inaccurate: x is projected onto them and the residuals are taken again at the
// projected point (the multipliers are kept), so the status judges the x that is returned.
inline void SolutionJudgement::project_and_recheck(const QpProblem& p,
                                                   const LeastDistanceForm& form, QpSolution& s) {
  if (inside_bounds_)
    return;
  const int n = p.variables();
  const int m = p.rows();
  auto xs = s.x();
  bool moved = false;
  for (int j = 0; j < n; ++j) {
    const double clamped = std::clamp(xs[j], p.lb()(j), p.ub()(j));
    moved = moved || clamped != xs[j];
    xs[j] = clamped;
  }
  if (!moved)
    return;
  form.row_products(xs.data(), row_values_.data());  // scaled C x
  for (int j = 0; j < n; ++j)
    row_values_[m + j] = xs[j];
  residuals(p, form, s, row_values_.data());
}

inline void SolutionJudgement::judge(const QpProblem& p, const LeastDistanceForm& form,
                                     QpSolution& s, bool converged) {
  const bool finite = all_finite(s.x().data(), p.variables()) && std::isfinite(s.dual_residual) &&
                      std::isfinite(s.objective);
  if (!finite) {
    fail(p, s, QpStatus::numerical_error);
    return;
  }
  project_and_recheck(p, form, s);
  const double pt = primal_tolerance_;
  const double dt = dual_tolerance_;
  const double primal = scaled_primal_residual_;
  if (primal <= pt && s.dual_residual <= dt) {
    s.status = QpStatus::solved;
  } else if (primal <= inaccurate_factor_ * pt && s.dual_residual <= inaccurate_factor_ * dt) {
    s.status = QpStatus::solved_inaccurate;
  } else {
    fail(p, s, converged ? QpStatus::numerical_error : QpStatus::iteration_limit);
  }
}

}  // namespace hitask::detail
