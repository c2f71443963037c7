#include "ldl_working_set.hpp"

#include <algorithm>

#include "active_set_kernels.hpp"

namespace hitask::detail {

void LdlWorkingSet::reserve(int capacity) {
  l_.setZero(capacity, capacity);
  d_.setZero(capacity);
  inv_d_.setZero(capacity);
  first_.assign(static_cast<std::size_t>(capacity), 0);
  work_.setZero(capacity);
  size_ = 0;
  profiled_ = false;
}

bool LdlWorkingSet::append(const double* cross, double self, double relative_tolerance,
                           bool profile) {
  const int k = size_;
  if (k >= capacity())
    return false;
  // L D l = cross: forward substitution gives z = D l, then l = D^-1 z. The pivots' reciprocals
  // are kept: every append and solve multiplies by them instead of dividing (the division's
  // latency was half of append's time).
  int start = 0;
  const double pivot = profile ? forward_in_profile(cross, self, start) : forward(cross, self);
  if (!(pivot > relative_tolerance * self))
    return false;
  const double* z = work_.data();
  double* row = l_.row(k).data();
  for (int i = 0; i < k; ++i)
    row[i] = z[i] * inv_d_[i];
  first_[static_cast<std::size_t>(k)] = start;
  profiled_ = profiled_ || start > 0;
  d_[k] = pivot;
  inv_d_[k] = 1.0 / pivot;
  size_ = k + 1;
  return true;
}

double LdlWorkingSet::forward(const double* cross, double self) {
  // z_i waits for z_{i-1}: that term is taken last, from a register, so that each step of the
  // chain is one multiply-subtract; the dot product over the earlier z is ready by then.
  double* z = work_.data();
  double pivot = self;
  double previous = 0.0;  // z_{i-1}
  for (int i = 0; i < size_; ++i) {
    const double* li = l_.row(i).data();
    double zi = cross[i];
    if (i > 0)
      zi = (zi - dot(li, z, i - 1)) - li[i - 1] * previous;
    z[i] = zi;
    previous = zi;
    pivot -= zi * zi * inv_d_[i];
  }
  return pivot;
}

double LdlWorkingSet::forward_in_profile(const double* cross, double self, int& start) {
  // z is zero up to cross's first nonzero, and row i of L is zero before first_[i]: each dot
  // product runs over the overlap only, and a row whose profile starts after z's last nonzero
  // gets z_i = cross_i without one. The last term from a register, as in forward().
  double* z = work_.data();
  const int k = size_;
  start = 0;
  while (start < k && cross[start] == 0.0)
    z[start++] = 0.0;
  double pivot = self;
  double previous = 0.0;  // z_{i-1}
  int last_nonzero = -1;  // of z
  for (int i = start; i < k; ++i) {
    const double* li = l_.row(i).data();
    double zi = cross[i];
    const int from = std::max(start, first_[static_cast<std::size_t>(i)]);
    if (from < i && last_nonzero >= from)
      zi = (zi - dot(li + from, z + from, i - 1 - from)) - li[i - 1] * previous;
    z[i] = zi;
    previous = zi;
    if (zi != 0.0) {
      last_nonzero = i;
      pivot -= zi * zi * inv_d_[i];
    }
  }
  return pivot;
}

void LdlWorkingSet::remove(int position) {
  const int k = size_;
  // Deleting row/column p leaves L22 D2 L22' + d_p w w' for the trailing block, with w the
  // part of column p below the diagonal: a positive rank-one update, done in place (the
  // classic stable recurrence of Gill, Golub, Murray and Saunders).
  double* w = work_.data();
  for (int r = position + 1; r < k; ++r)
    w[r] = l_(r, position);
  double alpha = d_[position];
  for (int j = position + 1; j < k; ++j) {
    const double p = w[j];
    const double dj = d_[j];
    const double d_new = dj + alpha * p * p;
    const double beta = p * alpha / d_new;
    alpha = dj * alpha / d_new;
    d_[j] = d_new;
    inv_d_[j] = 1.0 / d_new;
    for (int r = j + 1; r < k; ++r) {
      w[r] -= p * l_(r, j);
      l_(r, j) += beta * w[r];
    }
  }
  // Close the gap: rows after p move up, columns after p move left.
  for (int r = position + 1; r < k; ++r) {
    double* dst = l_.row(r - 1).data();
    const double* src = l_.row(r).data();
    for (int c = 0; c < position; ++c)
      dst[c] = src[c];
    for (int c = position + 1; c < r; ++c)
      dst[c - 1] = src[c];
    d_[r - 1] = d_[r];
    inv_d_[r - 1] = inv_d_[r];
    // A row starting at or before p still does (column p's successor takes its place).
    const int first = first_[static_cast<std::size_t>(r)];
    first_[static_cast<std::size_t>(r - 1)] = first > position ? first - 1 : first;
  }
  size_ = k - 1;
}

void LdlWorkingSet::solve(double* x) const {
  const int k = size_;
  // Forward with dot products of rows, the last term from a register as in append() (which
  // keeps its own loop: its pivot's sum runs in the same pass, in the chain's shadow); backward
  // with axpys of rows: both read L row by row.
  double previous = k > 0 ? x[0] : 0.0;
  for (int i = 1; i < k; ++i) {
    const double* li = l_.row(i).data();
    previous = (x[i] - dot(li, x, i - 1)) - li[i - 1] * previous;
    x[i] = previous;
  }
  for (int i = 0; i < k; ++i)
    x[i] *= inv_d_[i];
  // Backward: row r's axpy leaves x_{r-1} final; it is formed in a register for the next row.
  double next = k > 0 ? x[k - 1] : 0.0;  // x_r
  for (int r = k - 1; r > 0; --r) {
    const double* lr = l_.row(r).data();
    axpy(-next, lr, x, r - 1);
    next = x[r - 1] + (-next) * lr[r - 1];
    x[r - 1] = next;
  }
}

void LdlWorkingSet::solve_in_profile(double* x) const {
  const int k = size_;
  // solve() with each row's products within its profile.
  double previous = k > 0 ? x[0] : 0.0;
  for (int i = 1; i < k; ++i) {
    const double* li = l_.row(i).data();
    const int from = first_[static_cast<std::size_t>(i)];
    if (from < i)
      previous = (x[i] - dot(li + from, x + from, i - 1 - from)) - li[i - 1] * previous;
    else
      previous = x[i];
    x[i] = previous;
  }
  for (int i = 0; i < k; ++i)
    x[i] *= inv_d_[i];
  double next = k > 0 ? x[k - 1] : 0.0;  // x_r
  for (int r = k - 1; r > 0; --r) {
    const double* lr = l_.row(r).data();
    const int from = first_[static_cast<std::size_t>(r)];
    if (from < r) {
      axpy(-next, lr + from, x + from, r - 1 - from);
      next = x[r - 1] + (-next) * lr[r - 1];
    } else {
      next = x[r - 1];
    }
    x[r - 1] = next;
  }
}

}  // namespace hitask::detail
