// The retry policy for narrowed bands. A solve first treats bands narrower than
// ActiveSetSettings::narrow_band primal tolerances as equalities at their midpoints; those
// restrict the feasible set, so a verdict short of `solved` is only given for the problem's own
// bands: the solve runs again two-sided, and a usable first answer is kept unless the retry is
// solved (docs/solvers.md, "Narrow bands").
#pragma once

#include "hitask/core/active_set.hpp"
#include "hitask/core/qp_problem.hpp"
#include "hitask/core/qp_solution.hpp"

namespace hitask::detail {

class NarrowBandRetry {
 public:
  void reserve(QpDims capacity);
  /// Before the retry: keeps s if it is usable and returns the retry's warm start (made from
  /// s, else `warm`).
  const ActiveSet* begin(const QpProblem& p, const QpSolution& s, const ActiveSet* warm);
  /// After the retry: the kept first answer back into s unless the retry solved.
  void finish(const QpProblem& p, QpSolution& s) const;

 private:
  // The retry's warm start from a usable midpoint answer: its working set, each midpoint
  // equality on the band edge its multiplier pushes against (a two-sided band would drop an
  // `equality` guess, and adding those rows back one by one costs an iteration each).
  void start_from_multipliers(const QpProblem& p, const QpSolution& s);

  bool kept_ = false;
  QpSolution first_;
  ActiveSet start_;
};

}  // namespace hitask::detail
