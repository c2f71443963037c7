#include "active_set_retry.hpp"

namespace hitask::detail {

namespace {
// Copies the solution's entries for `dims` (no allocation: both hold at least dims).
void copy_solution(const QpSolution& from, QpSolution& to, QpDims dims) {
  to.resize(dims);
  to.x() = from.x();
  to.row_multipliers() = from.row_multipliers();
  to.bound_multipliers() = from.bound_multipliers();
  to.active.assign(from.active);
  to.status = from.status;
  to.iterations = from.iterations;
  to.objective = from.objective;
  to.primal_residual = from.primal_residual;
  to.dual_residual = from.dual_residual;
}
}  // namespace

void NarrowBandRetry::reserve(QpDims capacity) {
  first_.reserve(capacity);
  start_.reserve(capacity);
}

const ActiveSet* NarrowBandRetry::begin(const QpProblem& p, const QpSolution& s,
                                        const ActiveSet* warm) {
  kept_ = is_usable(s.status);
  if (!kept_)
    return warm;
  copy_solution(s, first_, p.dims());
  start_from_multipliers(p, s);
  return &start_;
}

void NarrowBandRetry::finish(const QpProblem& p, QpSolution& s) const {
  if (kept_ && s.status != QpStatus::solved)
    copy_solution(first_, s, p.dims());
}

void NarrowBandRetry::start_from_multipliers(const QpProblem& p, const QpSolution& s) {
  start_.assign(s.active);
  const auto side_of = [](double multiplier) {
    return multiplier > 0.0   ? ActiveSide::upper
           : multiplier < 0.0 ? ActiveSide::lower
                              : ActiveSide::inactive;
  };
  for (int i = 0; i < p.rows(); ++i) {
    if (start_.row(i) == ActiveSide::equality && p.lbC()(i) < p.ubC()(i))
      start_.set_row(i, side_of(s.row_multipliers()(i)));
  }
  for (int j = 0; j < p.variables(); ++j) {
    if (start_.bound(j) == ActiveSide::equality && p.lb()(j) < p.ub()(j))
      start_.set_bound(j, side_of(s.bound_multipliers()(j)));
  }
}

}  // namespace hitask::detail
