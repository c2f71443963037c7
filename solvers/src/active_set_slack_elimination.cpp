#include "active_set_slack_elimination.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "active_set_kernels.hpp"
#include "hitask/core/numeric.hpp"

namespace hitask::detail {

namespace {
// A slack's coefficient below this fraction of its row's largest entry is not divided by:
// s = (b - c_r . x) / c would amplify the rounding of c_r . x.
constexpr double kSmallestCoefficient = 1e-6;

// A variable without bounds: only such a variable can be a slack the equality row solves for.
bool is_free(const QpProblem& p, int j) {
  return p.lb()(j) == -kInfinity && p.ub()(j) == kInfinity;
}
}  // namespace

void SlackElimination::reserve(QpDims capacity) {
  const auto n = static_cast<std::size_t>(capacity.variables);
  const auto m = static_cast<std::size_t>(capacity.rows);
  slack_row_.assign(n, -1);
  witness_.assign(n, Witness{});
  pattern_valid_ = false;
  was_free_.assign(n, 0);
  slack_columns_.assign(n * m, 0.0);
  inverse_coefficient_.assign(n, 0.0);
  weight_.assign(n, 0.0);
  witness_dims_ = QpDims{-1, -1};
  other_variable_.assign(n, -1);
  reduced_index_.assign(n, -1);
  row_eliminated_.assign(m, 0);
  kept_variables_.reserve(n);
  kept_rows_.reserve(m);
  slacks_.reserve(n);
  hessian_.setZero(static_cast<Eigen::Index>(capacity.variables) * capacity.variables);
  hessian_size_ = -1;
  reduced_.reserve(capacity);
  // reduce() writes the diagonal of H_r only: H and H_r are diagonal, and the entries of H_r
  // keep their places in storage whatever its size, so its off-diagonal zeros are set once.
  reduced_.H().setZero();
  warm_.reserve(capacity);
}

bool SlackElimination::same_hessian(const QpProblem& p) const {
  const int n = p.variables();
  if (n != hessian_size_)
    return false;
  const auto H = p.H();
  const auto bytes = sizeof(double) * static_cast<std::size_t>(n);
  if (H.outerStride() == n)  // one block of memory, packed like the copy
    return std::memcmp(H.data(), hessian_.data(), bytes * static_cast<std::size_t>(n)) == 0;
  for (int j = 0; j < n; ++j) {
    if (std::memcmp(H.col(j).data(), hessian_.data() + static_cast<std::ptrdiff_t>(j) * n, bytes) !=
        0)
      return false;
  }
  return true;
}

int SlackElimination::find(const QpProblem& p, bool same_hessian) {
  const int n = p.variables();
  const int m = p.rows();
  const auto H = p.H();
  // A control loop's QP keeps its structure: the last result, checked, is the result.
  if (same_hessian && pattern_valid_ && p.dims() == pattern_dims_ && same_pattern(p))
    return static_cast<int>(slacks_.size());
  pattern_valid_ = false;
  kept_variables_.clear();
  kept_rows_.clear();
  slacks_.clear();
  int first_free = 0;
  while (first_free < n && !is_free(p, first_free))
    ++first_free;
  if (first_free == n)
    return 0;  // the common case of a general QP: not even H is looked at
  if (!same_hessian) {
    for (int j = 0; j < n; ++j)
      std::memcpy(hessian_.data() + static_cast<std::ptrdiff_t>(j) * n, H.col(j).data(),
                  sizeof(double) * static_cast<std::size_t>(n));
    hessian_size_ = n;
    ++hessian_version_;
    hessian_diagonal_ = is_diagonal(H);
  }
  if (!hessian_diagonal_)
    return 0;
  if (p.dims() != witness_dims_) {  // the witnesses' indices belong to the old size
    std::fill(witness_.begin(), witness_.end(), Witness{});
    witness_dims_ = p.dims();
  }
  // A control loop's level without eliminable slacks (a Cartesian task's) is answered by its
  // witnesses alone, before any bookkeeping.
  bool candidate = false;
  for (int j = first_free; j < n && !candidate; ++j)
    candidate = is_free(p, j) && !still_rejected(p, j);
  if (!candidate)
    return 0;
  std::fill_n(row_eliminated_.begin(), m, std::uint8_t{0});
  for (int j = 0; j < n; ++j) {
    int& row = slack_row_[static_cast<std::size_t>(j)];
    row = -1;
    if (is_free(p, j) && !still_rejected(p, j))
      row = equality_row_of(p, j, other_variable_[static_cast<std::size_t>(j)]);
    if (row >= 0) {
      row_eliminated_[static_cast<std::size_t>(row)] = 1;
      slacks_.push_back(j);
    } else {
      kept_variables_.push_back(j);
    }
  }
  if (slacks_.empty())
    return 0;
  // The reduced index of each kept variable; a slack's other variable, if any, is kept: a
  // slack's column has its single entry in its own row, so it is no other slack's partner.
  for (std::size_t b = 0; b < kept_variables_.size(); ++b)
    reduced_index_[static_cast<std::size_t>(kept_variables_[b])] = static_cast<int>(b);
  for (int i = 0; i < m; ++i) {
    if (row_eliminated_[static_cast<std::size_t>(i)] == 0)
      kept_rows_.push_back(i);
  }
  keep_pattern(p);
  return static_cast<int>(slacks_.size());
}

void SlackElimination::keep_pattern(const QpProblem& p) {
  const int n = p.variables();
  const int m = p.rows();
  for (int j = 0; j < n; ++j)
    was_free_[static_cast<std::size_t>(j)] = is_free(p, j) ? 1 : 0;
  const auto C = p.C();
  double* to = slack_columns_.data();
  for (std::size_t e = 0; e < slacks_.size(); ++e) {
    const int j = slacks_[e];
    std::memcpy(to, C.col(j).data(), sizeof(double) * static_cast<std::size_t>(m));
    to += m;
    const double c = C(slack_row_[static_cast<std::size_t>(j)], j);
    inverse_coefficient_[e] = 1.0 / c;
    weight_[e] = p.H()(j, j) / (c * c);
  }
  pattern_dims_ = p.dims();
  pattern_valid_ = true;
}

bool SlackElimination::same_pattern(const QpProblem& p) const {
  const int n = p.variables();
  const int m = p.rows();
  const auto C = p.C();
  for (int j = 0; j < n; ++j) {
    const bool free = is_free(p, j);
    if (free != (was_free_[static_cast<std::size_t>(j)] != 0))
      return false;
  }
  // The slacks' columns, bitwise: each has its only nonzero in its own row, so no other slack's
  // row holds it, and the rows need checking on the kept variables only.
  const double* column = slack_columns_.data();
  const auto bytes = sizeof(double) * static_cast<std::size_t>(m);
  const auto count = static_cast<int>(slacks_.size());
  if (C.outerStride() == m && slacks_.back() - slacks_.front() == count - 1) {
    // Consecutive slacks (a task's) of a packed C: one block, laid out like the copy.
    if (std::memcmp(column, C.col(slacks_.front()).data(), bytes * slacks_.size()) != 0)
      return false;
  } else {
    for (const int j : slacks_) {
      if (std::memcmp(column, C.col(j).data(), bytes) != 0)
        return false;
      column += m;
    }
  }
  for (const int j : slacks_) {
    const int row = slack_row_[static_cast<std::size_t>(j)];
    const int other = other_variable_[static_cast<std::size_t>(j)];
    if (p.lbC()(row) != p.ubC()(row) || !std::isfinite(p.lbC()(row)))
      return false;
    const double a = other >= 0 ? C(row, other) : 0.0;
    if ((other >= 0 && a == 0.0) || std::abs(C(row, j)) < kSmallestCoefficient * std::abs(a))
      return false;
    // Nonzeros of the row among the kept variables: the other variable alone (already known
    // to be nonzero). An entry is nonzero when its bits are, the sign bit aside (NaN included):
    // an integer test per entry.
    const Eigen::Index stride = C.outerStride();
    const double* entries = C.data() + row;  // C(row, k) at k * stride
    int nonzeros = 0;
    for (const int k : kept_variables_)
      nonzeros += (std::bit_cast<std::uint64_t>(entries[k * stride]) << 1) != 0 ? 1 : 0;
    if (nonzeros != (other >= 0 ? 1 : 0))
      return false;
  }
  // The free variables that were kept must still be rejected for the same reason.
  for (const int j : kept_variables_) {
    if (was_free_[static_cast<std::size_t>(j)] != 0 && !still_rejected(p, j))
      return false;
  }
  return true;
}

int SlackElimination::equality_row_of(const QpProblem& p, int j, int& other_column) {
  const int m = p.rows();
  const int n = p.variables();
  const auto C = p.C();
  const double* column = C.col(j).data();
  Witness& witness = witness_[static_cast<std::size_t>(j)];
  witness = Witness{};
  // Both scans test the entries only; the rare nonzero does the rest (a control loop's slack
  // columns and rows are almost all zeros).
  int row = -1;
  for (int i = 0; i < m; ++i) {
    if (column[i] == 0.0)
      continue;
    if (row >= 0) {
      witness = Witness{Witness::two_rows, row, i, -1};
      return -1;
    }
    row = i;
  }
  if (row < 0 || row_eliminated_[static_cast<std::size_t>(row)] != 0)
    return -1;
  if (p.lbC()(row) != p.ubC()(row) || !std::isfinite(p.lbC()(row))) {
    witness = Witness{Witness::not_an_equality, row, -1, -1};
    return -1;
  }
  // At most one other variable in the row keeps H_r diagonal (and the reduced QP as cheap as
  // the original); a dense row would make H_r dense. The scan stops at a second other one.
  other_column = -1;
  const Eigen::Index stride = C.outerStride();
  const double* entry = C.data() + row;  // C(row, k), stepping by the stride
  for (int k = 0; k < n; ++k, entry += stride) {
    if (*entry == 0.0 || k == j)
      continue;
    if (other_column >= 0) {
      witness = Witness{Witness::dense_row, row, other_column, k};
      return -1;
    }
    other_column = k;
  }
  const double other = other_column >= 0 ? C(row, other_column) : 0.0;
  if (std::abs(column[row]) < kSmallestCoefficient * std::abs(other))
    return -1;
  return row;
}

bool SlackElimination::still_rejected(const QpProblem& p, int j) const {
  const Witness& w = witness_[static_cast<std::size_t>(j)];
  const auto C = p.C();
  switch (w.kind) {
    case Witness::two_rows:
      return C(w.row, j) != 0.0 && C(w.a, j) != 0.0;
    case Witness::not_an_equality:
      return C(w.row, j) != 0.0 &&
             (p.lbC()(w.row) != p.ubC()(w.row) || !std::isfinite(p.lbC()(w.row)));
    case Witness::dense_row:
      return C(w.row, j) != 0.0 && C(w.row, w.a) != 0.0 && C(w.row, w.b) != 0.0;
    default:
      return false;
  }
}

const QpProblem& SlackElimination::reduce(const QpProblem& p) {
  const int nr = static_cast<int>(kept_variables_.size());
  const int mr = static_cast<int>(kept_rows_.size());
  reduced_.resize(QpDims{nr, mr});
  const auto H = p.H();
  const auto C = p.C();
  auto Hr = reduced_.H();
  auto Cr = reduced_.C();
  double* gr = reduced_.g().data();
  const int* kv = kept_variables_.data();
  const int* kr = kept_rows_.data();
  // Raw pointers into the copies: Eigen's per-entry segment accessors are not folded away in
  // these short loops.
  const double* g = p.g().data();
  const double* lb = p.lb().data();
  const double* ub = p.ub().data();
  double* lbr = reduced_.lb().data();
  double* ubr = reduced_.ub().data();
  // The kept rows are often one block (the frozen rows below a joint task's): then each
  // column is one copy.
  const bool block = mr == 0 || kr[mr - 1] - kr[0] == mr - 1;
  for (int b = 0; b < nr; ++b) {
    const int kb = kv[b];
    const double* c = C.col(kb).data();
    double* cr = Cr.col(b).data();
    if (block) {
      const double* from = c + (mr > 0 ? kr[0] : 0);
      for (int a = 0; a < mr; ++a)  // a few entries: shorter than a memcpy call
        cr[a] = from[a];
    } else {
      for (int a = 0; a < mr; ++a)
        cr[a] = c[kr[a]];
    }
    Hr(b, b) = H(kb, kb);
    gr[b] = g[kb];
    lbr[b] = lb[kb];
    ubr[b] = ub[kb];
  }
  const double* lbc = p.lbC().data();
  const double* ubc = p.ubC().data();
  double* lbcr = reduced_.lbC().data();
  double* ubcr = reduced_.ubC().data();
  for (int a = 0; a < mr; ++a) {
    lbcr[a] = lbc[kr[a]];
    ubcr[a] = ubc[kr[a]];
  }
  // The substitution: with the row's other entry a (at reduced index k; none if the row holds
  // the slack alone), H_r(k, k) += (h / c^2) a^2 and g_r(k) -= (h b / c^2 + g_s / c) a.
  constant_ = 0.0;
  for (std::size_t e = 0; e < slacks_.size(); ++e) {
    const auto js = static_cast<std::size_t>(slacks_[e]);
    const int i = slack_row_[js];
    const double inverse_c = inverse_coefficient_[e];
    const double weight = weight_[e];
    const double b = lbc[i];
    const double ge = g[js];
    constant_ += 0.5 * weight * b * b + ge * b * inverse_c;
    const int other = other_variable_[js];
    if (other >= 0) {
      const int k = reduced_index_[static_cast<std::size_t>(other)];
      const double a = C(i, other);
      Hr(k, k) += weight * a * a;
      gr[k] -= (weight * b + ge * inverse_c) * a;
    }
  }
  return reduced_;
}

const ActiveSet& SlackElimination::reduce_warm_start(const ActiveSet& full) {
  const int nr = static_cast<int>(kept_variables_.size());
  const int mr = static_cast<int>(kept_rows_.size());
  warm_.resize(QpDims{nr, mr});
  for (int a = 0; a < mr; ++a)
    warm_.set_row(a, full.row(kept_rows_[static_cast<std::size_t>(a)]));
  for (int b = 0; b < nr; ++b)
    warm_.set_bound(b, full.bound(kept_variables_[static_cast<std::size_t>(b)]));
  return warm_;
}

void SlackElimination::expand(const QpProblem& p, const QpSolution& reduced,
                              QpSolution& full) const {
  const int nr = static_cast<int>(kept_variables_.size());
  const int mr = static_cast<int>(kept_rows_.size());
  const auto C = p.C();
  auto x = full.x();
  auto y = full.row_multipliers();
  auto z = full.bound_multipliers();
  for (int b = 0; b < nr; ++b) {
    const int j = kept_variables_[static_cast<std::size_t>(b)];
    x[j] = reduced.x()(b);
    z[j] = reduced.bound_multipliers()(b);
    full.active.set_bound(j, reduced.active.bound(b));
  }
  for (int a = 0; a < mr; ++a) {
    const int i = kept_rows_[static_cast<std::size_t>(a)];
    y[i] = reduced.row_multipliers()(a);
    full.active.set_row(i, reduced.active.row(a));
  }
  double eliminated_violation = 0.0;
  const double* lbc = p.lbC().data();
  const double* g = p.g().data();
  for (std::size_t e = 0; e < slacks_.size(); ++e) {
    const int j = slacks_[e];
    const int i = slack_row_[static_cast<std::size_t>(j)];
    const double c = C(i, j);
    const double inverse_c = inverse_coefficient_[e];
    const double b = lbc[i];
    const int other = other_variable_[static_cast<std::size_t>(j)];
    const double cx = other >= 0 ? C(i, other) * x[other] : 0.0;
    const double s = (b - cx) * inverse_c;
    x[j] = s;
    z[j] = 0.0;
    y[i] = -(p.H()(j, j) * s + g[j]) * inverse_c;
    full.active.set_bound(j, ActiveSide::inactive);
    full.active.set_row(i, ActiveSide::equality);
    eliminated_violation = std::max(eliminated_violation, std::abs(cx + c * s - b));
  }
  full.status = reduced.status;
  full.iterations = reduced.iterations;
  full.objective = reduced.objective + constant_;
  full.primal_residual = std::max(reduced.primal_residual, eliminated_violation);
  full.dual_residual = reduced.dual_residual;
  full.defect = reduced.defect;
}

}  // namespace hitask::detail
