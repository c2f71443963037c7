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

/// The sum of a_j b_j over the `count` columns j listed: the product of two sparse rows held
/// dense, over the support of one of them.
inline double gathered_dot(const int* columns, int count, const double* a, const double* b) {
  double even = 0.0;
  double odd = 0.0;
  int q = 0;
  for (; q + 1 < count; q += 2) {
    even += a[columns[q]] * b[columns[q]];
    odd += a[columns[q + 1]] * b[columns[q + 1]];
  }
  if (q < count)
    even += a[columns[q]] * b[columns[q]];
  return even + odd;
}

/// y += a x. A plain loop: the compiler vectorizes it (no reduction).
inline void axpy(double a, const double* x, double* y, int n) {
  for (int i = 0; i < n; ++i)
    y[i] += a * x[i];
}

}  // namespace hitask::detail
