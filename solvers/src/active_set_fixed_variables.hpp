// Fixed variables taken out of a QP: x_j with lb_j == ub_j is a constant, so it leaves H, g and
// C, and its part of each row moves into the row's bounds:
//
//   H_r = H_rr,   g_r = g_r + H_rf x_f,   lbC_r = lbC - C_f x_f,   ubC_r = ubC - C_f x_f.
//
// A row nearly parallel to a fixed variable's bound (a row of norm 6e8 that is mostly that
// variable) becomes an ordinary row of the others. The KKT points map back one to one: x_f the
// fixed values, the rows' and free bounds' multipliers those of the smaller QP, and
// z_f = -(H_f. x + g_f + C_f' y) from the fixed variables' stationarity.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hitask/core/qp_problem.hpp"
#include "hitask/core/qp_solution.hpp"

namespace hitask::detail {

class FixedVariables {
 public:
  void reserve(QpDims capacity);
  /// The number of fixed variables of p (lb == ub), found and taken out; the smaller QP is
  /// then reduced(). 0 if there is none, or if every variable is fixed (nothing left to solve).
  int find(const QpProblem& p);
  const QpProblem& reduced() const { return reduced_; }
  /// A solution of reduced() as one of p: x, multipliers, the active set (fixed variables at
  /// `equality`), status and iterations; the objective of p.
  void expand(const QpProblem& p, const QpSolution& reduced, QpSolution& out) const;

 private:
  QpProblem reduced_;
  std::vector<int> free_;   // the free variables, in order
  std::vector<int> fixed_;  // the fixed ones
  Eigen::VectorXd shift_;   // C_f x_f per row
};

}  // namespace hitask::detail
