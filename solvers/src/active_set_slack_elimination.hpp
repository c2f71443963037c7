// Elimination of equality slacks: a free variable s_e that appears in exactly one row i, an
// equality c_r . x_r + c s_e = b, and in H only on its own diagonal h, is a function of the
// other variables, s_e = (b - c_r . x_r) / c. Substituting it leaves a smaller QP in x_r with
//
//   H_r = H_rr + sum_e (h / c^2) c_r c_r',   g_r = g_r - sum_e (h b / c^2 + g_e / c) c_r,
//
// without row i, whose KKT points map one to one onto those of the original: s_e from the line
// above, y_i = -(h s_e + g_e) / c from s_e's stationarity, s_e's bound multiplier 0. The paper's
// levels are of this shape (w = [qd; s], H = diag(rho I, I), the equality tasks' rows
// a qd - s = sd), and eliminating their slacks halves the working set of a joint task. Only
// rows with at most one other variable are eliminated, and only when H is diagonal, so that H_r
// stays diagonal: a dense row (a Cartesian task's) would trade the diagonal least-distance form
// for a dense one and cost more than the smaller working set saves.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "hitask/core/active_set.hpp"
#include "hitask/core/qp_problem.hpp"
#include "hitask/core/qp_solution.hpp"

namespace hitask::detail {

class SlackElimination {
 public:
  void reserve(QpDims capacity);

  /// True if p's H equals, entry by entry, the one the last find() scanned.
  bool same_hessian(const QpProblem& p) const;
  /// Changes whenever find() takes a new H (so a caller can tell the copy is still the one it
  /// compared with).
  int hessian_version() const { return hessian_version_; }
  /// Finds the slacks of p that can be eliminated and returns their count. With
  /// `same_hessian` (the result of same_hessian(p)) H's columns are not scanned again.
  int find(const QpProblem& p, bool same_hessian);
  /// The reduced QP of the slacks found last (call find() first).
  const QpProblem& reduce(const QpProblem& p);
  /// The warm start of p restricted to the reduced QP's rows and variables.
  const ActiveSet& reduce_warm_start(const ActiveSet& full);
  /// Expands a solution of the reduced QP into one of p: x with the slacks, the eliminated
  /// rows' multipliers and `equality` sides, status, iterations and residuals (the primal one
  /// including the eliminated rows), the objective of p.
  void expand(const QpProblem& p, const QpSolution& reduced, QpSolution& full) const;

 private:
  // The row of p that free variable j is an eliminable slack of, or -1: j appears in that row
  // only, the row is an equality, and holds at most one other variable.
  // other_column: the row's other variable, or -1 if the row holds j alone. A rejection
  // leaves a witness for j.
  int equality_row_of(const QpProblem& p, int j, int& other_column);
  // True if j's witness still proves it is no eliminable slack: two or three entries looked up
  // instead of scanning its column and row (a control loop's QPs keep their structure).
  bool still_rejected(const QpProblem& p, int j) const;
  // True if the last find() result holds for p as it is: the same variables free, each slack's
  // column equal to the copy taken then, its row still a finite equality with zeros off the
  // slack and its other variable, each other free variable still rejected by its witness.
  // The caller has checked that H is the same.
  bool same_pattern(const QpProblem& p) const;
  // Copies the slacks' columns and the free variables for same_pattern().
  void keep_pattern(const QpProblem& p);

  // Why a free variable was no slack last time, by the entries that showed it: in two rows
  // (C(row, j), C(a, j) nonzero), in a row that is no finite equality, or in a row with two
  // other variables (C(row, a), C(row, b) nonzero).
  struct Witness {
    enum Kind : std::uint8_t { none, two_rows, not_an_equality, dense_row };
    Kind kind = none;
    int row = -1;
    int a = -1;
    int b = -1;
  };
  std::vector<Witness> witness_;
  // The last result with slacks, for same_pattern(): its dims, which variables were free, and
  // the slacks' columns (column of slacks_[e] at e * rows).
  bool pattern_valid_ = false;
  QpDims pattern_dims_{-1, -1};
  std::vector<std::uint8_t> was_free_;
  std::vector<double> slack_columns_;
  // Per slack (in the order of slacks_), taken with the pattern, which fixes both (same H, same
  // slack columns): 1 / c, and h / c^2, so that reducing and expanding multiply.
  std::vector<double> inverse_coefficient_;
  std::vector<double> weight_;
  QpDims witness_dims_{-1, -1};

  // The H last scanned and whether it is diagonal (only then are slacks eliminated: the
  // reduced H stays diagonal too).
  Eigen::VectorXd hessian_;  // packed column by column
  int hessian_size_ = -1;
  int hessian_version_ = 0;
  bool hessian_diagonal_ = false;
  // Per variable: the row it is the slack of, or -1. Per row: 1 if eliminated.
  std::vector<int> slack_row_;
  std::vector<int> other_variable_;  // per slack: its row's other variable or -1
  std::vector<int> reduced_index_;   // per kept variable: its index in the reduced QP
  std::vector<std::uint8_t> row_eliminated_;
  // Kept variables and rows of p, in order (reduced index -> original index), and the
  // eliminated slacks.
  std::vector<int> kept_variables_;
  std::vector<int> kept_rows_;
  std::vector<int> slacks_;
  QpProblem reduced_;
  ActiveSet warm_;
  // The objective's constant: the sum over the slacks of 1/2 h b^2 / c^2 + g_e b / c.
  double constant_ = 0.0;
};

}  // namespace hitask::detail
