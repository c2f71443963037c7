// The two vector kernels of the solver, for the short vectors (a few to a few dozen entries) it
// works on. Chosen by instruction counts (callgrind) on the benchmark's anchor sequence.
#pragma once

#include <Eigen/Core>

namespace hitask::detail {

/// a . b. Eigen's reduction is vectorized; a plain loop is not (no reassociation without
/// fast-math).
inline double dot(const double* a, const double* b, int n) {
  return Eigen::Map<const Eigen::VectorXd>(a, n).dot(Eigen::Map<const Eigen::VectorXd>(b, n));
}

/// y += a x. A plain loop: the compiler vectorizes it (no reduction).
inline void axpy(double a, const double* x, double* y, int n) {
  for (int i = 0; i < n; ++i)
    y[i] += a * x[i];
}

}  // namespace hitask::detail
