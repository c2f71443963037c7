// Options shared by every QP backend.
#pragma once

namespace hitask {

struct QpOptions {
  /// Cap on iterations per solve (active-set changes for the in-house solver, the library's own
  /// iterations for Ipopt and NLopt). Range >= 1.
  int max_iterations = 1000;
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

  /// Throws InvalidArgument naming the first field that is out of range.
  void validate() const;
};

}  // namespace hitask
