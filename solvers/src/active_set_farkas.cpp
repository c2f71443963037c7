// Copyright (c) hitask contributors. BSD-3-Clause.
#include "active_set_farkas.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hitask::detail {

namespace {

// The standard bound on a rounded sum of k terms is k u |terms|; twice that covers the products
// and the final comparison as well.
constexpr double kRoundingSafety = 2.0;

// An enclosure [lo, hi] summed term by term; an infinite end is kept as a flag, so that the
// finite part stays exact and comparable.
struct Enclosure {
  double lo = 0.0;
  double hi = 0.0;
  double magnitude = 0.0;  // sum of |finite end points|, for the rounding of the sums
  bool lo_infinite = false;
  bool hi_infinite = false;

  void add(double a, double b) {
    const double l = std::min(a, b);
    const double h = std::max(a, b);
    if (std::isinf(l)) {
      lo_infinite = true;
    } else {
      lo += l;
      magnitude += std::abs(l);
    }
    if (std::isinf(h)) {
      hi_infinite = true;
    } else {
      hi += h;
      magnitude += std::abs(h);
    }
  }
};

// a * b with 0 * inf = 0: a weight of zero makes an infinite bound irrelevant.
double times(double a, double b) {
  return a == 0.0 || b == 0.0 ? 0.0 : a * b;
}

}  // namespace

FarkasResult check_farkas(const QpProblem& p, const double* y) {
  const int n = p.variables();
  const int m = p.rows();
  const double gamma =
      kRoundingSafety * static_cast<double>(m + n + 2) * std::numeric_limits<double>::epsilon();
  Enclosure rows;
  for (int i = 0; i < m; ++i) {
    if (y[i] != 0.0)
      rows.add(times(y[i], p.lbC()(i)), times(y[i], p.ubC()(i)));
  }
  Enclosure box;
  bool unbounded = false;
  for (int j = 0; j < n; ++j) {
    const double* c = p.C().col(j).data();
    double w = 0.0;
    double size = 0.0;
    for (int i = 0; i < m; ++i) {
      w += c[i] * y[i];
      size += std::abs(c[i] * y[i]);
    }
    if (size == 0.0)
      continue;
    // The exact w_j lies in [w - e, w + e]; the term's extremes are at the corners.
    const double e = gamma * size;
    const double lb = p.lb()(j);
    const double ub = p.ub()(j);
    if (std::isinf(lb) || std::isinf(ub)) {
      unbounded = true;
      continue;
    }
    const double a = (w - e) * lb;
    const double b = (w - e) * ub;
    const double c2 = (w + e) * lb;
    const double d = (w + e) * ub;
    box.add(std::min({a, b, c2, d}), std::max({a, b, c2, d}));
  }
  if (unbounded)
    return FarkasResult::undecidable;
  const double margin = gamma * (rows.magnitude + box.magnitude);
  const bool below = !rows.hi_infinite && !box.lo_infinite && box.lo - rows.hi > margin;
  const bool above = !rows.lo_infinite && !box.hi_infinite && rows.lo - box.hi > margin;
  return below || above ? FarkasResult::proven : FarkasResult::not_proven;
}

}  // namespace hitask::detail
