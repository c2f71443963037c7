#include "active_set_least_distance.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

#include "active_set_kernels.hpp"
#include "hitask/core/numeric.hpp"

namespace hitask::detail {

void LeastDistanceForm::reserve(QpDims capacity, int sparse_rows_from) {
  const int n = capacity.variables;
  sparse_rows_from_ = sparse_rows_from;
  supports_.setZero(capacity.rows, n);
  support_values_.setZero(capacity.rows, n);
  support_size_.setZero(capacity.rows);
  support_mask_.assign(static_cast<std::size_t>(capacity.rows), 0);
  column_rows_.assign(static_cast<std::size_t>(n), 0);
  m_rows_sparse_ = true;  // all zero
  h_.setZero(n, n);
  c_.setZero(capacity.rows, n);
  r_inv_.setZero(n, n);
  r_inv_d_.setZero(n);
  row_scale_.setOnes(capacity.rows);
  row_offsets_.setZero(capacity.rows);
  work_.setZero(n);
  m_rows_.setZero(capacity.rows, n);
  m_ready_.assign(static_cast<std::size_t>(capacity.rows), 0);
  n_ = 0;
  m_ = 0;
}

bool LeastDistanceForm::same_hessian(const QpProblem& p) const {
  if (p.variables() != n_)
    return false;
  // Bitwise: a -0.0 for a 0.0 only costs a refactor.
  const auto H = p.H();
  const std::size_t bytes = sizeof(double) * static_cast<std::size_t>(n_);
  for (int j = 0; j < n_; ++j) {
    if (std::memcmp(&H.coeffRef(0, j), &h_.coeffRef(0, j), bytes) != 0)
      return false;
  }
  return true;
}

bool LeastDistanceForm::same_constraints(const QpProblem& p) const {
  if (p.variables() != n_ || p.rows() != m_)
    return false;
  if (m_ == 0)
    return true;
  // Bitwise, column by column, like same_hessian().
  const auto C = p.C();
  const std::size_t bytes = sizeof(double) * static_cast<std::size_t>(m_);
  for (int j = 0; j < n_; ++j) {
    if (std::memcmp(&C.coeffRef(0, j), &c_.coeffRef(0, j), bytes) != 0)
      return false;
  }
  return true;
}

bool LeastDistanceForm::factor(const QpProblem& p, double shift, double pivot_floor) {
  n_ = p.variables();
  const auto h = h_.topLeftCorner(n_, n_);
  h_.topLeftCorner(n_, n_) = p.H();
  diagonal_ = is_diagonal(h);
  keep_supports_ = diagonal_ && n_ >= sparse_rows_from_;
  mask_width_ = std::max(1, (n_ + 63) / 64);
  set_constraints(p);
  return refactor(shift, pivot_floor);
}

void LeastDistanceForm::set_constraints(const QpProblem& p) {
  clear_m_rows();
  m_ = p.rows();
  // Copy C and sum its rows' squares, four rows at a time across the columns so that the sums
  // stay in registers (summing into the row array column by column makes each entry wait on
  // its own previous store). Each row's sum runs over the columns in order.
  const auto C = p.C();
  const int n = n_;
  const int m = m_;
  const Eigen::Index from_stride = C.outerStride();
  const Eigen::Index to_stride = c_.outerStride();
  const double* from = C.data();  // read only for m > 0: C may have no rows
  double* to = c_.data();
  int i = 0;
  for (; i + 4 <= m; i += 4) {
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    for (int j = 0; j < n; ++j) {
      const double* f = from + j * from_stride + i;
      double* t = to + j * to_stride + i;
      t[0] = f[0];
      t[1] = f[1];
      t[2] = f[2];
      t[3] = f[3];
      s0 += f[0] * f[0];
      s1 += f[1] * f[1];
      s2 += f[2] * f[2];
      s3 += f[3] * f[3];
    }
    row_scale_[i] = s0;
    row_scale_[i + 1] = s1;
    row_scale_[i + 2] = s2;
    row_scale_[i + 3] = s3;
  }
  for (; i < m; ++i) {
    double sum = 0.0;
    for (int j = 0; j < n; ++j) {
      const double v = from[j * from_stride + i];
      to[j * to_stride + i] = v;
      sum += v * v;
    }
    row_scale_[i] = sum;
  }
  for (i = 0; i < m; ++i) {
    // A row with an entry beyond ~1e154 overflows its sum of squares; its norm is then taken
    // with the entries divided by the largest (a scale of 0 would erase the row).
    const double sum = row_scale_[i];
    row_scale_[i] = std::isfinite(sum) ? 1.0 / std::max(1.0, std::sqrt(sum)) : large_row_scale(i);
    m_ready_[static_cast<std::size_t>(i)] = 0;
  }
  if (keep_supports_)
    record_supports();
}

void LeastDistanceForm::clear_m_rows() {
  if (!keep_supports_) {
    m_rows_sparse_ = false;  // rows are formed whole, over what was there
    return;
  }
  if (!m_rows_sparse_) {
    m_rows_.setZero();
    m_rows_sparse_ = true;
    return;
  }
  // Rows of M are zero off their supports, which describe the C they were formed from.
  for (int i = 0; i < m_; ++i) {
    double* mi = m_rows_.row(i).data();
    const int* columns = support(i);
    for (int q = 0; q < support_size_[i]; ++q)
      mi[columns[q]] = 0.0;
  }
}

void LeastDistanceForm::record_supports() {
  const int n = n_;
  const int m = m_;
  for (int i = 0; i < m; ++i)
    support_size_[i] = 0;
  // Column by column (C is column-major), each row's columns in order.
  for (int j = 0; j < n; ++j) {
    const double* cj = c_.col(j).data();
    int rows = 0;
    for (int i = 0; i < m; ++i) {
      if (cj[i] != 0.0) {
        const int q = support_size_[i]++;
        supports_(i, q) = j;
        support_values_(i, q) = cj[i];
        ++rows;
      }
    }
    column_rows_[static_cast<std::size_t>(j)] = rows;
  }
  // A column only one row has (a slack's) is in no product of two rows: left out of the masks.
  for (int i = 0; i < m; ++i) {
    std::uint64_t mask = 0;
    const int* columns = support(i);
    for (int q = 0; q < support_size_[i]; ++q) {
      const int j = columns[q];
      if (column_rows_[static_cast<std::size_t>(j)] > 1)
        mask |= std::uint64_t{1} << (j / mask_width_);
    }
    support_mask_[static_cast<std::size_t>(i)] = mask;
  }
}

double LeastDistanceForm::large_row_scale(int i) const {
  double largest = 0.0;
  for (int j = 0; j < n_; ++j)
    largest = std::max(largest, std::abs(c_(i, j)));
  double sum = 0.0;
  for (int j = 0; j < n_; ++j) {
    const double ratio = c_(i, j) / largest;
    sum += ratio * ratio;
  }
  return (1.0 / largest) / std::sqrt(sum);  // largest > 1e154: the norm exceeds 1
}

bool LeastDistanceForm::refactor(double shift, double pivot_floor) {
  const int n = n_;
  for (int i = 0; i < m_; ++i)
    m_ready_[static_cast<std::size_t>(i)] = 0;
  if (diagonal_) {
    for (int j = 0; j < n; ++j) {
      const double h = h_(j, j) + shift;
      if (!(h >= pivot_floor) || h <= 0.0)
        return false;
      r_inv_d_[j] = 1.0 / std::sqrt(h);
    }
    return true;
  }
  // Right-looking Cholesky H + shift I = R'R on the upper triangle, row by row (contiguous).
  RowMajor& R = r_inv_;
  for (int j = 0; j < n; ++j) {
    for (int c = j; c < n; ++c)
      R(j, c) = h_(j, c);
    R(j, j) += shift;
  }
  for (int j = 0; j < n; ++j) {
    const double pivot = R(j, j);
    if (!(pivot >= pivot_floor) || pivot <= 0.0)
      return false;
    const double rjj = std::sqrt(pivot);
    const double inv = 1.0 / rjj;
    R(j, j) = rjj;
    double* rj = R.row(j).data();
    for (int c = j + 1; c < n; ++c)
      rj[c] *= inv;
    for (int c = j + 1; c < n; ++c)
      axpy(-rj[c], rj + c, R.row(c).data() + c, n - c);
  }
  // R^-1 in place, bottom-up: row r of R^-1 is -(1/R_rr) sum_{i>r} R_ri (row i of R^-1), and
  // those rows are already done while row r of R is still intact.
  double* acc = work_.data();
  for (int r = n - 1; r >= 0; --r) {
    const double inv = 1.0 / R(r, r);
    for (int c = r + 1; c < n; ++c)
      acc[c] = 0.0;
    double* rr = R.row(r).data();
    for (int i = r + 1; i < n; ++i)
      axpy(rr[i], R.row(i).data() + i, acc + i, n - i);
    rr[r] = inv;
    for (int c = r + 1; c < n; ++c)
      rr[c] = -inv * acc[c];
  }
  for (int j = 0; j < n; ++j)
    r_inv_d_[j] = R(j, j);
  return true;
}

const double* LeastDistanceForm::form_m_row(int i) const {
  double* mi = m_rows_.row(i).data();
  m_ready_[static_cast<std::size_t>(i)] = 1;
  const int n = n_;
  const double scale = row_scale_[i];
  if (keep_supports_) {  // the rest of the row is zero
    const int* columns = support(i);
    const double* values = support_values_.row(i).data();
    for (int q = 0; q < support_size_[i]; ++q) {
      const int j = columns[q];
      mi[j] = scale * values[q] * r_inv_d_[j];
    }
    return mi;
  }
  if (diagonal_) {
    for (int j = 0; j < n; ++j)
      mi[j] = scale * c_(i, j) * r_inv_d_[j];
    return mi;
  }
  // Row i of C R^-1 = sum_j C_ij (row j of R^-1, which starts at column j).
  for (int c = 0; c < n; ++c)
    mi[c] = 0.0;
  for (int j = 0; j < n; ++j) {
    const double cij = scale * c_(i, j);
    if (cij != 0.0)
      axpy(cij, r_inv_.row(j).data() + j, mi + j, n - j);
  }
  return mi;
}

double LeastDistanceForm::row_bound_product(const double* mk, int j) const {
  if (diagonal_)
    return mk[j] * r_inv_d_[j];
  // Row j of R^-1 is zero before column j.
  return dot(mk + j, r_inv_.row(j).data() + j, n_ - j);
}

double LeastDistanceForm::bound_bound_product(int jk, int jl) const {
  if (jk > jl)
    std::swap(jk, jl);
  if (diagonal_)
    return jk == jl ? r_inv_d_[jk] * r_inv_d_[jk] : 0.0;
  // jl >= jk: both rows of R^-1 are zero before column jl.
  return dot(r_inv_.row(jk).data() + jl, r_inv_.row(jl).data() + jl, n_ - jl);
}

void LeastDistanceForm::gram_row(int k, const int* others, int count, double* out,
                                 double* self) const {
  if (k >= m_) {  // the bound on x_j
    const int j = k - m_;
    for (int p = 0; p < count; ++p) {
      const int l = others[p];
      out[p] = l < m_ ? row_bound_product(m_row(l), j) : bound_bound_product(l - m_, j);
    }
    if (self != nullptr)
      *self = bound_bound_product(j, j);
    return;
  }
  // A general row: form m_k once and take products with each member directly.
  const double* mk = m_row(k);
  if (!keep_supports_) {
    if (self != nullptr)
      *self = dot(mk, mk, n_);
    for (int p = 0; p < count; ++p) {
      const int l = others[p];
      out[p] = l < m_ ? dot(mk, m_row(l), n_) : row_bound_product(mk, l - m_);
    }
    return;
  }
  if (self != nullptr)
    *self = gathered_dot(support(k), support_size_[k], mk, mk);
  for (int p = 0; p < count; ++p) {
    const int l = others[p];
    out[p] = l < m_ ? row_row_product(k, mk, l) : row_bound_product(mk, l - m_);
  }
}

int LeastDistanceForm::last_linked_column(int k, const double* lower, const double* upper) const {
  if (k >= m_)
    return k - m_;
  // From the end: a row's own free columns (its slack) come last in the resolver's levels.
  const int* columns = support(k);
  for (int q = support_size_[k]; q-- > 0;) {
    const int j = columns[q];
    if (column_rows_[static_cast<std::size_t>(j)] > 1 || std::isfinite(lower[j]) ||
        std::isfinite(upper[j]))
      return j;
  }
  return -1;
}

double LeastDistanceForm::row_row_product(int k, const double* mk, int l) const {
  if (k != l && (support_mask_[static_cast<std::size_t>(k)] &
                 support_mask_[static_cast<std::size_t>(l)]) == 0)
    return 0.0;  // no column in common
  const double* ml = m_row(l);
  const int size_k = support_size_[k];
  const int size_l = support_size_[l];
  if (size_k <= size_l)
    return gathered_dot(support(k), size_k, mk, ml);
  return gathered_dot(support(l), size_l, mk, ml);
}

void LeastDistanceForm::set_to_minus_sum(const int* members, const double* coefficients, int count,
                                         double* u) const {
  const int n = n_;
  for (int c = 0; c < n; ++c)
    u[c] = 0.0;
  // General rows two at a time: each entry of u then waits on half as many updates.
  int pending = -1;
  double pending_a = 0.0;
  for (int p = 0; p < count; ++p) {
    const int k = members[p];
    const double a = -coefficients[p];
    if (k >= m_) {
      add_bound_row(k - m_, a, u);
    } else if (keep_supports_) {
      const double* mk = m_row(k);
      const int* columns = support(k);
      for (int q = 0; q < support_size_[k]; ++q)
        u[columns[q]] += a * mk[columns[q]];
    } else if (pending < 0) {
      pending = k;
      pending_a = a;
    } else {
      const double* first = m_row(pending);
      const double* second = m_row(k);
      for (int c = 0; c < n; ++c)
        u[c] += pending_a * first[c] + a * second[c];
      pending = -1;
    }
  }
  if (pending >= 0)
    axpy(pending_a, m_row(pending), u, n);
}

void LeastDistanceForm::add_bound_row(int j, double a, double* u) const {
  if (diagonal_) {
    u[j] += a * r_inv_d_[j];
    return;
  }
  axpy(a, r_inv_.row(j).data() + j, u + j, n_ - j);  // row j of R^-1 starts at column j
}

void LeastDistanceForm::apply_r_inverse(const double* u, double* x) const {
  const int n = n_;
  if (diagonal_) {
    for (int j = 0; j < n; ++j)
      x[j] = r_inv_d_[j] * u[j];
  } else {
    for (int j = 0; j < n; ++j)
      x[j] = dot(r_inv_.row(j).data() + j, u + j, n - j);
  }
}

void LeastDistanceForm::primal_values(const double* u, const double* x_unc, double* out) const {
  double* x = out + m_;
  apply_r_inverse(u, x);
  for (int j = 0; j < n_; ++j)
    x[j] += x_unc[j];
  row_products(x, out);
}

void LeastDistanceForm::primal_step(const double* du, double* out) const {
  apply_r_inverse(du, out + m_);
  row_products(out + m_, out);
}

void LeastDistanceForm::shift_variable(int j, double delta, double* values) const {
  const double* cj = c_.col(j).data();
  for (int i = 0; i < m_; ++i)
    values[i] += delta * row_scale_[i] * cj[i];
  values[m_ + j] += delta;
}

double LeastDistanceForm::unconstrained_offset(int k, const double* x_unc) const {
  if (k >= m_)
    return x_unc[k - m_];
  return unconstrained_zero_ ? 0.0 : row_offsets_[k];
}

void LeastDistanceForm::row_products(const double* x, double* out) const {
  if (keep_supports_) {
    for (int i = 0; i < m_; ++i) {
      const int* columns = support(i);
      const double* values = support_values_.row(i).data();
      double sum = 0.0;
      for (int q = 0; q < support_size_[i]; ++q)
        sum += values[q] * x[columns[q]];
      out[i] = sum * row_scale_[i];
    }
    return;
  }
  // Four rows at a time across the columns, the sums in registers (axpys of the columns into
  // out made each entry wait on its own previous store); each row sums over j in order.
  const int n = n_;
  const int m = m_;
  const Eigen::Index stride = c_.outerStride();
  const double* c = c_.data();
  int i = 0;
  for (; i + 4 <= m; i += 4) {
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    for (int j = 0; j < n; ++j) {
      const double* cj = c + j * stride + i;
      const double xj = x[j];
      s0 += xj * cj[0];
      s1 += xj * cj[1];
      s2 += xj * cj[2];
      s3 += xj * cj[3];
    }
    out[i] = s0 * row_scale_[i];
    out[i + 1] = s1 * row_scale_[i + 1];
    out[i + 2] = s2 * row_scale_[i + 2];
    out[i + 3] = s3 * row_scale_[i + 3];
  }
  for (; i < m; ++i) {
    double sum = 0.0;
    for (int j = 0; j < n; ++j)
      sum += x[j] * c[j * stride + i];
    out[i] = sum * row_scale_[i];
  }
}

void LeastDistanceForm::unconstrained_minimum(const double* g, double* x) {
  const int n = n_;
  unconstrained_zero_ = true;
  for (int j = 0; j < n && unconstrained_zero_; ++j)
    unconstrained_zero_ = g[j] == 0.0;
  if (unconstrained_zero_) {  // the paper's levels: g = 0
    for (int j = 0; j < n; ++j)
      x[j] = 0.0;
    return;
  }
  if (diagonal_) {
    for (int j = 0; j < n; ++j)
      x[j] = -g[j] * r_inv_d_[j] * r_inv_d_[j];
  } else {
    // v = R^-T g, then x = -R^-1 v.
    double* v = work_.data();
    for (int c = 0; c < n; ++c)
      v[c] = 0.0;
    for (int j = 0; j < n; ++j)
      axpy(g[j], r_inv_.row(j).data() + j, v + j, n - j);
    for (int j = 0; j < n; ++j)
      x[j] = -dot(r_inv_.row(j).data() + j, v + j, n - j);
  }
  // Every row's offset in one pass of four rows at a time (a warm start needs most of them).
  row_products(x, row_offsets_.data());
}

}  // namespace hitask::detail
