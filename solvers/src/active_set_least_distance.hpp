// The QP in least-distance form. With H = R'R and u = R x + R^-T g the objective becomes
// 1/2 |u|^2 + const and constraint k reads lo_k <= m_k u + c_k x_unc <= hi_k, where
// x_unc = -H^-1 g and m_k is a row of M = C R^-1 (general rows, k < m) or of R^-1 (the bound on
// x_j, k = m + j). Bounds are never stored as general rows: they are rows of R^-1, and when H
// is diagonal those are scaled unit vectors, so every product with them is one multiplication.
// Rows of M are formed only when the working set needs them (typically a third of them); the
// primal check uses C (R^-1 u) instead.
//
// General rows are scaled internally: row i of C stands for C(i, :) / max(1, |C(i, :)|), so the
// rows of a wrench task (entries ~1e3) and of a joint task (~1) reach the working set's Gram
// matrix with comparable norms and a violation is measured relative to the row's norm. Every
// row quantity of this class (c_k x, m_k, offsets) is in those scaled units; the caller scales
// the row bounds by row_scale(i) and unscales the multipliers.
//
// With H diagonal, m_i has the support of C's row i. On a large problem whose rows are sparse
// (a cell of many arms: a row touches one arm's joints) every row's support is recorded with
// each C, and rows of M, their products and the row products of a primal check run over the
// nonzeros only (docs/solvers.md, "Sparse rows of a large QP").
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "hitask/core/qp_problem.hpp"

namespace hitask::detail {

class LeastDistanceForm {
 public:
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  /// Sizes the storage. Supports are kept when H is diagonal and the QP has at least
  /// `sparse_rows_from` variables (ActiveSetSettings::sparse_rows_from).
  void reserve(QpDims capacity, int sparse_rows_from);

  /// True if the problem's H equals, entry by entry, that of the last factor() call.
  bool same_hessian(const QpProblem& problem) const;
  /// True if the problem's C equals, entry by entry, the last one copied (same dims too).
  bool same_constraints(const QpProblem& problem) const;

  /// Copies H and C, factors H + shift I. Returns false if a Cholesky pivot falls below
  /// pivot_floor (H + shift I is not safely positive definite); the form is then unusable.
  bool factor(const QpProblem& problem, double shift, double pivot_floor);
  /// Copies a new C (and its row count) for the H already factored: only M is formed anew.
  void set_constraints(const QpProblem& problem);
  /// Factors again with another shift, keeping the copies of H and C.
  bool refactor(double shift, double pivot_floor);

  int variables() const { return n_; }
  int rows() const { return m_; }
  int constraints() const { return m_ + n_; }
  bool diagonal() const { return diagonal_; }
  /// True if the rows' supports are kept (H diagonal, enough variables).
  bool keeps_supports() const { return keep_supports_; }
  /// The first column constraint k touches: j for the bound on x_j; for a row, its first
  /// nonzero (variables() for a zero row). Needs keeps_supports().
  /// Any constraint that shares a column with k shares one at or after first_column(k).
  int first_column(int k) const {
    if (k >= m_)
      return k - m_;
    return support_size_[k] > 0 ? supports_(k, 0) : n_;
  }
  /// The last column constraint k may share with another: j for the bound on x_j; for a row,
  /// its last column that another row has too or that has a finite bound (`lower`, `upper`:
  /// the variables' bounds), or -1. Needs keeps_supports().
  int last_linked_column(int k, const double* lower, const double* upper) const;

