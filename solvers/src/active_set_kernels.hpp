// The vector kernels of the solver, for the short vectors (a few to a few dozen entries) it
// works on. Chosen by instruction counts (callgrind) on the benchmark's anchor sequence.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace hitask::detail {

/// a . b. Eigen's reduction is vectorized; a plain loop is not (no reassociation without
/// fast-math).
inline double dot(const double* a, const double* b, int n) {
  if (n < 8) {
    // Shorter than the reduction's set-up is worth (callgrind, Table II cycle); two sums halve
    // the chain of dependent additions.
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

/// True if every entry of a is finite. A sum is finite when they all are (a plain loop with two
/// sums: shorter than a reduction's set-up); only a sum that overflowed or met inf or NaN makes
/// the entries be tested one by one.
inline bool all_finite(const double* a, int n) {
  double even = 0.0;
  double odd = 0.0;
  int i = 0;
  for (; i + 1 < n; i += 2) {
    even += a[i];
    odd += a[i + 1];
  }
  if (i < n)
    even += a[i];
  if (std::isfinite(even + odd))
    return true;
  for (i = 0; i < n; ++i) {
    if (!std::isfinite(a[i]))
      return false;
  }
  return true;
}

/// True if every nonzero entry of the square matrix `h` is on its diagonal; stops at the first
/// off-diagonal one, so a dense matrix answers at once.
template <typename Matrix>
bool is_diagonal(const Matrix& h) {
  const auto n = h.cols();
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) {
      if (i != j && h(i, j) != 0.0)
        return false;
    }
  }
  return true;
}

/// y += a x. A plain loop: the compiler vectorizes it (no reduction).
inline void axpy(double a, const double* x, double* y, int n) {
  for (int i = 0; i < n; ++i)
    y[i] += a * x[i];
}

}  // namespace hitask::detail
