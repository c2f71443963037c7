#include "active_set_least_distance.hpp"

#include <cmath>
#include <utility>

namespace hitask::detail {

void LeastDistanceForm::reserve(QpDims capacity) {
  const int n = capacity.variables;
  r_inv_.setZero(n, n);
  r_inv_d_.setZero(n);
  work_.setZero(n);
  m_rows_.setZero(capacity.rows, n);
  n_ = 0;
  m_ = 0;
}

namespace {
bool is_diagonal(const QpProblem::ConstMatrixView& H) {
  const int n = static_cast<int>(H.rows());
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      if (i != j && H(i, j) != 0.0)
        return false;
    }
  }
  return true;
}
}  // namespace

bool LeastDistanceForm::factor(const QpProblem& problem, double shift, double pivot_floor) {
  const auto H = problem.H();
  const auto C = problem.C();
  n_ = problem.variables();
  m_ = problem.rows();
  const int n = n_;
  diagonal_ = is_diagonal(H);
  if (diagonal_) {
    for (int j = 0; j < n; ++j) {
      const double h = H(j, j) + shift;
      if (!(h >= pivot_floor) || h <= 0.0)
        return false;
      r_inv_d_[j] = 1.0 / std::sqrt(h);
    }
    for (int i = 0; i < m_; ++i) {
      double* mi = m_rows_.row(i).data();
      for (int j = 0; j < n; ++j)
        mi[j] = C(i, j) * r_inv_d_[j];
    }
    return true;
  }
  // Cholesky H + shift I = R'R into r_inv_ (upper part), then invert it in place, column by
  // column from the right so each column only reads entries of R not yet overwritten.
  RowMajor& R = r_inv_;
  for (int j = 0; j < n; ++j) {
    double pivot = H(j, j) + shift;
    for (int i = 0; i < j; ++i)
      pivot -= R(i, j) * R(i, j);
    if (!(pivot >= pivot_floor) || pivot <= 0.0)
      return false;
    const double rjj = std::sqrt(pivot);
    R(j, j) = rjj;
    for (int c = j + 1; c < n; ++c) {
      double v = H(j, c);
      for (int i = 0; i < j; ++i)
        v -= R(i, j) * R(i, c);
      R(j, c) = v / rjj;
    }
    for (int c = 0; c < j; ++c)
      R(j, c) = 0.0;
  }
  // Inverse of an upper triangular R, in place: process rows bottom-up; row r of R^-1 only needs
  // rows below r of R^-1, which are done, and row r of R, which is still intact.
  for (int r = n - 1; r >= 0; --r) {
    const double inv = 1.0 / R(r, r);
    for (int c = r + 1; c < n; ++c)
      work_[c] = R(r, c);
    R(r, r) = inv;
    for (int c = r + 1; c < n; ++c) {
      double v = 0.0;
      for (int i = r + 1; i <= c; ++i)
        v += work_[i] * R(i, c);
      R(r, c) = -inv * v;
    }
  }
  for (int j = 0; j < n; ++j)
    r_inv_d_[j] = R(j, j);
  // M row i = sum_j C(i, j) * (row j of R^-1); row j of R^-1 starts at column j.
  for (int i = 0; i < m_; ++i) {
    double* mi = m_rows_.row(i).data();
    for (int c = 0; c < n; ++c)
      mi[c] = 0.0;
    for (int j = 0; j < n; ++j) {
      const double cij = C(i, j);
      if (cij == 0.0)
        continue;
      const double* rj = R.row(j).data();
      for (int c = j; c < n; ++c)
        mi[c] += cij * rj[c];
    }
  }
  return true;
}

double LeastDistanceForm::gram(int k, int l) const {
  const int n = n_;
  if (k > l)
    std::swap(k, l);
  if (l < m_) {  // two general rows
    const double* a = m_rows_.row(k).data();
    const double* b = m_rows_.row(l).data();
    double s = 0.0;
    for (int c = 0; c < n; ++c)
      s += a[c] * b[c];
    return s;
  }
  const int jl = l - m_;
  if (k < m_) {  // general row k, bound jl
    const double* a = m_rows_.row(k).data();
    if (diagonal_)
      return a[jl] * r_inv_d_[jl];
    const double* b = r_inv_.row(jl).data();
    double s = 0.0;
    for (int c = jl; c < n; ++c)
      s += a[c] * b[c];
    return s;
  }
  const int jk = k - m_;
  if (diagonal_)
    return jk == jl ? r_inv_d_[jk] * r_inv_d_[jk] : 0.0;
  const double* a = r_inv_.row(jk).data();
  const double* b = r_inv_.row(jl).data();
  double s = 0.0;
  for (int c = jl; c < n; ++c)
    s += a[c] * b[c];  // jl >= jk: both rows start by column jl
  return s;
}

void LeastDistanceForm::add_row(int k, double a, double* u) const {
  const int n = n_;
  if (k < m_) {
    const double* mk = m_rows_.row(k).data();
    for (int c = 0; c < n; ++c)
      u[c] += a * mk[c];
    return;
  }
  const int j = k - m_;
  if (diagonal_) {
    u[j] += a * r_inv_d_[j];
    return;
  }
  const double* rj = r_inv_.row(j).data();
  for (int c = j; c < n; ++c)
    u[c] += a * rj[c];
}

void LeastDistanceForm::row_values(const double* u, double* out) const {
  const int n = n_;
  for (int i = 0; i < m_; ++i) {
    const double* mi = m_rows_.row(i).data();
    double s = 0.0;
    for (int c = 0; c < n; ++c)
      s += mi[c] * u[c];
    out[i] = s;
  }
  double* ob = out + m_;
  if (diagonal_) {
    for (int j = 0; j < n; ++j)
      ob[j] = r_inv_d_[j] * u[j];
    return;
  }
  for (int j = 0; j < n; ++j) {
    const double* rj = r_inv_.row(j).data();
    double s = 0.0;
    for (int c = j; c < n; ++c)
      s += rj[c] * u[c];
    ob[j] = s;
  }
}

void LeastDistanceForm::unconstrained_minimum(const double* g, double* x) const {
  const int n = n_;
  if (diagonal_) {
    for (int j = 0; j < n; ++j)
      x[j] = -g[j] * r_inv_d_[j] * r_inv_d_[j];
    return;
  }
  // v = R^-T g, then x = -R^-1 v.
  double* v = work_.data();
  for (int c = 0; c < n; ++c)
    v[c] = 0.0;
  for (int j = 0; j < n; ++j) {
    const double gj = g[j];
    const double* rj = r_inv_.row(j).data();
    for (int c = j; c < n; ++c)
      v[c] += gj * rj[c];
  }
  for (int j = 0; j < n; ++j) {
    const double* rj = r_inv_.row(j).data();
    double s = 0.0;
    for (int c = j; c < n; ++c)
      s += rj[c] * v[c];
    x[j] = -s;
  }
}

}  // namespace hitask::detail
