// Options shared by every QP backend.
#pragma once

#include "hitask/core/qp_problem.hpp"

namespace hitask {

struct QpOptions {
  /// Cap on iterations per solve (active-set changes for the in-house solver, the library's own
  /// iterations for Ipopt and NLopt). 0, the default, is automatic: iterations_per_size (n + m)
  /// for a problem of n variables and m rows (at least a backend's own minimum), so that a
  /// large problem is not cut off by a cap sized for small ones. A value >= 1 is the cap as
  /// given, for every backend. Range >= 0.
  int max_iterations = 0;
  /// The automatic cap's multiple of n + m. Range >= 1.
  int iterations_per_size = 10;
  /// Largest accepted violation of a row or bound. > 0. Bounds on x: absolute. Rows: relative
  /// to the row's norm when that exceeds 1 (the in-house solver scales each row of C by
  /// max(1, |C_i|)), so a row with entries of 1e3 may miss by up to 1e3 times this.
  double primal_tolerance = 1e-9;
  /// Largest accepted stationarity residual and wrong-sign multiplier, absolute. > 0.
  double dual_tolerance = 1e-9;
  /// Proximal weight added to H for positive semi-definite problems (in-house solver):
  /// the problem is solved as a sequence of strongly convex ones, min f(x) + eps/2 |x - x_k|^2.
  /// > 0.
  double proximal_weight = 1e-5;
  /// Cap on proximal outer iterations (in-house solver). Range >= 1.
  int max_proximal_iterations = 200;
  /// Turns the anti-cycling rule off (in-house solver). For tests only; leave true.
  bool anti_cycling = true;
  /// Check every problem for NaN, infinity, crossed bounds and asymmetric H before solving
  /// (no allocation). Turning it off saves time on trusted input.
  bool validate_problem = true;
  /// Solve without the equality slacks (in-house solver): a free variable that appears in one
  /// equality row only and in H only on its diagonal, like the slacks of the paper's equality
  /// tasks, is a function of the other variables. It and its row leave the QP, which is solved
  /// smaller and expanded back; the answer is that of the whole QP, which is solved as given
  /// if the smaller one is not solved. See docs/solvers.md.
  bool eliminate_equality_slacks = true;

  /// The cap for a problem of size `dims`: max_iterations if set, else
  /// max(at_least, iterations_per_size (n + m)), within the range of int.
  int iteration_cap(QpDims dims, int at_least = 1) const;

  /// Throws InvalidArgument naming the first field that is out of range.
  void validate() const;
};

}  // namespace hitask