  /// out[p] = m_k . m_{others[p]} for p < count, and m_k . m_k in *self unless it is null.
  void gram_row(int k, const int* others, int count, double* out, double* self = nullptr) const;
  /// u = -sum_p coefficients[p] * m_{members[p]} over p < count.
  void set_to_minus_sum(const int* members, const double* coefficients, int count, double* u) const;
  /// x = x_unc + R^-1 u into out[rows()...], then out_i = C(i, :) . x for every row i.
  void primal_values(const double* u, const double* x_unc, double* out) const;
  /// The change of those values for a change du of u: dx = R^-1 du, then C(i, :) . dx.
  void primal_step(const double* du, double* out) const;
  /// Updates values laid out as primal_values() writes them for x_j += delta.
  void shift_variable(int j, double delta, double* values) const;
  /// c_k . x_unc: C(k, :) . x_unc for a row, x_unc_j for the bound on x_j, where x_unc is the
  /// result of the last unconstrained_minimum() (which took the rows' products; 0 when g was 0).
  double unconstrained_offset(int k, const double* x_unc) const;
  /// C(i, :) . x for every row i.
  void row_products(const double* x, double* out) const;
  /// 1 / max(1, |C(i, :)|): the factor by which row i and its bounds are scaled.
  double row_scale(int i) const { return row_scale_[i]; }
  /// x = -(H + shift I)^-1 g (g has variables() entries).
  void unconstrained_minimum(const double* g, double* x);

 private:
  /// Row i of M, formed on first use after each factor() or set_constraints().
  const double* m_row(int i) const {
    return m_ready_[static_cast<std::size_t>(i)] != 0 ? m_rows_.row(i).data() : form_m_row(i);
  }
  const double* form_m_row(int i) const;
  /// m_k . m_l for two general rows whose supports are kept: over the shorter one.
  double row_row_product(int k, const double* mk, int l) const;
  /// With supports kept: each row's columns (and masks) from the C just copied.
  void record_supports();
  /// Zeroes what the formed rows of M hold before C changes: their supports' entries, or all
  /// of M after rows were formed whole.
  void clear_m_rows();
  /// Row i's support (columns of its nonzeros) when supports are kept.
  const int* support(int i) const { return supports_.row(i).data(); }
  /// m_k . (row j of R^-1): a general row with the bound on x_j.
  double row_bound_product(const double* mk, int j) const;
  /// (row jk of R^-1) . (row jl of R^-1): two bounds.
  double bound_bound_product(int jk, int jl) const;
  /// u += a * (row j of R^-1): the bound on x_j's row of the form.
  void add_bound_row(int j, double a, double* u) const;
  /// row_scale(i) for a row whose sum of squares overflowed (C copied, entries finite).
  double large_row_scale(int i) const;
  /// x = R^-1 u (n entries).
  void apply_r_inverse(const double* u, double* x) const;

  int n_ = 0;
  int m_ = 0;
  bool diagonal_ = false;
  bool unconstrained_zero_ = false;  // g of the last unconstrained_minimum() was 0
  bool keep_supports_ = false;       // H diagonal and n >= sparse_rows_from_
  int sparse_rows_from_ = 0;
  // Copies of H and C in the problem's column-major layout, so that comparing them is a
  // memcmp per column.
  Eigen::MatrixXd h_;
  Eigen::MatrixXd c_;
  RowMajor r_inv_;               // R^-1, upper triangular (dense H only)
  Eigen::VectorXd r_inv_d_;      // diagonal of R^-1 (1/sqrt(h_jj) when H is diagonal)
  Eigen::VectorXd row_scale_;    // 1 / max(1, |C(i, :)|)
  Eigen::VectorXd row_offsets_;  // scaled C x_unc of the last unconstrained_minimum(), g != 0
  mutable Eigen::VectorXd work_;
  // M = C R^-1, row-major; row i is formed on first use after each factor().
  mutable RowMajor m_rows_;
  mutable std::vector<std::uint8_t> m_ready_;
  // Per general row, the columns of its nonzeros (row-major, n per row) and their count,
  // recorded with each C when keep_supports_.
  Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> supports_;
  Eigen::VectorXi support_size_;
  RowMajor support_values_;  // C's entries at those columns, row by row
  // Bit b of a row's mask: the row touches a column in [b, b + 1) * mask_width_ (64 groups)
  // that another row touches too.
  std::vector<std::uint64_t> support_mask_;
  std::vector<int> column_rows_;  // per column, how many rows have a nonzero there
  bool m_rows_sparse_ = true;     // m_rows_ is zero off the recorded supports
  int mask_width_ = 1;
};

}  // namespace hitask::detail
