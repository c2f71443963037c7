// The vector kernels of the solver, for the short vectors (a few to a few dozen entries) it
// works on; each kept for a measured gain (docs/benchmarks.md).
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace hitask::detail {

/// a . b. Eigen's reduction is vectorized; a plain loop is not (no reassociation without
/// fast-math).
inline double dot(const double* a, const double* b, int n) {
  if (n < 8) {
    // Shorter than a reduction's set-up is worth; two sums halve the chain of dependent
    // additions.
    double even = 0.0;
    double odd = 0.0;
    int i = 0;
    for (; i + 1 < n; i += 2) {
      even += a[i] * b[i];
      odd += a[i + 1] * b[i + 1];
    }
    if (i < n)
      even += a[i] * b[i];
    return even + odd;
  }
  return Eigen::Map<const Eigen::VectorXd>(a, n).dot(Eigen::Map<const Eigen::VectorXd>(b, n));
}

/// y += a x. A plain loop: the compiler vectorizes it (no reduction).
inline void axpy(double a, const double* x, double* y, int n) {
  for (int i = 0; i < n; ++i)
    y[i] += a * x[i];
}

}  // namespace hitask::detail
