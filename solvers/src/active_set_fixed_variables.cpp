#include "active_set_fixed_variables.hpp"

#include <cmath>

namespace hitask::detail {

void FixedVariables::reserve(QpDims capacity) {
  reduced_.reserve(capacity);
  free_.reserve(static_cast<std::size_t>(capacity.variables));
  fixed_.reserve(static_cast<std::size_t>(capacity.variables));
  shift_.setZero(capacity.rows);
}

int FixedVariables::find(const QpProblem& p) {
  const int n = p.variables();
  const int m = p.rows();
  free_.clear();
  fixed_.clear();
  for (int j = 0; j < n; ++j) {
    if (p.lb()[j] == p.ub()[j])
      fixed_.push_back(j);
    else
      free_.push_back(j);
  }
  if (fixed_.empty() || free_.empty())
    return 0;
  const int r = static_cast<int>(free_.size());
  reduced_.resize({r, m});
  auto shift = shift_.head(m);
  shift.setZero();
  for (const int f : fixed_)
    shift += p.C().col(f) * p.lb()[f];
  for (int b = 0; b < r; ++b) {
    const int j = free_[static_cast<std::size_t>(b)];
    double g = p.g()[j];
    for (const int f : fixed_)
      g += p.H()(j, f) * p.lb()[f];
    reduced_.g()[b] = g;
    reduced_.lb()[b] = p.lb()[j];
    reduced_.ub()[b] = p.ub()[j];
    reduced_.C().col(b) = p.C().col(j);
    for (int a = 0; a < r; ++a)
      reduced_.H()(a, b) = p.H()(free_[static_cast<std::size_t>(a)], j);
  }
  // An infinite bound stays infinite; a finite one moves by the fixed part of its row.
  reduced_.lbC() = p.lbC() - shift;
  reduced_.ubC() = p.ubC() - shift;
  return static_cast<int>(fixed_.size());
}

void FixedVariables::expand(const QpProblem& p, const QpSolution& reduced, QpSolution& out) const {
  const int m = p.rows();
  out.resize(p.dims());
  out.active.resize(p.dims());
  for (std::size_t b = 0; b < free_.size(); ++b) {
    const int j = free_[b];
    out.x()[j] = reduced.x()[static_cast<int>(b)];
    out.bound_multipliers()[j] = reduced.bound_multipliers()[static_cast<int>(b)];
    out.active.set_bound(j, reduced.active.bound(static_cast<int>(b)));
  }
  for (const int f : fixed_) {
    out.x()[f] = p.lb()[f];
    out.active.set_bound(f, ActiveSide::equality);
  }
  out.row_multipliers() = reduced.row_multipliers();
  for (int i = 0; i < m; ++i)
    out.active.set_row(i, reduced.active.row(i));
  // The fixed variables' multipliers close their stationarity.
  for (const int f : fixed_) {
    const double sum =
        p.g()[f] + p.H().row(f).dot(out.x()) + p.C().col(f).dot(out.row_multipliers());
    out.bound_multipliers()[f] = -sum;
  }
  out.status = reduced.status;
  out.iterations = reduced.iterations;
  out.objective = p.objective(out.x());
}

}  // namespace hitask::detail
