// Numeric helpers every module shares: the value of an absent bound and the finiteness and
// structure checks of problem data.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace hitask {

/// An absent bound: lb = -kInfinity, ub = kInfinity.
inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// True if each of the n entries at `a` is finite. The sum of the entries is finite when they all
/// are, so only a sum that overflowed or met inf or NaN makes them be tested one by one. Below 32
/// entries (a control loop's vectors) a plain loop with two sums costs less than a vectorized
/// reduction's set-up.
inline bool all_finite(const double* a, Eigen::Index n) noexcept {
  double sum = 0.0;
  if (n >= 32) {
    sum = Eigen::Map<const Eigen::VectorXd>(a, n).sum();
  } else {
    double even = 0.0;
    double odd = 0.0;
    Eigen::Index i = 0;
    for (; i + 1 < n; i += 2) {
      even += a[i];
      odd += a[i + 1];
    }
    if (i < n)
      even += a[i];
    sum = even + odd;
  }
  if (std::isfinite(sum))
    return true;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!std::isfinite(a[i]))
      return false;
  }
  return true;
}

/// True if each of the n entries at `a` is at most `bound` in magnitude (NaN and infinities are
/// not). A sum of magnitudes within `bound` proves it for every entry; only a larger sum (or NaN)
/// makes the entries be tested one by one; like all_finite, a plain loop below 32 entries.
inline bool all_within(const double* a, Eigen::Index n, double bound) noexcept {
  double sum = 0.0;
  if (n >= 32) {
    sum = Eigen::Map<const Eigen::VectorXd>(a, n).cwiseAbs().sum();
  } else {
    double even = 0.0;
    double odd = 0.0;
    Eigen::Index i = 0;
    for (; i + 1 < n; i += 2) {
      even += std::abs(a[i]);
      odd += std::abs(a[i + 1]);
    }
    if (i < n)
      even += std::abs(a[i]);
    sum = even + odd;
  }
  if (sum <= bound)
    return true;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!(std::abs(a[i]) <= bound))
      return false;
  }
  return true;
}

/// True if every nonzero entry of the square matrix `m` is on its diagonal; stops at the first
/// off-diagonal one, so a dense matrix answers at once.
template <typename Matrix>
bool is_diagonal(const Matrix& m) noexcept {
  const auto n = m.cols();
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) {
      if (i != j && m(i, j) != 0.0)
        return false;
    }
  }
  return true;
}

}  // namespace hitask
