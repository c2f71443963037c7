// Equilibration of a badly scaled QP: x = D x~, rows scaled by E, the objective by c, so that
// the rows and columns of [H C'; C 0] have entries of about one (Ruiz's iteration) and H and g
// are of about one too. Every factor is a power of two, so the scaled QP is the given one
// exactly, only in other units; its KKT points map back one to one:
//
//   x = D x~,   y = E y~ / c,   z = z~ / (c D).
//
// The in-house solver solves the scaled QP when the given one was not solved (a retry), so a
// well-scaled problem never pays for it.
#pragma once

#include <Eigen/Core>

#include "hitask/core/qp_problem.hpp"
#include "hitask/core/qp_solution.hpp"

namespace hitask::detail {

class Equilibration {
 public:
  void reserve(QpDims capacity);
  /// Scales p in `iterations` Ruiz passes. False if the scaled QP would not be p in other units
  /// (a finite bound or entry overflows) or would be p itself (every factor one): then there is
  /// nothing to retry. No allocation within the reserved capacity.
  bool scale(const QpProblem& p, int iterations);
  /// The feasibility QP of p's constraints in the units of its box: min |y|^2 / 2 over
  /// x = D y, each D_j the power of two nearest the larger finite bound of x_j (at least 1),
  /// each row then divided by its largest entry (rounded to a power of two). A variable of
  /// 1e33 meeting rows of 1e33 beside others of about one is then a problem of about one.
  /// False if the scaling would overflow.
  bool scale_box(const QpProblem& p);
  /// The QP of the last successful scale() or scale_box().
  const QpProblem& scaled() const { return scaled_; }
  /// x = D y for a point y of the scaled QP, into `x` (size p.variables()).
  void unscale_point(const Eigen::Ref<const Eigen::VectorXd>& y,
                     Eigen::Ref<Eigen::VectorXd> x) const;
  /// The solution of scaled() as one of p: x, multipliers, active set, status, iterations,
  /// the objective of p and its residuals (absolute, in p's units).
  void unscale(const QpProblem& p, const QpSolution& scaled, QpSolution& out) const;

 private:
  QpProblem scaled_;
  Eigen::VectorXd column_;  // D
  Eigen::VectorXd row_;     // E
  Eigen::VectorXd norm_;    // per-pass norms, columns then rows
  double cost_ = 1.0;       // c
};

}  // namespace hitask::detail
