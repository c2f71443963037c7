// Options shared by every QP backend. A backend's own settings are its own (the in-house
// solver's: hitask/solvers/active_set_settings.hpp).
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
  /// Check every problem for NaN, infinity, crossed bounds and asymmetric H before solving
  /// (no allocation). Turning it off saves time on trusted input.
  bool validate_problem = true;

  /// The cap for a problem of size `dims`: max_iterations if set, else
  /// max(at_least, iterations_per_size (n + m)), within the range of int.
  int iteration_cap(QpDims dims, int at_least = 1) const;

  /// Throws InvalidArgument naming the first field that is out of range.
  void validate() const;
};

}  // namespace hitask
