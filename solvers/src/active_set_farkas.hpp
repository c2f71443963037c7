// Copyright (c) hitask contributors. BSD-3-Clause.
// A proof of infeasibility in the QP's own units. Weights y of the general rows give, for every
// feasible x, two enclosures of the same number y' C x:
//
//   rows:  sum_i min(y_i lbC_i, y_i ubC_i)  <=  y' C x  <=  sum_i max(y_i lbC_i, y_i ubC_i)
//   box:   min over [lb, ub] of w' x        <=  y' C x  <=  max over [lb, ub] of w' x,  w = C' y
//
// If the two intervals are disjoint, no feasible x exists. Each sum is enclosed with a bound on
// its rounding, so a problem that is feasible up to the rounding of C x is never "proven"
// infeasible, however large or small its entries are. The bound members of a ray need no weight:
// the box term takes the best one for every variable. A ray that touches a variable with an
// infinite bound cannot be checked this way (its w_j is zero only up to rounding).
#pragma once

#include <Eigen/Core>

#include "hitask/core/qp_problem.hpp"

namespace hitask::detail {

enum class FarkasResult { proven, not_proven, undecidable };

/// Checks weights y (p.rows() entries) as a certificate that p has no feasible point.
FarkasResult check_farkas(const QpProblem& p, const double* y);

}  // namespace hitask::detail
